// lazo native protocol, core link.hpp: COBS, the frame assembler (LinkReceiver), the board end
// (LinkServer) and the host end (LinkClient), on one byte stream.
// Input: byte 0 bit 0 set = the rest is records (link_stream.hpp) that build valid, damaged and
// raw frames; clear = the rest is the stream itself. Properties:
//   - every frame the assembler accepts re-encodes (link_build_frame) to exactly the bytes it
//     arrived as; a 00 ends a non-empty segment as a frame or a counted bad frame, never silently;
//   - cobs_decode(cobs_encode(x)) == x for every accepted frame's raw bytes;
//   - the board end emits only well-formed frames: NAKs and responses (type | 0x80, the seq of
//     the request, status byte first); a request event is never a response or a NAK; a repeat
//     (same type and seq as the last answered one, not HELLO) is answered with the cached
//     response byte for byte and raises no event;
//   - the host end reports a response only for its own type | 0x80 and seq with a status byte,
//     every transmission is 00 + the same frame, and it gives up after max_tries.
#include <cstring>
#include <vector>

#include "fuzz.hpp"
#include "link_stream.hpp"

using namespace lazo;

namespace {

// Parses everything `out` holds into frames; every one must be valid.
std::vector<LinkFrame> frames_of(const std::uint8_t* p, std::size_t n) {
  LinkReceiver rx;
  std::vector<LinkFrame> fs;
  for (std::size_t i = 0; i < n; ++i) {
    const LinkReceiver::Result r = rx.push(p[i]);
    FUZZ_CHECK(r != LinkReceiver::Result::kBadFrame);
    if (r == LinkReceiver::Result::kFrame) fs.push_back(rx.frame());
  }
  return fs;
}

void check_receiver(const std::vector<std::uint8_t>& s) {
  LinkReceiver rx;
  std::vector<std::uint8_t> seg;
  std::uint32_t bad = 0;
  for (std::uint8_t b : s) {
    const LinkReceiver::Result r = rx.push(b);
    if (b != 0) {
      FUZZ_CHECK(r == LinkReceiver::Result::kNone);
      seg.push_back(b);
      continue;
    }
    if (seg.empty()) {
      FUZZ_CHECK(r == LinkReceiver::Result::kNone);
    } else if (r == LinkReceiver::Result::kFrame) {
      const LinkFrame& f = rx.frame();
      FUZZ_CHECK(f.size <= kLinkMaxPayload);
      std::uint8_t wire[kLinkMaxEncoded];
      const std::size_t m = link_build_frame(f.type, f.seq, f.payload, f.size, wire);
      FUZZ_CHECK(m == seg.size() + 1 && std::memcmp(wire, seg.data(), seg.size()) == 0 &&
                 wire[m - 1] == 0);
      std::uint8_t raw[kLinkMaxRaw];
      const std::size_t k = cobs_decode(seg.data(), seg.size(), raw, sizeof raw);
      FUZZ_CHECK(k == f.size + 6);
      std::uint8_t enc[kLinkMaxEncoded];
      const std::size_t e = cobs_encode(raw, k, enc, sizeof enc);
      FUZZ_CHECK(e == seg.size() && std::memcmp(enc, seg.data(), e) == 0);
    } else {
      FUZZ_CHECK(r == LinkReceiver::Result::kBadFrame);
      ++bad;
    }
    seg.clear();
  }
  FUZZ_CHECK(rx.bad_frames() == bad);
}

// The board end: answers each request (status from the request's first payload byte, the
// request's payload echoed as the body); `events` ask it to hold the answer for a while.
void check_server(const std::vector<std::uint8_t>& s, const std::vector<std::size_t>& hold_at) {
  LinkServer srv;
  std::size_t next_hold = 0;
  std::size_t held = 0;
  bool have_answer = false;
  std::uint8_t last_type = 0, last_seq = 0;
  std::vector<std::uint8_t> last_resp;  // wire bytes of the last response
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (next_hold < hold_at.size() && hold_at[next_hold] == i) {
      ++next_hold;
      held = 40;
    }
    const std::uint32_t dups = srv.duplicates();
    const bool was_pending = srv.pending();
    const LinkServer::Event ev = srv.on_byte(s[i]);
    if (ev == LinkServer::Event::kRequest) {
      FUZZ_CHECK(!was_pending);
      const LinkFrame& f = srv.request();
      FUZZ_CHECK((f.type & kLinkResponseBit) == 0 &&
                 f.type != static_cast<std::uint8_t>(LinkType::kNak));
      FUZZ_CHECK(!have_answer || f.type == static_cast<std::uint8_t>(LinkType::kHello) ||
                 f.type != last_type || f.seq != last_seq);
    }
    if (srv.duplicates() != dups) {
      FUZZ_CHECK(have_answer && srv.request().type == last_type);
      // The cached response is what went out last time, byte for byte, at the end of the queue.
      FUZZ_CHECK(srv.tx_size() >= last_resp.size() &&
                 std::memcmp(srv.tx_data() + srv.tx_size() - last_resp.size(), last_resp.data(),
                             last_resp.size()) == 0);
    }
    if (srv.pending() && (held == 0 || --held == 0)) {
      const LinkFrame& f = srv.request();
      const LinkStatus st = static_cast<LinkStatus>(f.size > 0 ? f.payload[0] % 18 : 0);
      const std::size_t before = srv.tx_size();
      srv.reply(st, f.payload, f.size);
      FUZZ_CHECK(!srv.pending());
      last_type = f.type;
      last_seq = f.seq;
      have_answer = true;
      if (srv.tx_size() > before)
        last_resp.assign(srv.tx_data() + before, srv.tx_data() + srv.tx_size());
      const std::vector<LinkFrame> r = frames_of(last_resp.data(), last_resp.size());
      FUZZ_CHECK(r.size() == 1 && r[0].type == (f.type | kLinkResponseBit) && r[0].seq == f.seq &&
                 r[0].size >= 1 && r[0].payload[0] == static_cast<std::uint8_t>(st));
      const std::size_t body = f.size < kLinkMaxPayload - 1 ? f.size : kLinkMaxPayload - 1;
      FUZZ_CHECK(r[0].size == 1 + body && std::memcmp(r[0].payload + 1, f.payload, body) == 0);
    }
    // Whatever the board queued is a sequence of valid NAKs and responses.
    if (srv.tx_size() > 0) {
      for (const LinkFrame& f : frames_of(srv.tx_data(), srv.tx_size())) {
        const bool nak = f.type == static_cast<std::uint8_t>(LinkType::kNak) && f.size == 0;
        FUZZ_CHECK(nak || ((f.type & kLinkResponseBit) != 0 && f.size >= 1));
      }
      srv.consume_tx(srv.tx_size());
    }
  }
}

