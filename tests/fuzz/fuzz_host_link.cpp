// The host side of the lazo native protocol: host BoardSession (board_link.hpp, what `lazo
// upload` and `lazo board` run) decoding whatever a board answers, over an in-memory transport
// whose "board" follows a script from the input.
// Input: byte 0 picks the session (0 HELLO, 1 STATUS, 2 TIME_GET clock sync, 3 upload of a
// 3 kB plan, 4 CONFIG; + 8 = HELLO first). Then, for every read the host makes, a script
// record: ctl byte c:
//   c % 8 = 0  a response to the host's last request: status (next byte % 20) and a body of
//              (c >> 3) bytes from the input
//           1  the same, with the body the request expects (HELLO: a valid hello with the next
//              byte as protocol version low byte; PLAN_BEGIN: offset u32 from the input;
//              PLAN_DATA: the host's offset + its byte count; PLAN_COMMIT: the plan's CRC and a
//              seq; TIME_GET: host time + an i32 offset from the input) and status ok
//           2  a NAK               3  a response with the wrong seq or type
//           4  (c >> 3) raw bytes   5  the response frame damaged
//           6  nothing this time (a timeout of the host's read)
//           7  a response, the body from the input, status ok
// The input running out closes the connection. Properties:
//   - a session ends normally or with a RuntimeError / InputError of one non-empty line;
//   - every frame the host writes is valid; a new request has seq + 1, a retransmission is
//     the same bytes; it sends a request at most 8 times;
//   - every PLAN_DATA it sends carries the plan's own bytes at a valid offset; the progress it
//     reports never exceeds the plan;
//   - an upload that returns was answered PLAN_COMMIT ok with the plan's CRC.
#include <cstring>
#include <string>
#include <vector>

#include "fuzz.hpp"
#include "lazo/base/crc32.hpp"
#include "lazo/host/io/board_link.hpp"
#include "lazo/host/io/transport.hpp"
#include "link_stream.hpp"

using namespace lazo;
using namespace lazo::host;

namespace {

std::vector<std::uint8_t> make_plan_bytes() {
  std::vector<std::uint8_t> p(3000);
  for (std::size_t i = 0; i < p.size(); ++i)
    p[i] = static_cast<std::uint8_t>((i * 131u) ^ (i >> 3));
  return p;
}
const std::vector<std::uint8_t> kPlan = make_plan_bytes();

class ScriptTransport : public Transport {
 public:
  ScriptTransport(const std::uint8_t* d, std::size_t n) : r_{d, n} {}

  void write_all(const std::uint8_t* data, std::size_t n) override {
    for (std::size_t i = 0; i < n; ++i) {
      const LinkReceiver::Result res = rx_.push(data[i]);
      FUZZ_CHECK(res != LinkReceiver::Result::kBadFrame);
      if (res != LinkReceiver::Result::kFrame) {
        if (data[i] != 0) cur_.push_back(data[i]);
        continue;
      }
      const LinkFrame& f = rx_.frame();
      if (have_ && f.seq == last_.seq && f.type == last_.type) {
        FUZZ_CHECK(cur_ == last_wire_);  // a retransmission: the same bytes
        FUZZ_CHECK(++tries_ <= LinkClientConfig{}.max_tries);
      } else {
        FUZZ_CHECK(!have_ || f.seq == static_cast<std::uint8_t>(last_.seq + 1));
        tries_ = 1;
      }
      if (f.type == static_cast<std::uint8_t>(LinkType::kPlanData)) {
        FUZZ_CHECK(f.size > 4);
        const std::uint32_t off = link_get_u32(f.payload);
        const std::size_t n_data = f.size - 4;
        FUZZ_CHECK(off + n_data <= kPlan.size() &&
                   std::memcmp(f.payload + 4, kPlan.data() + off, n_data) == 0);
      }
      last_ = f;
      last_wire_ = cur_;
      cur_.clear();
      have_ = true;
    }
  }

  std::size_t read_some(std::uint8_t* buf, std::size_t cap, std::int64_t) override {
    if (pending_.empty()) script();
    const std::size_t n = std::min(cap, pending_.size());
    if (n == 0) return 0;  // a silent record: the host's read times out
    std::memcpy(buf, pending_.data(), n);
    pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(n));
    return n;
  }
  void discard_input() override { pending_.clear(); }
  [[nodiscard]] const std::string& name() const override { return name_; }

