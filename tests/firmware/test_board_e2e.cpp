// Plan mode end to end through the built programs: `lazo plan` -> `lazo upload`
// over a real pseudo-terminal -> lazo-board (the firmware app on the virtual board) stores the
// plan, wakes at the RTC alarm on an accelerated clock, homes elevation on the simulated switch,
// pre-positions and executes; its step log, replayed here, must give each axis within one
// microstep of the plan at every keyframe, and the plan's time base within 1 ms.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <vector>

#include "board_runner.hpp"
#include "lazo/wire/plan_format.hpp"
#include "tools/cli_runner.hpp"

namespace lazo {
namespace {

using test::BoardProcess;
using test::LoggedStep;
using test::read_step_log;
using test::run_lazo;

const std::string& kPlanArgs = test::kReferencePlanArgs;
constexpr std::int32_t kElAboveSwitch = 300;

struct DecodedPlan {
  std::vector<std::uint8_t> bytes;
  std::vector<Keyframe> kf;
  std::vector<EmissionWindow> win;
  PlanView view{};
};
DecodedPlan decode_file(const std::string& path) {
  DecodedPlan d;
  const std::string s = test::slurp(path);
  d.bytes.assign(s.begin(), s.end());
  const auto info = inspect_plan(d.bytes.data(), d.bytes.size());
  EXPECT_TRUE(info.has_value());
  d.kf.resize(info->keyframe_count);
  d.win.resize(info->window_count);
  const auto v = decode_plan(d.bytes.data(), d.bytes.size(), d.kf.data(), d.kf.size(), d.win.data(),
                             d.win.size());
  EXPECT_TRUE(v.has_value());
  d.view = *v;
  return d;
}

// Replay of the step log: axis positions (microsteps) from the physical start (az 0 by hand, el
// above the switch whose position is the axis's home); each axis within one microstep of the
// plan at every keyframe.
void expect_keyframes_within_one_microstep(const std::vector<LoggedStep>& s, const DecodedPlan& d,
                                           double (&worst)[2]) {
  test::expect_replay_within_one_microstep(s, d.view.header.mount.axis, d.view.header.start,
                                           d.kf.data(), d.kf.size(), kElAboveSwitch, worst);
}

TEST(BoardE2E, PlanUploadOverPtyWakeHomeExecuteWithinOneMicrostep) {
  const std::string dir = ::testing::TempDir() + "lazo_e2e_" + std::to_string(::getpid());
  ASSERT_EQ(std::system(("mkdir -p " + dir).c_str()), 0);
  const std::string plan = dir + "/iss.lzp", eeprom = dir + "/eeprom.bin",
                    steps = dir + "/steps.log";
  std::remove(eeprom.c_str());
  const auto p = run_lazo(kPlanArgs + " -o " + plan);
  ASSERT_EQ(p.rc, 0) << p.err;
  const DecodedPlan d = decode_file(plan);
  const Instant start = d.view.header.start;

  // The board's clock starts 500 s before the plan (440 s before its alarm: 4.4 s of real time
  // for the upload, also under ASan on a loaded machine) and runs 100x while the host talks to
  // it; then unpaced (the step log is in simulated time, the same at any pace).
  const Instant boot = start + d.kf.front().t_us - 500 * kMicrosPerSecond;
  char boot_iso[40];
  format_iso8601(boot, 3, boot_iso, sizeof boot_iso);
  BoardProcess board({"--eeprom", eeprom, "--speed", "100", "--start-time", boot_iso, "--step-log",
                      steps, "--el-above-switch-steps", std::to_string(kElAboveSwitch),
                      "--exit-after-passes", "1"},
                     "e2e");
  ASSERT_FALSE(board.endpoint().empty()) << board.log();
  ASSERT_EQ(board.endpoint().rfind("/dev/pts/", 0), 0u) << board.endpoint();

  const auto up = run_lazo("upload " + plan + " --port " + board.endpoint() + " --no-time-sync");
  ASSERT_EQ(up.rc, 0) << up.err;
  EXPECT_NE(up.out.find("stored      plan"), std::string::npos) << up.out;
  EXPECT_NE(up.out.find("board armed"), std::string::npos) << up.out;
  const auto st = run_lazo("board status --port " + board.endpoint() + " --format json");
  ASSERT_EQ(st.rc, 0) << st.err;
  EXPECT_NE(st.out.find("\"state\": \"armed\""), std::string::npos) << st.out;

  // ~1,120 simulated seconds, the rest of them unpaced.
  board.unpace();
  ASSERT_EQ(board.wait(180.0), 0) << board.log();
  const std::string log = board.log();
  EXPECT_NE(log.find("state homing"), std::string::npos) << log;
  EXPECT_NE(log.find("state tracking"), std::string::npos) << log;
  EXPECT_NE(log.find("state done"), std::string::npos) << log;

  const std::vector<LoggedStep> s = read_step_log(steps);
  ASSERT_GT(s.size(), 1000u);
  const AxisConfig* ax = d.view.header.mount.axis;
  // The first steps go down to the switch, at or after the alarm (lead 60 s, second resolution).
  const Instant alarm = Instant{(start + d.kf.front().t_us - 60 * kMicrosPerSecond).utc_us /
                                1'000'000 * 1'000'000};
  EXPECT_GE(s.front().utc_us, alarm.utc_us);
  EXPECT_LT(s.front().utc_us, alarm.utc_us + 10'000);
  EXPECT_EQ(s.front().axis, 1);
  EXPECT_EQ(s.front().dir * ax[1].direction, -1);

  double worst[2] = {0, 0};
  expect_keyframes_within_one_microstep(s, d, worst);
  const double home_el = std::round(ax[1].home_deg / ax[1].deg_per_microstep());
  std::printf(
      "[ e2e ] %zu steps; worst |replayed - plan| at the %zu keyframes: az %.0f, el %.0f "
      "microsteps\n",
      s.size(), d.kf.size(), worst[0], worst[1]);

  // Time base: every tracking step of a moving axis that continues its direction happens when
  // the plan's position crosses the executor's threshold (n + 1/2 up, n - 1/2 down; the
  // reversal hysteresis applies only to a step back, skipped below): the median of
  // (step time - crossing time of the plan) is the board's time offset from the plan.
  std::vector<double> dt_ms;
  std::int64_t p2[2] = {0, static_cast<std::int64_t>(home_el) + kElAboveSwitch};
  for (const LoggedStep& e : s) {
    const int a = e.axis;
    const int axis_dir = e.dir * ax[a].direction;
    const std::int64_t before = p2[a];
    p2[a] += axis_dir;
    const std::int64_t t_rel = e.utc_us - start.utc_us;
    if (t_rel < d.kf.front().t_us + 1'000'000 || t_rel > d.kf.back().t_us - 1'000'000) continue;
    const AxisSample here = interpolate_axis(d.view, a, t_rel);
    if (std::fabs(here.rate_usteps_s) < 2.0 || (here.rate_usteps_s > 0) != (axis_dir > 0)) continue;
    const double level = static_cast<double>(before) + axis_dir * 0.5;
    std::int64_t lo = t_rel - 2'000'000, hi = t_rel + 2'000'000;
    auto f = [&](std::int64_t t) {
      return (interpolate_axis(d.view, a, t).pos_usteps - level) * axis_dir;
    };
    if (f(lo) > 0 || f(hi) < 0) continue;
    while (hi - lo > 1) {
      const std::int64_t mid = lo + (hi - lo) / 2;
      (f(mid) < 0 ? lo : hi) = mid;
    }
    dt_ms.push_back(static_cast<double>(t_rel - hi) * 1e-3);
  }
  ASSERT_GT(dt_ms.size(), 500u);
  std::sort(dt_ms.begin(), dt_ms.end());
  const double median = dt_ms[dt_ms.size() / 2];
  std::printf(
      "[ e2e ] time base from %zu steps: median step - plan crossing %+.3f ms (10%% %+.3f, 90%% "
      "%+.3f)\n",
      dt_ms.size(), median, dt_ms[dt_ms.size() / 10], dt_ms[dt_ms.size() * 9 / 10]);
  EXPECT_LE(std::fabs(median), 1.0);
}

// A fixed-step plan of the whole reference pass (1 Hz: 629 keyframes, ~4.1 KB; the C8
// image decoded plans into a 144-keyframe array before and refused it) on the virtual board
// with the C8 image's memory configuration (--memory c8: the plan is executed from the EEPROM,
// streamed). Stored, armed, executed, every keyframe within one microstep.
void fixed_step_pass_on_c8_memory(int dt_ms, std::size_t min_keyframes) {
  const std::string dir = ::testing::TempDir() + "lazo_e2e" + std::to_string(dt_ms) + "ms_" +
                          std::to_string(::getpid());
  ASSERT_EQ(std::system(("mkdir -p " + dir).c_str()), 0);
  const std::string plan = dir + "/iss1hz.lzp", eeprom = dir + "/eeprom.bin",
                    steps = dir + "/steps.log";
  std::remove(eeprom.c_str());
  const auto p = run_lazo(kPlanArgs + " --dt-ms " + std::to_string(dt_ms) + " -o " + plan);
  ASSERT_EQ(p.rc, 0) << p.err;
  const DecodedPlan d = decode_file(plan);
  ASSERT_GE(d.kf.size(), min_keyframes);  // the whole pass
  const Instant start = d.view.header.start;
  const Instant boot = start + d.kf.front().t_us - 500 * kMicrosPerSecond;
  char boot_iso[40];
  format_iso8601(boot, 3, boot_iso, sizeof boot_iso);
  BoardProcess board({"--memory", "c8", "--eeprom", eeprom, "--speed", "100", "--start-time",
                      boot_iso, "--step-log", steps, "--el-above-switch-steps",
                      std::to_string(kElAboveSwitch), "--exit-after-passes", "1"},
                     "e2e" + std::to_string(dt_ms));
  ASSERT_FALSE(board.endpoint().empty()) << board.log();
  const auto up = run_lazo("upload " + plan + " --port " + board.endpoint() + " --no-time-sync");
  ASSERT_EQ(up.rc, 0) << up.err;
  EXPECT_NE(up.out.find("board armed"), std::string::npos) << up.out;
  board.unpace();
  ASSERT_EQ(board.wait(180.0), 0) << board.log();
  const std::string log = board.log();
  EXPECT_NE(log.find("state done"), std::string::npos) << log;
  EXPECT_EQ(log.find("error bad-stored-plan"), std::string::npos) << log;
  const std::vector<LoggedStep> s = read_step_log(steps);
  ASSERT_GT(s.size(), 1000u);
  double worst[2] = {0, 0};
  expect_keyframes_within_one_microstep(s, d, worst);
  std::printf(
      "[ e2e ] --dt-ms %d plan, %zu keyframes / %zu bytes, C8 memory: %zu steps; worst |replayed - "
      "plan| at "
      "every keyframe: az %.0f, el %.0f microsteps\n",
      dt_ms, d.kf.size(), d.bytes.size(), s.size(), worst[0], worst[1]);
}

TEST(BoardE2E, OneHertzWholePassOnC8MemoryStreamedFromEeprom) {
  fixed_step_pass_on_c8_memory(1000, 600);
}

// Twice the keyframes (~8 KB, twice the C8's RAM plan buffer of before): RAM no longer bounds it.
TEST(BoardE2E, TwoHertzWholePassOnC8MemoryStreamedFromEeprom) {
  fixed_step_pass_on_c8_memory(500, 1200);
}

}  // namespace
}  // namespace lazo
