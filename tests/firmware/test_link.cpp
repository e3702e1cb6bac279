// The native protocol and the plan store, in process: the core LinkClient (host end) talks to
// the firmware Tracker on a VirtualBoard (memory EEPROM, unpaced clock) through a byte channel
// the test can damage or cut. Checks COBS, NAK + retransmission of a corrupted frame, timeout
// retransmission of a lost frame, resume after a disconnect, and that a power cut at ANY
// EEPROM page write of a transfer leaves a consistent stored plan (the old or the new one).
#include <gtest/gtest.h>

#include <functional>
#include <memory>
#include <random>
#include <vector>

#include "link_rig.hpp"

namespace lazo {
namespace {

using test::kBoot;
using test::make_plan;
using test::Rig;
using vboard::VirtualBoardOptions;

TEST(Link, CobsRoundTripAndFraming) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<std::uint8_t> in(rng() % 700);
    for (auto& b : in) b = static_cast<std::uint8_t>(rng() % 4 == 0 ? 0 : rng());
    if (trial == 1) in.assign(254, 7);
    if (trial == 2) in.assign(255, 0);
    std::vector<std::uint8_t> enc(in.size() + in.size() / 254 + 2), dec(in.size() + 1);
    const std::size_t m = cobs_encode(in.data(), in.size(), enc.data(), enc.size());
    ASSERT_GT(m, 0u);
    for (std::size_t i = 0; i < m; ++i) ASSERT_NE(enc[i], 0) << "COBS output holds no zero";
    const std::size_t k = cobs_decode(enc.data(), m, dec.data(), dec.size());
    ASSERT_EQ(k, in.size());
    dec.resize(k);
    ASSERT_EQ(dec, in);
  }
  // A frame survives the receiver byte by byte; a flipped bit is reported as a bad frame.
  std::uint8_t payload[40];
  for (int i = 0; i < 40; ++i) payload[i] = static_cast<std::uint8_t>(i * 7);
  std::uint8_t wire[kLinkMaxEncoded];
  const std::size_t n = link_build_frame(0x11, 9, payload, sizeof payload, wire);
  LinkReceiver rx;
  for (std::size_t i = 0; i + 1 < n; ++i) ASSERT_EQ(rx.push(wire[i]), LinkReceiver::Result::kNone);
  ASSERT_EQ(rx.push(wire[n - 1]), LinkReceiver::Result::kFrame);
  EXPECT_EQ(rx.frame().type, 0x11);
  EXPECT_EQ(rx.frame().seq, 9);
  EXPECT_EQ(rx.frame().size, sizeof payload);
  wire[5] ^= 0x10;
  for (std::size_t i = 0; i + 1 < n; ++i) rx.push(wire[i]);
  EXPECT_EQ(rx.push(wire[n - 1]), LinkReceiver::Result::kBadFrame);
}