 private:
  std::uint8_t take() {
    std::uint8_t b = 0;
    if (!r_.take(&b)) throw RuntimeError("fuzz: connection closed");
    return b;
  }
  void respond(LinkStatus st, const std::vector<std::uint8_t>& body, std::uint8_t type_xor = 0,
               std::uint8_t seq_add = 0) {
    std::vector<std::uint8_t> p(1, static_cast<std::uint8_t>(st));
    p.insert(p.end(), body.begin(), body.end());
    if (p.size() > kLinkMaxPayload) p.resize(kLinkMaxPayload);
    fuzz::append_frame(pending_,
                       static_cast<std::uint8_t>((last_.type | kLinkResponseBit) ^ type_xor),
                       static_cast<std::uint8_t>(last_.seq + seq_add), p.data(), p.size());
  }
  std::vector<std::uint8_t> body_from_input(std::size_t n) {
    std::vector<std::uint8_t> b(n);
    for (auto& x : b) x = take();
    return b;
  }
  std::vector<std::uint8_t> expected_body() {
    std::vector<std::uint8_t> b;
    switch (static_cast<LinkType>(last_.type)) {
      case LinkType::kHello: {
        LinkHello h;
        h.protocol_version = take();
        h.storage_bytes = 65472;
        b.resize(kLinkHelloBytes);
        link_encode_hello(h, b.data());
        break;
      }
      case LinkType::kPlanBegin: b = body_from_input(4); break;
      case LinkType::kPlanData:
        b.resize(4);
        link_put_u32(b.data(),
                     link_get_u32(last_.payload) + static_cast<std::uint32_t>(last_.size - 4));
        break;
      case LinkType::kPlanCommit:
        b.resize(8);
        link_put_u32(b.data(), crc32(kPlan.data(), kPlan.size()));
        link_put_u32(b.data() + 4, take());
        break;
      case LinkType::kTimeGet: {
        b.resize(9);
        const auto off = static_cast<std::int32_t>(link_get_u32(body_from_input(4).data()));
        link_put_i64(b.data(), host_utc_us() + off);
        b[8] = 1;
        break;
      }
      case LinkType::kStatus: b = body_from_input(kLinkStatusBytes); break;
      default: break;
    }
    return b;
  }
  void script() {
    const std::uint8_t c = take();
    if (!have_) return;
    switch (c % 8) {
      case 0: {
        const auto st = static_cast<LinkStatus>(take() % 20);
        respond(st, body_from_input(c >> 3));
        break;
      }
      case 1: respond(LinkStatus::kOk, expected_body()); break;
      case 2:
        fuzz::append_frame(pending_, static_cast<std::uint8_t>(LinkType::kNak), last_.seq, nullptr,
                           0);
        break;
      case 3:
        respond(LinkStatus::kOk, body_from_input(c >> 3), (c & 8u) != 0 ? 0x40 : 0,
                (c & 8u) != 0 ? 0 : 1);
        break;
      case 4: {
        const std::vector<std::uint8_t> raw = body_from_input(c >> 3);
        pending_.insert(pending_.end(), raw.begin(), raw.end());
        break;
      }
      case 5: {
        respond(LinkStatus::kOk, expected_body());
        pending_[1 + take() % (pending_.size() - 2)] ^= 0x21;
        break;
      }
      case 6: break;
      default: respond(LinkStatus::kOk, body_from_input(c >> 3)); break;
    }
  }

  fuzz::StreamReader r_;
  LinkReceiver rx_;
  std::vector<std::uint8_t> cur_, last_wire_, pending_;
  LinkFrame last_{};
  bool have_ = false;
  std::uint32_t tries_ = 0;
  std::string name_ = "fuzz-board";
};

template <class F>
void session(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    const std::string_view m = e.what();
    FUZZ_CHECK(!m.empty() && m.find('\n') == std::string_view::npos);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0 || size > 8192) return 0;
  ScriptTransport t(data + 1, size - 1);
  LinkClientConfig cfg;
  cfg.timeout_us = 1000;  // the script answers at once; a silent record is a timeout
  session([&] {
    BoardSession s(t, cfg);
    if ((data[0] & 8u) != 0) (void)s.hello();
    switch (data[0] % 8) {
      case 0: (void)s.hello(); break;
      case 1: (void)s.status(); break;
      case 2: (void)s.sync_clock(4); break;
      case 3: {
        std::size_t last = 0;
        const UploadResult u = s.upload(kPlan, PlanKind::kNative,
                                        [&](std::size_t done, std::size_t total) {
                                          FUZZ_CHECK(total == kPlan.size() && done <= total);
                                          last = done;
                                        });
        FUZZ_CHECK(u.plan_id == crc32(kPlan.data(), kPlan.size()));
        FUZZ_CHECK(last <= kPlan.size());
        break;
      }
      default: s.set_lead(60); break;
    }
  });
  return 0;
}
