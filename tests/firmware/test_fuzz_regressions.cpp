// Firmware regressions of bugs found by the fuzz targets (tests/fuzz, docs/reliability.md).
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <optional>
#include <string>
#include <vector>

#include "lazo/wire/labosat.hpp"
#include "link_rig.hpp"

namespace lazo {
namespace {

using test::Rig;
using vboard::VirtualBoard;
using vboard::VirtualBoardOptions;

void say(Rig& r, const std::string& line) {
  r.board->feed_input(reinterpret_cast<const std::uint8_t*>(line.data()), line.size());
  for (int i = 0; i < 5; ++i) {
    r.tracker->poll();
    r.board->advance_to(r.board->micros() + 1000);
  }
  (void)r.board->take_output();
}

// Runs the board until steps are queued (the middle of a move), so that a set arriving now is
// kept for the end of the move.
void until_steps_queued(Rig& r) {
  for (int i = 0; i < 5000 && r.board->step_queue_empty(); ++i) {
    r.tracker->poll();
    r.board->advance_to(r.board->micros() + 100);
  }
  ASSERT_FALSE(r.board->step_queue_empty());
}

void settle(Rig& r) {
  for (int i = 0; i < 20000 && (r.tracker->state() == fw::TrackerState::kSlewing ||
                                r.tracker->state() == fw::TrackerState::kParking);
       ++i) {
    r.tracker->poll();
    r.board->advance_to(r.board->micros() + 1000);
  }
  r.tracker->poll();
}

// fuzz_board_stream (property: the drivers are off when nothing moves): an Easycomm set that
// arrived during a slew (or a park) is kept and started when the move ends; when it needed no
// move (the same target again, or a value outside the soft limits) the board stayed in "done"
// with the drivers on for good (motors powered, holding, until the next move or a reset). Now the
// end of a move turns the drivers off unless the kept set starts another move.
TEST(FuzzRegression, ASetNeedingNoMoveAfterASlewLeavesTheDriversOff) {
  Rig r;
  say(r, "AZ10 EL5\n");
  ASSERT_EQ(r.tracker->state(), fw::TrackerState::kSlewing);
  until_steps_queued(r);
  const std::string again = "AZ10 EL5\n";  // the same target, kept for the end of the slew
  r.board->feed_input(reinterpret_cast<const std::uint8_t*>(again.data()), again.size());
  r.tracker->poll();
  settle(r);
  EXPECT_NE(r.tracker->state(), fw::TrackerState::kSlewing);
  EXPECT_FALSE(r.board->drivers());
  EXPECT_EQ(r.board->steps_while_off(), 0u);
  // The same with a kept set outside the soft limits (el 0..90 of the default mount; an azimuth
  // has an equivalent inside): ignored, no move.
  say(r, "AZ20\n");
  ASSERT_EQ(r.tracker->state(), fw::TrackerState::kSlewing);
  until_steps_queued(r);
  const std::string outside = "EL95\n";
  r.board->feed_input(reinterpret_cast<const std::uint8_t*>(outside.data()), outside.size());
  r.tracker->poll();
  settle(r);
  EXPECT_FALSE(r.board->drivers());
  EXPECT_EQ(r.tracker->position()[0], 356);  // 20 / 0.05625 = 355.6
  EXPECT_EQ(r.tracker->position()[1], 89);   // 5 / 0.05625 = 88.9, from the first move
  // A kept set that does move still runs after the first move.
  say(r, "AZ25\n");
  until_steps_queued(r);
  const std::string next = "AZ30\n";
  r.board->feed_input(reinterpret_cast<const std::uint8_t*>(next.data()), next.size());
  r.tracker->poll();
  settle(r);
  EXPECT_FALSE(r.board->drivers());
  EXPECT_EQ(r.tracker->position()[0], 533);  // 30 / 0.05625 = 533.3
}

// fuzz_board_stream (found, fixed later): a stop (Easycomm SA SE, or ABORT) turned the drivers
// off at once, which drops the queued steps the app had already counted, so the position it
// reported could be up to the 20 ms look-ahead of steps ahead of the motors. Now the queued
// steps run out first: the counted position is the motors' position.
TEST(FuzzRegression, AStopMidSlewLeavesTheCountedPositionTheMotors) {
  for (const char* stop : {"SA SE\n", "SA\n"}) {
    Rig r;
    const std::int32_t m0[2] = {r.board->motor_position(0), r.board->motor_position(1)};
    const std::int32_t p0[2] = {r.tracker->position()[0], r.tracker->position()[1]};
    say(r, "AZ30 EL20\n");
    ASSERT_EQ(r.tracker->state(), fw::TrackerState::kSlewing);
    for (int i = 0; i < 200; ++i) {  // 0.2 s into the slew: moving, steps queued
      r.tracker->poll();
      r.board->advance_to(r.board->micros() + 1000);
    }
    ASSERT_FALSE(r.board->step_queue_empty());
    const std::string line = stop;
    r.board->feed_input(reinterpret_cast<const std::uint8_t*>(line.data()), line.size());
    for (int i = 0; i < 50; ++i) {
      r.tracker->poll();
      r.board->advance_to(r.board->micros() + 1000);
    }
    EXPECT_EQ(r.tracker->state(), fw::TrackerState::kAborted) << stop;
    EXPECT_FALSE(r.board->drivers()) << stop;
    const std::int32_t p[2] = {r.tracker->position()[0], r.tracker->position()[1]};
    EXPECT_NE(p[0], p0[0]) << stop;  // it had moved
    for (int a = 0; a < 2; ++a)
      EXPECT_EQ(p[a] - p0[a], r.board->motor_position(a) - m0[a]) << stop << " axis " << a;
    EXPECT_EQ(r.board->steps_while_off(), 0u) << stop;
  }
}

// Sends one request (the host's leading 00, the frame) once and runs the board for up to 1 s,
// reading its output in one pass with a host's receiver: the answer to that request if the
// receiver can read it (nullopt: a host would wait for its timeout and send the request again).
std::optional<LinkFrame> ask_once(Rig& r, LinkReceiver& rx, LinkType type, std::uint8_t seq,
                                  const std::vector<std::uint8_t>& payload) {
  std::uint8_t wire[kLinkMaxEncoded + 1];
  wire[0] = 0;
  const std::size_t n = link_build_frame(static_cast<std::uint8_t>(type), seq, payload.data(),
                                         payload.size(), wire + 1);
  EXPECT_GT(n, 0u);
  r.board->feed_input(wire, n + 1);
  const auto want = static_cast<std::uint8_t>(static_cast<std::uint8_t>(type) | kLinkResponseBit);
  for (int i = 0; i < 1000; ++i) {
    r.tracker->poll();
    r.board->advance_to(r.board->micros() + 1000);
    for (std::uint8_t b : r.board->take_output()) {
      if (rx.push(b) == LinkReceiver::Result::kFrame && rx.frame().type == want &&
          rx.frame().seq == seq)
        return rx.frame();
    }
  }
  return std::nullopt;
}

void run_for(Rig& r, std::int64_t us, std::vector<std::uint8_t>* out) {
  const std::int64_t end = r.board->micros() + us;
  while (r.board->micros() < end) {
    r.tracker->poll();
    r.board->advance_to(r.board->micros() + 1000);
    const std::vector<std::uint8_t> o = r.board->take_output();
    out->insert(out->end(), o.begin(), o.end());
  }
}

// fuzz_board_link (property: the stored plan is plan O or one whose PLAN_COMMIT the board
// acknowledged): a native plan was committed, and its PLAN_COMMIT ok sent, but the host's
// receiver could not read it. Between the PLAN_DATA and the PLAN_COMMIT a frame starting with
// 00 01 (01 at a frame start is the labosat-v1 opening) had started a labosat-v1 session, which
// the board answered with 01 .. 02. A native frame ends with a 00 but does not start with one,
// so the receiver took those reply bytes and the PLAN_COMMIT answer for one damaged frame and
// dropped it. The same after an Easycomm reply line. Now a native frame after such bytes is
// opened with a 00, and the answer is read at once.
TEST(FuzzRegression, ANativeAnswerAfterLabosatOrEasycommRepliesIsReadable) {
  for (const bool labosat : {true, false}) {
    SCOPED_TRACE(labosat ? "after a labosat-v1 session" : "after an Easycomm reply");
    Rig r;
    LinkReceiver rx;
    const std::vector<std::uint8_t> plan = test::make_plan(test::kBoot + 3600 * kMicrosPerSecond, 8,
                                                           -20);
    const std::uint32_t crc = crc32(plan.data(), plan.size());
    std::uint8_t seq = 0;
    std::vector<std::uint8_t> begin(9);
    link_put_u32(begin.data(), static_cast<std::uint32_t>(plan.size()));
    link_put_u32(begin.data() + 4, crc);
    begin[8] = static_cast<std::uint8_t>(PlanKind::kNative);
    auto a = ask_once(r, rx, LinkType::kPlanBegin, ++seq, begin);
    ASSERT_TRUE(a.has_value());
    ASSERT_EQ(a->payload[0], static_cast<std::uint8_t>(LinkStatus::kOk));
    for (std::size_t off = 0; off < plan.size(); off += kLinkPlanChunk) {
      const std::size_t n = std::min(kLinkPlanChunk, plan.size() - off);
      std::vector<std::uint8_t> p(4 + n);
      link_put_u32(p.data(), static_cast<std::uint32_t>(off));
      std::copy(plan.begin() + static_cast<std::ptrdiff_t>(off),
                plan.begin() + static_cast<std::ptrdiff_t>(off + n), p.begin() + 4);
      a = ask_once(r, rx, LinkType::kPlanData, ++seq, p);
      ASSERT_TRUE(a.has_value());
      ASSERT_EQ(a->payload[0], static_cast<std::uint8_t>(LinkStatus::kOk));
    }
    std::vector<std::uint8_t> other;
    if (labosat) {
      // 01 after a 00: a labosat-v1 session opens (the board answers 01), then a clock (01),
      // then silence: the board ends the session after its idle timeout (5 s), with a 02
      // (not silently: the host must learn the upload failed).
      const std::uint8_t open[2] = {0x00, kLabosatAck};
      r.board->feed_input(open, sizeof open);
      run_for(r, 50'000, &other);
      const auto now_s = static_cast<std::uint32_t>(test::kBoot.utc_us / kMicrosPerSecond + 1);
      const std::uint8_t clock[4] = {static_cast<std::uint8_t>(now_s >> 24),
                                     static_cast<std::uint8_t>(now_s >> 16),
                                     static_cast<std::uint8_t>(now_s >> 8),
                                     static_cast<std::uint8_t>(now_s)};
      r.board->feed_input(clock, sizeof clock);
      run_for(r, 6'000'000, &other);
      ASSERT_EQ(other, (std::vector<std::uint8_t>{kLabosatAck, kLabosatAck, kLabosatStoreFailed}));
    } else {
      run_for(r, 2'500'000, &other);  // the native session idle (2 s): a letter starts a line
      const std::string q = "AZ EL\n";
      r.board->feed_input(reinterpret_cast<const std::uint8_t*>(q.data()), q.size());
      run_for(r, 50'000, &other);
      ASSERT_FALSE(other.empty());
      ASSERT_EQ(other.front(), 'A');
    }
    for (std::uint8_t b : other) (void)rx.push(b);  // the host's receiver got them too
    a = ask_once(r, rx, LinkType::kPlanCommit, ++seq, {});
    ASSERT_EQ(r.tracker->store().active_header().crc, crc);  // committed either way
    EXPECT_TRUE(a.has_value()) << "the PLAN_COMMIT answer did not reach the host";
    if (!a) continue;
    ASSERT_GE(a->size, 9u);
    EXPECT_EQ(a->payload[0], static_cast<std::uint8_t>(LinkStatus::kOk));
    EXPECT_EQ(link_get_u32(a->payload + 1), crc);
    // And a request after it is answered as before (the 00 is written only after other bytes).
    a = ask_once(r, rx, LinkType::kStatus, ++seq, {});
    ASSERT_TRUE(a.has_value());
    EXPECT_EQ(a->payload[0], static_cast<std::uint8_t>(LinkStatus::kOk));
  }
}

// fuzz_board_stream (timeout): an Easycomm stop (SA SE) mid-slew with more bytes queued behind
// it hung the virtual board. stop_motion lets the queued steps run out (b_.idle() until they
// have); the virtual board's idle() returned at once, without moving its simulated clock, while
// in-process input was waiting, so the steps never came due. (The STM32's idle() is a WFI that
// the 1 ms SysTick ends, and its clock runs anyway.) Now idle() moves the clock 1 us then.
TEST(FuzzRegression, AStopWithMoreInputWaitingEnds) {
  {
    VirtualBoardOptions o;
    o.speed = 0;
    VirtualBoard b(o);
    b.drivers_on(true);
    ASSERT_TRUE(b.step_push(fw::BoardStep{b.micros() + 5000, 0, 1}));
    const std::uint8_t waiting = 'A';
    b.feed_input(&waiting, 1);
    const std::int64_t until = b.micros() + 20'000;
    for (int i = 0; i < 100'000 && !b.step_queue_empty() && b.micros() < until; ++i) b.idle(until);
    ASSERT_TRUE(b.step_queue_empty()) << "idle() with input waiting does not move the clock";
    EXPECT_EQ(b.motor_position(0), 1);
  }
  Rig r;
  say(r, "AZ30 EL20\n");
  ASSERT_EQ(r.tracker->state(), fw::TrackerState::kSlewing);
  until_steps_queued(r);
  std::string lines = "SA SE\n";
  for (int i = 0; i < 30; ++i) lines += "AZ\n";  // more than the 64 bytes the app reads at once
  r.board->feed_input(reinterpret_cast<const std::uint8_t*>(lines.data()), lines.size());
  for (int i = 0; i < 200; ++i) {
    r.tracker->poll();
    r.board->advance_to(r.board->micros() + 1000);
    (void)r.board->take_output();
  }
  EXPECT_EQ(r.tracker->state(), fw::TrackerState::kAborted);
  EXPECT_FALSE(r.board->drivers());
  EXPECT_EQ(r.board->steps_while_off(), 0u);
}

// The labosat-v1 seeds of fuzz_board_stream (tests/fuzz/seeds/board_stream/labosat_*),
// replayed the way that target feeds them (a control byte c, (c & 63) + 1 bytes, then 1 ms /
// 50 ms / 1.2 s / 6 s of board time), on a board of the target's EEPROM size: what the board
// answers. The reference host's pauses (after 999 words, then 1999) get one 01 each and the
// plan is stored; a host of full 1000-word blocks gets one 01 at its block end; a plan larger
// than a slot is received and answered 02 when the host goes silent (the board must not
// wait for a 1000th word at the first, nor answer nothing at the last).
struct SeedRun {
  std::vector<std::uint8_t> out;
  fw::TrackerState state;
  PlanKind kind;
};
SeedRun replay_board_stream_seed(const std::string& name) {
  std::ifstream f(std::string(LAZO_SOURCE_DIR) + "/tests/fuzz/seeds/board_stream/" + name,
                  std::ios::binary);
  const std::vector<std::uint8_t> d((std::istreambuf_iterator<char>(f)),
                                    std::istreambuf_iterator<char>());
  EXPECT_GT(d.size(), 1u) << name;
  VirtualBoardOptions o;
  o.eeprom_bytes = 32768;  // tests/fuzz/board_rig.hpp kBoardEeprom
  Rig r(o);
  SeedRun s{};
  static const std::int64_t kRun[4] = {1'000, 50'000, 1'200'000, 6'000'000};
  for (std::size_t i = 1; i < d.size();) {
    const std::uint8_t c = d[i++];
    const std::size_t n = std::min<std::size_t>((c & 63u) + 1u, d.size() - i);
    r.board->feed_input(d.data() + i, n);
    i += n;
    const std::int64_t end = r.board->micros() + kRun[c >> 6];
    do {
      r.tracker->poll();
      const std::vector<std::uint8_t> b = r.board->take_output();
      s.out.insert(s.out.end(), b.begin(), b.end());
      r.board->advance_to(
          std::min(end, std::max(r.board->micros() + 1, std::min(r.tracker->next_deadline_us(),
                                                                 r.board->micros() + 1000))));
    } while (r.board->micros() < end);
  }
  s.state = r.tracker->state();
  s.kind = r.tracker->plan_kind();
  return s;
}

TEST(FuzzRegression, LabosatSeedsCrossTheBlockBoundary) {
  const SeedRun ref = replay_board_stream_seed("labosat_reference_pauses");
  EXPECT_EQ(ref.out, std::vector<std::uint8_t>(5 + 2 + 1, 0x01));  // 5 stages, 2 pauses, stored
  EXPECT_EQ(ref.kind, PlanKind::kLabosat);
  const SeedRun blocks = replay_board_stream_seed("labosat_full_blocks");
  EXPECT_EQ(blocks.out,
            std::vector<std::uint8_t>(5 + 1 + 1, 0x01));  // 5 stages, 1 block end, stored
  EXPECT_EQ(blocks.kind, PlanKind::kLabosat);
  const SeedRun big = replay_board_stream_seed("labosat_too_large_then_silent");
  std::vector<std::uint8_t> want(5 + 1, 0x01);  // 5 stages, the pause after 999 words
  want.push_back(0x02);                         // then the host went silent: 02
  EXPECT_EQ(big.out, want);
  EXPECT_EQ(big.kind, PlanKind::kNone);
}

}  // namespace
}  // namespace lazo