TEST(Link, HelloStatusAndUpload) {
  Rig r;
  LinkClient c;
  std::vector<std::uint8_t> body;
  ASSERT_EQ(r.request(c, LinkType::kHello, {1, 0, 0, 0, 0, 0}, &body), LinkStatus::kOk);
  const LinkHello h = link_decode_hello(body.data());
  EXPECT_EQ(h.protocol_version, kLinkProtocolVersion);
  EXPECT_EQ(h.board_id, r.opts.board_id);
  EXPECT_EQ(h.storage_bytes,
            65536u - 64u - 2u * 192u);  // a slot less its header page and the mount area
  EXPECT_EQ(h.firmware_version, fw::kFirmwareVersion);
  const auto plan = make_plan(kBoot + 3600 * kMicrosPerSecond, 300, 0);
  ASSERT_GT(plan.size(), 1000u);
  ASSERT_TRUE(r.upload(c, plan));
  ASSERT_EQ(r.request(c, LinkType::kStatus, {}, &body), LinkStatus::kOk);
  const LinkBoardStatus s = link_decode_status(body.data());
  EXPECT_EQ(s.plan_id, crc32(plan.data(), plan.size()));
  EXPECT_EQ(s.plan_seq, 1u);
  EXPECT_EQ(s.state, static_cast<std::uint8_t>(fw::TrackerState::kArmed));
  EXPECT_EQ(s.alarm_utc_us, (kBoot + 3600 * kMicrosPerSecond - 60 * kMicrosPerSecond).utc_us);
  EXPECT_EQ(s.pass_end_utc_us - s.pass_start_utc_us, 299 * kMicrosPerSecond);
  EXPECT_GT(s.motor_on_ms, 359'000u);  // 299 s + 60 s lead (+ tail)
}

TEST(Link, CorruptedFrameIsNakedAndResent) {
  Rig r;
  LinkClient c;
  ASSERT_EQ(r.request(c, LinkType::kHello, {1, 0, 0, 0, 0, 0}), LinkStatus::kOk);
  const auto plan = make_plan(kBoot + 3600 * kMicrosPerSecond, 300, 0);
  // Flip one bit in the 3rd frame's body: CRC fails, the board NAKs, the client resends.
  int zeros = 0, pos = 0;
  bool flipped = false;
  r.to_board = [&](std::uint8_t& b) {
    if (b == 0) {
      ++zeros;
      pos = 0;
      return true;
    }
    if (!flipped && zeros >= 5 && ++pos == 20) {
      b ^= 0x04;
      flipped = true;
    }
    return true;
  };
  ASSERT_TRUE(r.upload(c, plan));
  EXPECT_TRUE(flipped);
  EXPECT_GE(c.naks_received(), 1u);
  EXPECT_GE(c.retransmissions(), 1u);
  std::vector<std::uint8_t> body;
  ASSERT_EQ(r.request(c, LinkType::kStatus, {}, &body), LinkStatus::kOk);
  EXPECT_EQ(link_decode_status(body.data()).plan_id, crc32(plan.data(), plan.size()));
}

TEST(Link, LostFrameTimesOutAndIsResent) {
  Rig r;
  LinkClient c;
  int frames = 0;
  bool dropping = false;
  r.to_board = [&](std::uint8_t& b) {
    if (b == 0 && ++frames == 4) dropping = true;  // drop the whole 2nd frame after the hello
    if (b == 0 && frames == 6) dropping = false;
    return !dropping;
  };
  ASSERT_EQ(r.request(c, LinkType::kHello, {1, 0, 0, 0, 0, 0}), LinkStatus::kOk);
  ASSERT_TRUE(r.upload(c, make_plan(kBoot + 3600 * kMicrosPerSecond, 100, 0)));
  EXPECT_GE(c.retransmissions(), 1u);
}

TEST(Link, CutMidTransferResumesAndOldPlanStaysUntilCommit) {
  Rig r;
  const auto old_plan = make_plan(kBoot + 3600 * kMicrosPerSecond, 50, 7);
  const auto new_plan = make_plan(kBoot + 7200 * kMicrosPerSecond, 400, 0);
  {
    LinkClient c;
    ASSERT_TRUE(r.upload(c, old_plan));
  }
  std::uint32_t resumed = 0;
  {
    LinkClient c;  // first session: cut after 5 data frames
    ASSERT_EQ(r.request(c, LinkType::kHello, {1, 0, 0, 0, 0, 0}), LinkStatus::kOk);
    EXPECT_FALSE(r.upload(c, new_plan, &resumed, 5));
    EXPECT_EQ(resumed, 0u);
  }
  std::vector<std::uint8_t> body;
  LinkClient c2;  // a new host session: the board still holds the old plan, and resumes
  ASSERT_EQ(r.request(c2, LinkType::kHello, {1, 0, 0, 0, 0, 0}), LinkStatus::kOk);
  ASSERT_EQ(r.request(c2, LinkType::kStatus, {}, &body), LinkStatus::kOk);
  EXPECT_EQ(link_decode_status(body.data()).plan_id, crc32(old_plan.data(), old_plan.size()));
  ASSERT_TRUE(r.upload(c2, new_plan, &resumed));
  EXPECT_EQ(resumed, 5 * kLinkPlanChunk);
  ASSERT_EQ(r.request(c2, LinkType::kStatus, {}, &body), LinkStatus::kOk);
  const LinkBoardStatus s = link_decode_status(body.data());
  EXPECT_EQ(s.plan_id, crc32(new_plan.data(), new_plan.size()));
  EXPECT_EQ(s.plan_seq, 2u);
  // After a reboot the new plan is the one loaded.
  VirtualBoardOptions o = r.opts;
  o.eeprom_initial = r.board->eeprom();
  Rig again(o);
  EXPECT_EQ(again.tracker->store().active_header().crc, crc32(new_plan.data(), new_plan.size()));
  EXPECT_EQ(again.tracker->state(), fw::TrackerState::kArmed);
}

TEST(Link, CommitRefusesWrongCrcAndKeepsOldPlan) {
  Rig r;
  LinkClient c;
  const auto old_plan = make_plan(kBoot + 3600 * kMicrosPerSecond, 50, 7);
  ASSERT_TRUE(r.upload(c, old_plan));
  auto bad = make_plan(kBoot + 7200 * kMicrosPerSecond, 60, 0);
  std::vector<std::uint8_t> begin(9), body;
  link_put_u32(begin.data(), static_cast<std::uint32_t>(bad.size()));
  link_put_u32(begin.data() + 4, crc32(bad.data(), bad.size()) ^ 1u);  // announced CRC wrong
  begin[8] = 1;
  ASSERT_EQ(r.request(c, LinkType::kPlanBegin, begin, &body), LinkStatus::kOk);
  for (std::uint32_t off = 0; off < bad.size();) {
    const std::size_t n = std::min<std::size_t>(kLinkPlanChunk, bad.size() - off);
    std::vector<std::uint8_t> p(4 + n);
    link_put_u32(p.data(), off);
    std::copy(bad.begin() + off, bad.begin() + static_cast<std::ptrdiff_t>(off + n), p.begin() + 4);
    ASSERT_EQ(r.request(c, LinkType::kPlanData, p, &body), LinkStatus::kOk);
    off = link_get_u32(body.data());
  }
  EXPECT_EQ(r.request(c, LinkType::kPlanCommit, {}), LinkStatus::kCrcMismatch);
  ASSERT_EQ(r.request(c, LinkType::kStatus, {}, &body), LinkStatus::kOk);
  EXPECT_EQ(link_decode_status(body.data()).plan_id, crc32(old_plan.data(), old_plan.size()));
}

// Line noise: random bytes (with many 00 and 01, so both the frame receiver and the labosat-v1
// start are hit) must not crash the board or lock it: afterwards a normal upload works.
TEST(Link, RandomNoiseThenNormalUpload) {
  Rig r;
  std::mt19937 rng(11);
  for (int burst = 0; burst < 50; ++burst) {
    std::vector<std::uint8_t> noise(rng() % 600);
    for (auto& b : noise) b = static_cast<std::uint8_t>(rng() % 3 == 0 ? rng() % 2 : rng());
    r.board->feed_input(noise.data(), noise.size());
    for (int i = 0; i < 50; ++i) {
      r.tracker->poll();
      r.board->advance_to(r.board->micros() + 1000);
    }
    (void)r.board->take_output();
  }
  // Noise that ends like a labosat-v1 start ("00 01"), then silence for longer than the legacy
  // idle timeout, then a real host.
  const std::uint8_t start[2] = {0x00, 0x01};
  r.board->feed_input(start, 2);
  for (int i = 0; i < 70; ++i) {
    r.tracker->poll();
    r.board->advance_to(r.board->micros() + 100'000);
  }
  (void)r.board->take_output();
  LinkClient c;
  ASSERT_EQ(r.request(c, LinkType::kHello, {1, 0, 0, 0, 0, 0}), LinkStatus::kOk);
  const auto plan = make_plan(kBoot + 3600 * kMicrosPerSecond, 100, 0);
  ASSERT_TRUE(r.upload(c, plan));
  EXPECT_EQ(r.tracker->store().active_header().crc, crc32(plan.data(), plan.size()));
}

// Easycomm II on the same port: queries, version, a set-point move through the
// executor; a partial Easycomm line cut by a native frame's 00 does not hide the frame.
TEST(Tracker, EasycommQueriesMovesAndYieldsToANativeFrame) {
  Rig r;
  auto say = [&](const std::string& line) {
    r.board->feed_input(reinterpret_cast<const std::uint8_t*>(line.data()), line.size());
    std::string out;
    for (int i = 0; i < 20; ++i) {
      r.tracker->poll();
      r.board->advance_to(r.board->micros() + 1000);
      for (std::uint8_t b : r.board->take_output()) out.push_back(static_cast<char>(b));
    }
    return out;
  };
  EXPECT_EQ(say("AZ EL \n"), "AZ0.0 EL0.0\n");
  EXPECT_EQ(say("VE\n"), std::string("VE") + fw::kFirmwareVersionText + "\n");
  EXPECT_EQ(say("AZ10.0 EL-5.0\n"), "");  // el -5 is outside the default mount's 0..90: az only
  EXPECT_EQ(r.tracker->state(), fw::TrackerState::kSlewing);
  for (int i = 0; i < 5000 && r.tracker->state() == fw::TrackerState::kSlewing; ++i) {
    r.tracker->poll();
    r.board->advance_to(r.board->micros() + 1000);
  }
  EXPECT_NE(r.tracker->state(), fw::TrackerState::kSlewing);
  EXPECT_EQ(r.tracker->position()[0], 178);  // 10 / 0.05625 = 177.8
  EXPECT_EQ(r.tracker->position()[1], 0);
  EXPECT_EQ(say("AZ\n"), "AZ10.0\n");
  EXPECT_EQ(say("EL\n"), "EL0.0\n");
  EXPECT_EQ(say("AZ-350\n"), "");  // = 10 deg: already there, no move
  EXPECT_EQ(r.tracker->state(), fw::TrackerState::kNoPlan);
  EXPECT_EQ(r.tracker->position()[0], 178);
  (void)say("AZ12 EL");  // a partial line, then a native request at once
  LinkClient c;
  ASSERT_EQ(r.request(c, LinkType::kHello, {1, 0, 0, 0, 0, 0}), LinkStatus::kOk);
}

// Wake-up at the alarm, homing, and the homing timeout: error status, motors off.
TEST(Tracker, WakesAtTheAlarmAndHomingTimesOutWithMotorsOff) {
  VirtualBoardOptions o;
  o.el_above_switch_steps = 100000000;  // the switch is never reached
  Rig r(o);
  LinkClient c;
  const Instant start = kBoot + 600 * kMicrosPerSecond;
  ASSERT_TRUE(r.upload(c, make_plan(start, 50, 0)));
  ASSERT_EQ(r.tracker->state(), fw::TrackerState::kArmed);
  const std::int64_t alarm_us = (start - 60 * kMicrosPerSecond) - kBoot;  // micros() of the alarm
  while (r.board->micros() < alarm_us - 1000) {
    r.tracker->poll();
    r.board->advance_to(std::min(alarm_us - 1000, r.board->micros() + 100'000));
  }
  r.tracker->poll();
  EXPECT_EQ(r.tracker->state(), fw::TrackerState::kArmed);
  EXPECT_FALSE(r.board->drivers());
  r.board->advance_to(alarm_us);
  r.tracker->poll();
  EXPECT_EQ(r.tracker->state(), fw::TrackerState::kHoming);
  EXPECT_TRUE(r.board->drivers());
  while (r.tracker->state() == fw::TrackerState::kHoming &&
         r.board->micros() < alarm_us + 70'000'000) {
    r.tracker->poll();
    r.board->advance_to(r.board->micros() + 1000);
  }
  EXPECT_EQ(r.tracker->state(), fw::TrackerState::kError);
  EXPECT_EQ(r.tracker->last_error(), fw::TrackerError::kHomeTimeout);
  EXPECT_FALSE(r.board->drivers());
  EXPECT_EQ(r.board->steps_while_off(), 0u);
  const double waited_s = static_cast<double>(r.board->micros() - alarm_us) * 1e-6;
  EXPECT_NEAR(waited_s, 60.0, 0.1);  // TrackerConfig::home_timeout_us
  std::vector<std::uint8_t> body;
  ASSERT_EQ(r.request(c, LinkType::kStatus, {}, &body), LinkStatus::kOk);
  const LinkBoardStatus s = link_decode_status(body.data());
  EXPECT_EQ(s.state, static_cast<std::uint8_t>(fw::TrackerState::kError));
  EXPECT_EQ(s.last_error, static_cast<std::uint8_t>(fw::TrackerError::kHomeTimeout));
}

// A power cut at every single EEPROM page write of a transfer.
TEST(Link, PowerCutAtEveryPageWriteBootsConsistent) {
  const auto old_plan = make_plan(kBoot + 3600 * kMicrosPerSecond, 50, 7);
  const auto new_plan = make_plan(kBoot + 7200 * kMicrosPerSecond, 200, 0);
  const std::uint32_t crc_old = crc32(old_plan.data(), old_plan.size());
  const std::uint32_t crc_new = crc32(new_plan.data(), new_plan.size());
  // The EEPROM with the old plan committed, and the number of writes a full transfer takes.
  std::vector<std::uint8_t> base;
  std::int64_t writes_old = 0, writes_new = 0;
  {
    Rig r;
    LinkClient c;
    ASSERT_TRUE(r.upload(c, old_plan));
    base = r.board->eeprom();
    writes_old = r.board->page_writes();
    ASSERT_TRUE(r.upload(c, new_plan));
    writes_new = r.board->page_writes() - writes_old;
  }
  ASSERT_GT(writes_new, 20);
  int saw_old = 0, saw_new = 0;
  for (std::int64_t cut = 0; cut < writes_new; ++cut) {
    VirtualBoardOptions o;
    o.eeprom_initial = base;
    o.power_cut_after_writes = cut;
    Rig r(o);
    LinkClient c;
    EXPECT_FALSE(r.upload(c, new_plan)) << "cut " << cut;
    ASSERT_FALSE(r.board->powered());
    VirtualBoardOptions o2;
    o2.eeprom_initial = r.board->eeprom();
    Rig after(o2);
    const auto& store = after.tracker->store();
    ASSERT_GE(store.active(), 0) << "no plan after a cut at write " << cut;
    const std::uint32_t crc = store.active_header().crc;
    ASSERT_TRUE(crc == crc_old || crc == crc_new) << "cut " << cut;
    EXPECT_EQ(after.tracker->plan_kind(), PlanKind::kNative) << "cut " << cut;
    EXPECT_EQ(after.tracker->state(), fw::TrackerState::kArmed) << "cut " << cut;
    (crc == crc_old ? saw_old : saw_new)++;
  }
  // Every cut before the header page completes keeps the old plan; the header write is the
  // last one, and cut in half it is not valid either.
  EXPECT_EQ(saw_old, writes_new);
  EXPECT_EQ(saw_new, 0);
  std::printf(
      "[ power ] %lld cut points (every page write of a %zu-byte transfer): old plan %d, new %d, "
      "inconsistent 0\n",
      static_cast<long long>(writes_new), new_plan.size(), saw_old, saw_new);
}

}  // namespace
}  // namespace lazo