// The host end: one request after another (type and payload from the stream's events), time
// advancing 50 ms per event record.
void check_client(const std::vector<std::uint8_t>& s, const std::vector<std::size_t>& tick_at) {
  LinkClientConfig cfg;
  cfg.timeout_us = 100'000;
  cfg.max_tries = 4;
  LinkClient c(cfg);
  std::int64_t now = 0;
  std::uint8_t seq = 0;
  std::uint8_t type = 0;
  std::vector<std::uint8_t> sent;  // the request's frame (without the leading 00)
  std::uint32_t tx_count = 0;
  std::size_t next_tick = 0;
  auto take_tx = [&] {
    if (c.tx_size() == 0) return;
    FUZZ_CHECK(c.tx_data()[0] == 0);
    const std::vector<std::uint8_t> frame(c.tx_data() + 1, c.tx_data() + c.tx_size());
    if (tx_count == 0) {
      const std::vector<LinkFrame> f = frames_of(frame.data(), frame.size());
      FUZZ_CHECK(f.size() == 1 && f[0].type == type && f[0].seq == seq);
      sent = frame;
    } else {
      FUZZ_CHECK(frame == sent);  // a retransmission is the same bytes
    }
    ++tx_count;
    FUZZ_CHECK(tx_count <= cfg.max_tries);
    c.consume_tx();
  };
  auto start = [&](std::size_t i) {
    static const LinkType kTypes[] = {LinkType::kHello, LinkType::kStatus, LinkType::kPlanData,
                                      LinkType::kTimeGet};
    type = static_cast<std::uint8_t>(kTypes[i % 4]);
    std::uint8_t p[8] = {};
    FUZZ_CHECK(c.send(static_cast<LinkType>(type), p, i % 9, now));
    seq = static_cast<std::uint8_t>(seq + 1);
    tx_count = 0;
    take_tx();
  };
  start(0);
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (next_tick < tick_at.size() && tick_at[next_tick] == i) {
      ++next_tick;
      now += 50'000;
      const LinkClient::Event e = c.poll(now);
      take_tx();
      if (e == LinkClient::Event::kFailed) {
        FUZZ_CHECK(tx_count == cfg.max_tries && !c.busy());
        start(i);
      }
    }
    const LinkClient::Event e = c.on_byte(s[i], now);
    take_tx();
    if (e == LinkClient::Event::kResponse) {
      const LinkFrame& f = c.response();
      FUZZ_CHECK(f.type == (type | kLinkResponseBit) && f.seq == seq && f.size >= 1 && !c.busy());
      start(i + 1);
    } else if (e == LinkClient::Event::kFailed) {
      FUZZ_CHECK(tx_count == cfg.max_tries && !c.busy());
      start(i + 1);
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  std::vector<std::uint8_t> s;
  std::vector<std::size_t> events;
  if ((data[0] & 1u) != 0) {
    fuzz::StreamReader r{data + 1, size - 1};
    std::uint8_t arg = 0;
    for (int k; (k = fuzz::next_record(r, s, &arg)) >= 0;) {
      if (k == 3) events.push_back(s.size());
    }
  } else {
    s.assign(data + 1, data + size);
    for (std::size_t i = 0; i < s.size(); i += 97) events.push_back(i);
  }
  check_receiver(s);
  check_server(s, events);
  check_client(s, events);
  return 0;
}
