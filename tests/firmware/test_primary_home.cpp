// The optional primary (azimuth) home switch (board.hpp primary_home_switch(), docs/board.md
// "Homing"): a mount whose model says it has one (PointingModel::flags) homes the primary axis on
// it after the elevation, so the axis count starts from the switch at every wake-up and a fitted
// azimuth index holds across power cycles; a mount without the flag homes the elevation only and
// takes the azimuth as 0 where it stands, as before.
//
// In process (the state machine on the virtual board): both axes home, from either side of the
// switch; a switch that never changes ends in the homing error within the soft limits' span;
// the seek's timeout. Through the built programs: `lazo plan --mount` of a TOML with
// primary_home_switch = true, `lazo upload`, then two wake-ups of lazo-board on the same EEPROM
// file, the second with the azimuth where the first left it: with the switch both drive the axis
// to the same place; without it the second is off by where the first left it.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "board_runner.hpp"
#include "link_rig.hpp"
#include "tools/cli_runner.hpp"

namespace lazo {
namespace {

using test::BoardProcess;
using test::kBoot;
using test::Rig;
constexpr std::int64_t kS = 1'000'000;

// A native plan (the in-process tests' slow ramp, both axes) whose mount carries `flags` and
// the primary soft limits given.
std::vector<std::uint8_t> flagged_plan(Instant start, std::uint16_t flags, double az_min = -270,
                                       double az_max = 270) {
  std::vector<Keyframe> kf(40);
  for (std::size_t i = 0; i < kf.size(); ++i) {
    const auto t = static_cast<std::int64_t>(i) * kS;
    kf[i] = Keyframe{
        t, {200.0 + 3.0 * static_cast<double>(i), 10.0 + static_cast<double>(i)}, {3.0F, 1.0F}};
  }
  PlanView v{};
  v.header.start = start;
  v.header.norad_id = 25544;
  v.header.elements_epoch = start;
  v.header.station = Geodetic{-34.587353, -58.520116, 25};
  v.header.mount.axis[0].min_deg = az_min;
  v.header.mount.axis[0].max_deg = az_max;
  v.header.mount.model.flags = flags;
  v.keyframes = kf.data();
  v.keyframe_count = kf.size();
  const auto size = encoded_plan_size(v);
  EXPECT_TRUE(size.has_value());
  std::vector<std::uint8_t> out(size.has_value() ? *size : 0);
  EXPECT_TRUE(encode_plan(v, out.data(), out.size()).has_value());
  return out;
}

struct PassRun {
  fw::TrackerState end_state;
  fw::TrackerError error;
  std::int32_t motor_minus_count;  // azimuth: motor position - the tracker's count at the end
  std::int64_t homing_us;          // alarm to the end of homing (or to the error)
  bool az_moved_while_homing;      // the azimuth stepped before tracking began
};

// One pass (plan starting 90 s after boot, lead 60 s) on a board whose azimuth starts at
// az_start with a switch closing at or below az_switch (none when !wired).
PassRun pass_on_board(const std::vector<std::uint8_t>& plan, bool wired, std::int32_t az_switch,
                      std::int32_t az_start, std::int64_t home_timeout_us = 60 * kS) {
  vboard::VirtualBoardOptions o;
  o.el_above_switch_steps = 300;
  o.az_switch = wired;
  o.az_switch_steps = az_switch;
  o.az_start_steps = az_start;
  Rig r(o);
  fw::TrackerConfig cfg;
  cfg.home_timeout_us = home_timeout_us;
  r.tracker = std::make_unique<test::Tracker>(*r.board, cfg);
  r.tracker->boot();
  LinkClient c;
  EXPECT_TRUE(r.upload(c, plan));
  EXPECT_EQ(r.tracker->state(), fw::TrackerState::kArmed);
  PassRun out{};
  std::int64_t alarm_us = -1, homed_us = -1;
  const std::int32_t az0 = r.board->motor_position(0);
  out.az_moved_while_homing = false;
  while (r.board->micros() < 400 * kS) {
    r.tracker->poll();
    const fw::TrackerState s = r.tracker->state();
    if (s == fw::TrackerState::kHoming && alarm_us < 0) alarm_us = r.board->micros();
    if (s == fw::TrackerState::kHoming && r.board->motor_position(0) != az0)
      out.az_moved_while_homing = true;
    if (alarm_us >= 0 && homed_us < 0 && s != fw::TrackerState::kHoming)
      homed_us = r.board->micros();
    if (s == fw::TrackerState::kDone || s == fw::TrackerState::kError) break;
    std::int64_t next = r.tracker->next_deadline_us();
    if (next <= r.board->micros()) next = r.board->micros() + 1;
    r.board->advance_to(next);
  }
  out.end_state = r.tracker->state();
  out.error = r.tracker->last_error();
  out.motor_minus_count = r.board->motor_position(0) - r.tracker->position()[0];
  out.homing_us = homed_us - alarm_us;
  return out;
}

const Instant kPassAt = kBoot + 90 * kS;

TEST(PrimaryHome, BothAxesHomeFromAboveTheSwitch) {
  // open at the start: down onto the switch, the count there is the home angle (0)
  const PassRun r = pass_on_board(flagged_plan(kPassAt, kModelFlagPrimaryHomeSwitch), true, 500,
                                  2000);
  EXPECT_EQ(r.end_state, fw::TrackerState::kDone) << fw::to_string(r.error);
  EXPECT_TRUE(r.az_moved_while_homing);
  EXPECT_EQ(r.motor_minus_count, 500);  // the motor at the switch counted as home
  // 300 el + 1500 az microsteps at the homing rate (5 deg/s: 11.25 ms each)
  EXPECT_GE(r.homing_us, (300 + 1500) * 11'000);
  EXPECT_LE(r.homing_us, (300 + 1500) * 11'500);
}

TEST(PrimaryHome, BothAxesHomeFromBelowTheSwitch) {
  // closed at the start: up off the switch, then down onto its edge (the same edge as above)
  const PassRun r = pass_on_board(flagged_plan(kPassAt, kModelFlagPrimaryHomeSwitch), true, 500,
                                  -700);
  EXPECT_EQ(r.end_state, fw::TrackerState::kDone) << fw::to_string(r.error);
  EXPECT_EQ(r.motor_minus_count, 500);
  EXPECT_GE(r.homing_us, (300 + 1201 + 1) * 11'000);
}

TEST(PrimaryHome, WithoutTheFlagTheAzimuthIsZeroWhereItStands) {
  // the same board, switch wired; the mount does not say it has one: as before the switch
  // existed (the elevation homes, the azimuth does not move, the count starts at 0 there)
  const PassRun r = pass_on_board(flagged_plan(kPassAt, 0), true, 500, 2000);
  EXPECT_EQ(r.end_state, fw::TrackerState::kDone) << fw::to_string(r.error);
  EXPECT_FALSE(r.az_moved_while_homing);
  EXPECT_EQ(r.motor_minus_count, 2000);
  EXPECT_LE(r.homing_us, 300 * 11'500);
}

TEST(PrimaryHome, ASwitchThatNeverClosesIsTheHomingErrorWithinTheSpan) {
  // the mount says it has a switch, the board has none wired: open for ever. The seek goes down
  // at most the soft limits' span (here 180 deg = 3200 microsteps, 36 s), then the error.
  const PassRun r = pass_on_board(flagged_plan(kPassAt, kModelFlagPrimaryHomeSwitch, -90, 90),
                                  false, 0, 0);
  EXPECT_EQ(r.end_state, fw::TrackerState::kError);
  EXPECT_EQ(r.error, fw::TrackerError::kHomeTimeout);
  EXPECT_GE(r.homing_us, (300 + 3200) * 11'000);
  EXPECT_LE(r.homing_us, (300 + 3202) * 11'500);  // long before the 60 s timeout
}

TEST(PrimaryHome, TheSeekTimesOut) {
  // 1500 microsteps to go (17 s), a 5 s timeout counted from the start of the azimuth seek
  const PassRun r = pass_on_board(flagged_plan(kPassAt, kModelFlagPrimaryHomeSwitch), true, 500,
                                  2000, 5 * kS);
  EXPECT_EQ(r.end_state, fw::TrackerState::kError);
  EXPECT_EQ(r.error, fw::TrackerError::kHomeTimeout);
  EXPECT_GE(r.homing_us, 300 * 11'000 + 5 * kS);
  EXPECT_LE(r.homing_us, 300 * 11'500 + 5 * kS + 50'000);
}

// ---- Power cycles through the built programs ----------------------------------------------------

// The azimuth motor's position at the end of a step log, from `start`.
std::int64_t az_end(const std::string& step_log, std::int64_t start) {
  std::int64_t p = start;
  for (const test::LoggedStep& s : test::read_step_log(step_log))
    if (s.axis == 0) p += s.dir;
  return p;
}

struct Cycles {
  std::int64_t first_end = 0;   // where the first wake-up left the azimuth motor
  std::int64_t second_end = 0;  // the second's, started where the first left it
};

// `lazo plan --mount` (the bundled mount, with `model_table` appended), uploaded at speed 1,
// then two wake-ups (boot 5 s before the alarm, unpaced) on the same EEPROM file: the first
// with the azimuth motor at 0, the second where the first left it.
Cycles two_wake_ups(const std::string& tag, const std::string& model_table) {
  const std::string dir = ::testing::TempDir() + "lazo_azhome_" + tag + std::to_string(::getpid());
  EXPECT_EQ(std::system(("mkdir -p " + dir).c_str()), 0);
  const std::string toml = dir + "/mount.toml", plan = dir + "/iss.lzp",
                    eeprom = dir + "/eeprom.bin";
  std::remove(eeprom.c_str());
  {
    std::ofstream f(toml);
    f << test::slurp(std::string(LAZO_SOURCE_DIR) + "/data/mounts.toml") << model_table;
  }
  std::string args = test::kReferencePlanArgs;  // its --mount FILE replaced by ours
  const std::size_t at = args.find("--mount ") + 8;
  args.replace(at, args.find(' ', at) - at, toml);
  const auto p = test::run_lazo(args + " -o " + plan);
  EXPECT_EQ(p.rc, 0) << p.err;
  const std::string bytes = test::slurp(plan);
  const auto info = inspect_plan(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
  EXPECT_TRUE(info.has_value());
  Cycles out;
  if (!info) return out;
  std::vector<Keyframe> kf(info->keyframe_count);
  std::vector<EmissionWindow> win(info->window_count);
  const auto v = decode_plan(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size(),
                             kf.data(), kf.size(), win.data(), win.size());
  EXPECT_TRUE(v.has_value());
  if (!v) return out;
  // the TOML's primary_home_switch is in the plan's model (version 3, its flags); without it
  // the plan is version 2 (the bundled mount has no model)
  const bool sw = model_table.find("primary_home_switch = true") != std::string::npos;
  EXPECT_EQ(info->version, sw ? kPlanFormatVersionModel : kPlanFormatVersion);
  EXPECT_EQ(v->header.mount.model.primary_home_switch(), sw);
  EXPECT_TRUE(v->header.mount.model.empty());
  // and the commands say so: lazo plan's summary, plan-info's model line (none without)
  EXPECT_EQ(
      p.out.find("no term yet; the board homes the az axis on its switch") != std::string::npos, sw)
      << p.out;
  const auto pi = test::run_lazo("plan-info " + plan);
  EXPECT_EQ(pi.rc, 0) << pi.err;
  EXPECT_EQ(pi.out.find("model       no term; the board homes the primary axis on its switch") !=
                std::string::npos,
            sw)
      << pi.out;
  const Instant first = v->header.start + kf.front().t_us;
  char iso[40];
  format_iso8601(first - 300 * kS, 3, iso, sizeof iso);
  {
    BoardProcess up({"--eeprom", eeprom, "--speed", "1", "--start-time", iso}, tag + "_up");
    EXPECT_FALSE(up.endpoint().empty()) << up.log();
    const auto u = test::run_lazo("upload " + plan + " --port " + up.endpoint() +
                                  " --no-time-sync");
    EXPECT_EQ(u.rc, 0) << u.err;
  }  // stopped: the plan is in the EEPROM file
  format_iso8601(first - 65 * kS, 3, iso, sizeof iso);
  std::int64_t start = 0;
  for (int k = 0; k < 2; ++k) {
    const std::string log = dir + "/steps" + std::to_string(k) + ".log";
    BoardProcess b({"--eeprom", eeprom, "--speed", "0", "--start-time", iso, "--step-log", log,
                    "--az-switch-steps", "300", "--az-start-steps", std::to_string(start),
                    "--exit-after-passes", "1"},
                   tag + std::to_string(k));
    EXPECT_EQ(b.wait(120.0), 0) << b.log();
    const std::int64_t end = az_end(log, start);
    (k == 0 ? out.first_end : out.second_end) = end;
    start = end;  // unpowered, the axis stays where the pass left it
  }
  return out;
}

TEST(PrimaryHome, PowerCycleWithTheSwitchKeepsTheAzimuth) {
  const Cycles c = two_wake_ups("sw", "\n[mount.labosat.model]\nprimary_home_switch = true\n");
  std::printf("[ azhome ] with the switch: first wake-up ends at az motor %lld, second %lld\n",
              static_cast<long long>(c.first_end), static_cast<long long>(c.second_end));
  EXPECT_GT(std::llabs(c.first_end), 500);  // the pass moved the azimuth well away
  EXPECT_EQ(c.second_end, c.first_end);
}

TEST(PrimaryHome, PowerCycleWithoutTheSwitchIsOffByWhereTheAxisStood) {
  const Cycles c = two_wake_ups("nosw", "");
  std::printf("[ azhome ] without: first wake-up ends at az motor %lld, second %lld\n",
              static_cast<long long>(c.first_end), static_cast<long long>(c.second_end));
  EXPECT_GT(std::llabs(c.first_end), 500);
  EXPECT_EQ(c.second_end, 2 * c.first_end);  // counted from where it stood: off by first_end
}

}  // namespace
}  // namespace lazo
