// Host side of the board protocols. See board_link.hpp.
#include "lazo/host/io/board_link.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <thread>

#include "lazo/base/crc32.hpp"
#include "lazo/host/io/errors.hpp"
#include "lazo/host/io/labosat_file.hpp"
#include "lazo/host/io/read_file.hpp"
#include "lazo/wire/plan_format.hpp"

namespace lazo::host {

std::string refusal_text(LinkType request, const BoardResponse& r) {
  if (r.status == LinkStatus::kOutsideLimits && r.body.size() >= kLinkPointRefusalBytes) {
    const LinkPointRefusal f = link_decode_point_refusal(r.body.data());
    return fmt::format("{}: axis {} {} (limits {:.6f}..{:.6f} deg)", to_string(r.status), f.axis,
                       f.position != 0 ? "stands outside them (PARK brings it back)" : "target",
                       f.min_udeg * 1e-6, f.max_udeg * 1e-6);
  }
  if (r.status != LinkStatus::kBusy) return to_string(r.status);
  const int state = link_busy_state(request, r.body.data(), r.body.size());
  return state < 0 ? std::string("busy")
                   : fmt::format("busy: {}", link_busy_text(static_cast<std::uint8_t>(state)));
}

BoardSession::BoardSession(Transport& t, LinkClientConfig cfg) : t_(t), client_(cfg) {
  t_.discard_input();
}

BoardResponse BoardSession::request(LinkType type, const std::vector<std::uint8_t>& payload) {
  if (!client_.send(type, payload.data(), payload.size(), host_mono_us()))
    throw RuntimeError(fmt::format("{}: request {} too long", t_.name(), to_string(type)));
  std::uint8_t buf[512];
  for (;;) {
    if (client_.tx_size() > 0) {
      t_.write_all(client_.tx_data(), client_.tx_size());
      client_.consume_tx();
    }
    const std::int64_t wait = client_.deadline_us() - host_mono_us();
    const std::size_t n = t_.read_some(buf, sizeof buf, wait > 0 ? wait : 0);
    const std::int64_t now = host_mono_us();
    for (std::size_t i = 0; i < n; ++i) {
      if (client_.on_byte(buf[i], now) == LinkClient::Event::kResponse) {
        const LinkFrame& f = client_.response();
        BoardResponse r{static_cast<LinkStatus>(f.payload[0]),
                        std::vector<std::uint8_t>(f.payload + 1, f.payload + f.size),
                        client_.last_rtt_us()};
        return r;
      }
    }
    if (client_.poll(host_mono_us()) == LinkClient::Event::kFailed)
      throw RuntimeError(fmt::format("{}: no answer from the board to {} ({} transmissions)",
                                     t_.name(), to_string(type), LinkClientConfig{}.max_tries));
  }
}

BoardResponse BoardSession::request_ok(LinkType type, const std::vector<std::uint8_t>& payload) {
  BoardResponse r = request(type, payload);
  if (r.status != LinkStatus::kOk)
    throw RuntimeError(
        fmt::format("{}: board refused {}: {}", t_.name(), to_string(type), refusal_text(type, r)));
  return r;
}

LinkHello BoardSession::hello() {
  std::vector<std::uint8_t> p(6);
  link_put_u16(p.data(), kLinkProtocolVersion);
  link_put_u32(p.data() + 2, 0x000100);  // host 0.1.0
  const BoardResponse r = request_ok(LinkType::kHello, p);
  if (r.body.size() < kLinkHelloBytes) throw RuntimeError(t_.name() + ": short HELLO answer");
  const LinkHello h = link_decode_hello(r.body.data());
  if (h.protocol_version != kLinkProtocolVersion)
    throw RuntimeError(fmt::format("{}: board speaks protocol version {}, this host {}", t_.name(),
                                   h.protocol_version, kLinkProtocolVersion));
  return h;
}

namespace {
// A board clock reading lazo can compute with: |t| <= 2^62 us (146,000 years either side of
// 1970), so that board - host never overflows. Anything else is a board fault, not a time.
std::int64_t board_clock(const std::string& name, std::int64_t t) {
  constexpr std::int64_t kMax = std::int64_t{1} << 62;
  if (t > kMax || t < -kMax)
    throw RuntimeError(fmt::format("{}: the board clock reads {} us, not a time", name, t));
  return t;
}
}  // namespace

std::pair<std::int64_t, std::int64_t> BoardSession::probe() {
  const std::int64_t t0 = host_utc_us();
  const BoardResponse r = request_ok(LinkType::kTimeGet, {});
  const std::int64_t t1 = host_utc_us();
  if (r.body.size() < 9) throw RuntimeError(t_.name() + ": short TIME_GET answer");
  const std::int64_t board = board_clock(t_.name(), link_get_i64(r.body.data()));
  return {board - (t0 + t1) / 2, t1 - t0};
}

ClockSync BoardSession::sync_clock(int probes, std::int64_t threshold_us, bool force) {
  ClockSync s{};
  auto best = [&](int n) {
    std::pair<std::int64_t, std::int64_t> b{0, INT64_MAX};
    for (int i = 0; i < n; ++i) {
      const auto p = probe();
      if (p.second < b.second) b = p;
    }
    return b;
  };
  const auto before = best(probes);
  s.offset_before_us = before.first;
  s.rtt_us = before.second;
  s.corrected = force || std::llabs(before.first) > threshold_us;
  if (s.corrected) {
    // The board applies TIME_SET about half a round trip after we send it.
    std::vector<std::uint8_t> p(8);
    link_put_i64(p.data(), host_utc_us() + before.second / 2);
    request_ok(LinkType::kTimeSet, p);
  }
  const auto after = best(probes);
  s.offset_after_us = after.first;
  s.rtt_us = std::min(s.rtt_us, after.second);
  return s;
}

LinkBoardStatus BoardSession::status() {
  const BoardResponse r = request_ok(LinkType::kStatus, {});
  if (r.body.size() < kLinkStatusBytes) throw RuntimeError(t_.name() + ": short STATUS answer");
  gps_.reset();
  if (r.body.size() >= kLinkStatusGpsOffset + kLinkStatusGpsBytes)
    gps_ = link_decode_status_gps(r.body.data() + kLinkStatusGpsOffset);
  motion_.reset();
  if (r.body.size() >= kLinkStatusMotionOffset + kLinkStatusMotionBytes)
    motion_ = link_decode_status_motion(r.body.data() + kLinkStatusMotionOffset);
  mount_.reset();
  if (r.body.size() >= kLinkStatusMountOffset + kLinkStatusMountBytes)
    mount_ = link_decode_status_mount(r.body.data() + kLinkStatusMountOffset);
  LinkBoardStatus s = link_decode_status(r.body.data());
  s.clock_utc_us = board_clock(t_.name(), s.clock_utc_us);  // lazo board status computes the offset
  return s;
}

LinkPointTarget BoardSession::point(const LinkPoint& p) {
  std::vector<std::uint8_t> payload(kLinkPointBytes);
  link_encode_point(p, payload.data());
  const BoardResponse r = request_ok(LinkType::kPoint, payload);
  if (r.body.size() < kLinkPointTargetBytes) throw RuntimeError(t_.name() + ": short POINT answer");
  return link_decode_point_target(r.body.data());
}

void BoardSession::set_lead(std::uint32_t lead_s) {
  std::vector<std::uint8_t> p(4);
  link_put_u32(p.data(), lead_s);
  request_ok(LinkType::kConfig, p);
}

UploadResult BoardSession::upload(const std::vector<std::uint8_t>& plan, PlanKind kind,
                                  const std::function<void(std::size_t, std::size_t)>& progress) {
  UploadResult res{};
  std::vector<std::uint8_t> begin(9);
  const std::uint32_t crc = crc32(plan.data(), plan.size());
  link_put_u32(begin.data(), static_cast<std::uint32_t>(plan.size()));
  link_put_u32(begin.data() + 4, crc);
  begin[8] = static_cast<std::uint8_t>(kind);
  const BoardResponse b = request_ok(LinkType::kPlanBegin, begin);
  std::uint32_t off = b.body.size() >= 4 ? link_get_u32(b.body.data()) : 0;
  if (off > plan.size()) off = 0;
  res.resumed_at = off;
  if (progress) progress(off, plan.size());
  while (off < plan.size()) {
    const std::size_t n = std::min<std::size_t>(kLinkPlanChunk, plan.size() - off);
    std::vector<std::uint8_t> p(4 + n);
    link_put_u32(p.data(), off);
    std::memcpy(p.data() + 4, plan.data() + off, n);
    const BoardResponse r = request(LinkType::kPlanData, p);
    if (r.body.size() < 4) throw RuntimeError(t_.name() + ": short PLAN_DATA answer");
    const std::uint32_t next = link_get_u32(r.body.data());
    if (r.status == LinkStatus::kBadOffset && next <= plan.size()) {
      off = next;  // realign (a retransmitted chunk was already stored)
      continue;
    }
    if (r.status != LinkStatus::kOk)
      throw RuntimeError(fmt::format("{}: board refused plan data at byte {}: {}", t_.name(), off,
                                     refusal_text(LinkType::kPlanData, r)));
    // The board acknowledges exactly the chunk it stored (docs/protocol.md 2.3): anything else
    // would make the host skip or repeat data it believes stored.
    if (next != off + n)
      throw RuntimeError(fmt::format(
          "{}: board acknowledged plan data at byte {} with next offset {}, expected {}", t_.name(),
          off, next, off + n));
    off = next;
    if (progress) progress(off, plan.size());
  }
  const BoardResponse c = request(LinkType::kPlanCommit, {});
  if (c.status != LinkStatus::kOk)
    throw RuntimeError(fmt::format("{}: board did not store the plan: {}", t_.name(),
                                   refusal_text(LinkType::kPlanCommit, c)));
  if (c.body.size() < 8) throw RuntimeError(t_.name() + ": short PLAN_COMMIT answer");
  res.plan_id = link_get_u32(c.body.data());
  res.seq = link_get_u32(c.body.data() + 4);
  res.retransmissions = client_.retransmissions();
  res.naks = client_.naks_received();
  if (res.plan_id != crc)
    throw RuntimeError(fmt::format("{}: board stored plan {:08x}, not the one sent ({:08x})",
                                   t_.name(), res.plan_id, crc));
  return res;
}

// ---- plan files -----------------------------------------------------------------------------

void decode_native_plan(const std::vector<std::uint8_t>& d, const std::string& name,
                        NativePlanArrays* out) {
  char text[300];
  const auto info = inspect_plan(d.data(), d.size());
  if (!info) {
    describe(info.error(), text, sizeof text);
    throw InputError(name + ": " + text);
  }
  out->info = *info;
  out->kf.resize(info->keyframe_count);
  out->win.resize(info->window_count);
  const auto v = decode_plan(d.data(), d.size(), out->kf.data(), out->kf.size(), out->win.data(),
                             out->win.size());
  if (!v) {
    describe(v.error(), text, sizeof text);
    throw InputError(name + ": " + text);
  }
  out->view = *v;
}

PlanFile read_plan_file(const std::string& path) {
  PlanFile pf{};
  const std::vector<std::uint8_t> d = read_file_bytes(path, "a plan file");
  if (d.size() >= 8 && std::memcmp(d.data(), kPlanMagic, 8) == 0) {
    NativePlanArrays p;
    decode_native_plan(d, path, &p);
    const PlanHeader& h = p.view.header;
    pf.kind = PlanKind::kNative;
    pf.bytes.assign(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(p.info.total_bytes));
    pf.pass_start = h.start + p.kf.front().t_us;
    pf.pass_end = h.start + p.kf.back().t_us;
    pf.mount = h.mount;
    for (int i = 0; i < 2; ++i)
      pf.first_deg[i] = deg_from_usteps(h.mount.axis[i], p.kf.front().pos_usteps[i]);
    return pf;
  }
  if (d.size() >= 8 && std::memcmp(d.data(), kLabosatFileMagic, 8) == 0) {
    const LabosatFile f = decode_labosat_file(d, path);
    const LabosatHeader& h = f.header;
    pf.kind = PlanKind::kLabosat;
    pf.labosat = h;
    pf.words = f.words;
    // The board's stored form (firmware/app/src/app_support.cpp): 6 header u32, then the words.
    pf.bytes.resize(24 + 4 * pf.words.size());
    put_u32_be(h.reference_time_s, pf.bytes.data());
    put_u32_be(h.word_count, pf.bytes.data() + 4);
    put_u32_be(static_cast<std::uint32_t>(h.start_el_steps), pf.bytes.data() + 8);
    put_u32_be(h.culmination_ms, pf.bytes.data() + 12);
    put_u32_be(static_cast<std::uint32_t>(static_cast<std::int32_t>(h.az_direction)),
               pf.bytes.data() + 16);
    put_u32_be(static_cast<std::uint32_t>(h.start_az_steps), pf.bytes.data() + 20);
    std::memcpy(pf.bytes.data() + 24, d.data() + kLabosatFileHeaderBytes, 4 * pf.words.size());
    pf.pass_start = Instant::from_unix_s(h.reference_time_s);
    pf.pass_end = pf.pass_start +
                  (pf.words.empty() ? 0 : static_cast<std::int64_t>(pf.words.back() >> 8) * 1000);
    pf.first_deg[0] = h.start_az_steps *
                      kLabosatDefaultDegPerStep;  // the board's labosat step size
    pf.first_deg[1] = h.start_el_steps * kLabosatDefaultDegPerStep;
    return pf;
  }
  throw InputError(
      path + ": neither a lazo plan (magic 89 4C 5A 50) nor a labosat-v1 file (magic LABOSAT1)");
}

// ---- labosat-v1 host ------------------------------------------------------------------------

namespace {
void wait_ack(Transport& t, const LabosatUploadOptions& o, const char* stage) {
  std::uint8_t b = 0;
  const std::int64_t deadline = host_mono_us() + o.ack_timeout_us;
  for (;;) {
    const std::int64_t left = deadline - host_mono_us();
    if (left <= 0)
      throw RuntimeError(
          fmt::format("{}: labosat-v1: no 0x01 from the board after {}", t.name(), stage));
    if (t.read_some(&b, 1, left) == 1) break;
  }
  if (b == kLabosatAck) return;
  if (b == kLabosatStoreFailed)
    throw RuntimeError(fmt::format("{}: labosat-v1: the board reports a failure (0x02) after {}",
                                   t.name(), stage));
  throw RuntimeError(
      fmt::format("{}: labosat-v1: unexpected byte 0x{:02X} after {}", t.name(), b, stage));
}
}  // namespace

void labosat_upload(Transport& t, const LabosatHeader& h, const std::vector<std::uint32_t>& words,
                    const LabosatUploadOptions& o,
                    const std::function<void(std::size_t, std::size_t)>& progress) {
  t.discard_input();
  std::uint8_t buf[16];
  // 1. 01 -> 01
  buf[0] = kLabosatAck;
  t.write_all(buf, 1);
  wait_ack(t, o, "stage 1 (hello)");
  // 2. the current unix time at the next whole second
  std::int64_t now = host_utc_us();
  if (o.wait_whole_second) {
    const std::int64_t next = (now / 1'000'000 + 1) * 1'000'000;
    std::this_thread::sleep_for(std::chrono::microseconds(next - now));
    now = host_utc_us();
  }
  const auto secs = static_cast<std::uint32_t>(now / 1'000'000);
  (void)labosat_u32_payload(secs, buf, sizeof buf);
  t.write_all(buf, kLabosatU32Bytes);
  wait_ack(t, o, "stage 2 (clock)");
  // 3. the alarm = reference time
  (void)labosat_u32_payload(h.reference_time_s, buf, sizeof buf);
  t.write_all(buf, kLabosatU32Bytes);
  wait_ack(t, o, "stage 3 (alarm)");
  // 4. points, start elevation, culmination
  const auto pp = labosat_params_payload(h, buf, sizeof buf);
  if (!pp) throw InputError("labosat-v1: the header cannot be sent (start elevation below home)");
  t.write_all(buf, *pp);
  wait_ack(t, o, "stage 4 (parameters)");
  // 5. direction and start azimuth as text
  const auto tp = labosat_text_payload(h, buf, sizeof buf);
  if (!tp) {
    char text[200];
    describe(tp.error(), text, sizeof text);
    throw InputError(std::string("labosat-v1: ") + text);
  }
  t.write_all(buf, *tp);
  wait_ack(t, o, "stage 5 (direction, start azimuth)");
  // 6. the words, pausing where the reference host pauses (labosat_host_waits_before: its
  // counter is incremented before each word and it waits for 01 when the counter is a multiple
  // of 1000): 999 words, 01, 1000 words, 01, ... The board writes each block to EEPROM meanwhile.
  std::vector<std::uint8_t> block(4 * kLabosatWordsPerBlock);
  const std::size_t blocks = labosat_block_count(words.size());
  for (std::size_t k = 0; k < blocks; ++k) {
    const std::size_t first = labosat_block_first(k), n = labosat_block_size(words.size(), k);
    if (k > 0) wait_ack(t, o, fmt::format("{} of the {} words", first, words.size()).c_str());
    const auto wp = labosat_words_payload(words.data(), first, n, block.data(), block.size());
    t.write_all(block.data(), *wp);
    if (progress) progress(first + n, words.size());
  }
  // 7. 01 stored, 02 EEPROM failure
  wait_ack(t, o, "stage 7 (the board storing the points)");
}

}  // namespace lazo::host
