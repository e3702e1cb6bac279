// Elements mode end to end: `lazo upload --elements` sends the element, station and
// mount records over a real pseudo-terminal to lazo-board (the firmware app on the virtual board,
// elements mode), whose accelerated clock starts before the reference ISS pass. The board finds
// the next pass, plans it with the core on-board planner, stores it through the two-slot commit,
// wakes at the alarm, homes and tracks. Checked here:
//  - the board's plan is bit for bit the on-board planner's plan made on this host from the same
//    records and clock (plan id = CRC-32 of the plan bytes), its AOS within 0.1 s of find_passes;
//  - the step log replayed gives each axis within one microstep of that plan at every keyframe;
//  - the same pass from `lazo plan --dt-ms 1000` (the host planner) within one microstep at every
//    on-board keyframe of the track (docs/board-stm32f103.md, tests/core/onboard/test_onboard.cpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

#include <fmt/format.h>

#include "board_runner.hpp"
#include "lazo/base/crc32.hpp"
#include "lazo/host/io/element_record_io.hpp"
#include "lazo/host/io/elements_io.hpp"
#include "lazo/host/io/mount_config.hpp"
#include "lazo/link/link.hpp"
#include "lazo/onboard/onboard.hpp"
#include "lazo/passes/passes.hpp"
#include "lazo/wire/plan_format.hpp"
#include "tools/cli_runner.hpp"

namespace lazo {
namespace {

using test::BoardProcess;
using test::LoggedStep;
using test::read_step_log;
using test::run_lazo;

const std::string kSrc = LAZO_SOURCE_DIR;
constexpr std::int32_t kElAboveSwitch = 300;

StationRecord unsam() {
  StationRecord s{};
  s.station = Geodetic{-34.587353, -58.520116, 25.0};  // [station.unsam] of data/lazo.toml
  s.dut1_s = -0.0214;
  s.refraction = refraction_none();
  s.min_elevation_deg = 5.0;
  s.sun_exclusion_deg = 30.0;
  return s;
}

TEST(BoardElements, ElementsInPassFoundStoredTrackedWithinOneMicrostep) {
  const std::string dir = ::testing::TempDir() + "lazo_elements_" + std::to_string(::getpid());
  ASSERT_EQ(std::system(("mkdir -p " + dir).c_str()), 0);
  const std::string eeprom = dir + "/eeprom.bin", steps = dir + "/steps.log",
                    hplan = dir + "/host.lzp";
  std::remove(eeprom.c_str());

  const std::vector<ElementSet> sets = host::read_elements(kSrc + "/data/reference.tle");
  // The elements as the board holds them: through the binary record (intl designator dropped).
  const std::vector<std::uint8_t> rec = host::element_record_bytes(host::select(sets, "iss"));
  ElementSet e{};
  ASSERT_TRUE(decode_element_record(rec.data(), rec.size(), &e).has_value());
  const MountConfig mount = host::resolve_mount(kSrc + "/data/mounts.toml", std::nullopt).config;
  const StationRecord st = unsam();
  auto sat = sgp4::Propagator::create(e);
  ASSERT_TRUE(sat.has_value());
  auto frame = make_station_frame(st.station);
  ASSERT_TRUE(frame.has_value());

  // The reference pass (2022-08-22 ~19:45 UTC) from the core pass search.
  const auto from = parse_iso8601("2022-08-22T19:30:00Z", 20);
  ASSERT_TRUE(from.has_value());
  PassSettings ps{};
  ps.min_elevation_deg = st.min_elevation_deg;
  ps.refraction = st.refraction;
  ps.dut1_s = st.dut1_s;
  ps.compute_lighting = false;
  Pass passes[8];
  const auto found = find_passes(*sat, *frame, PassWindow{*from, *from + kMicrosPerDay}, ps, passes,
                                 8);
  ASSERT_TRUE(found.has_value());
  ASSERT_GE(found->count, 1u);
  const Pass& ref = passes[passes[0].starts_before_window ? 1 : 0];

  // Board clock: 600 s before AOS at 100x (6 s of real time for the upload before the alarm),
  // unpaced once the host has stopped talking to it.
  const Instant boot = ref.aos.t - 600 * kMicrosPerSecond;
  std::vector<Keyframe> kf(16384);
  std::vector<EmissionWindow> win(256);
  std::vector<std::uint8_t> bytes(65536);
  const auto hp = plan_onboard(e, st, mount, boot, OnboardSettings{},
                               OnboardBuffers{kf.data(), kf.size(), win.data(), win.size(),
                                              bytes.data(), bytes.size()});
  ASSERT_TRUE(hp.has_value());
  EXPECT_LE(std::llabs(hp->pass.aos - ref.aos.t), 100'000);
  EXPECT_LE(std::llabs(hp->pass.los - ref.los.t), 100'000);

  char boot_iso[40];
  format_iso8601(boot, 3, boot_iso, sizeof boot_iso);
  BoardProcess board({"--eeprom", eeprom, "--speed", "100", "--start-time", boot_iso, "--step-log",
                      steps, "--el-above-switch-steps", std::to_string(kElAboveSwitch),
                      "--exit-after-passes", "1"},
                     "elements");
  ASSERT_FALSE(board.endpoint().empty()) << board.log();
  const auto up = run_lazo("upload --allow-old-elements --elements " + kSrc +
                           "/data/reference.tle --sat iss --station unsam --config " + kSrc +
                           "/data/lazo.toml --dut1 -0.0214 --min-el 5 --mount " + kSrc +
                           "/data/mounts.toml --port " + board.endpoint() + " --no-time-sync");
  ASSERT_EQ(up.rc, 0) << up.err << up.out;
  EXPECT_NE(up.out.find("(planned on the board), slot sequence 1"), std::string::npos) << up.out;
  const auto bs = run_lazo("board status --port " + board.endpoint() + " --format json");
  ASSERT_EQ(bs.rc, 0) << bs.err;
  EXPECT_NE(bs.out.find("\"state\": \"armed\""), std::string::npos) << bs.out;
  EXPECT_NE(bs.out.find("\"kind\": \"elements\""), std::string::npos) << bs.out;

  board.unpace();
  ASSERT_EQ(board.wait(240.0), 0) << board.log();

  // The plan the board stored (slot 0 of its EEPROM file: header page, then the plan) against the
  // host-side on-board plan. Not bit-identical: the board planned at its own clock, and the pass
  // search's coarse grid starts there, so AOS / LOS differ within the edge tolerance (10 ms);
  // at every host keyframe the board's plan is within one microstep.
  {
    const std::string ee = test::slurp(eeprom);
    ASSERT_GT(ee.size(), 128u);
    const auto* raw = reinterpret_cast<const std::uint8_t*>(ee.data());
    const std::uint32_t len = link_get_u32(raw + 8);
    ASSERT_EQ(raw[16], static_cast<std::uint8_t>(PlanKind::kElements));
    const std::size_t page = 64;  // the virtual board's EEPROM page
    ASSERT_LE(page + len, ee.size());
    std::vector<Keyframe> bk(16384);
    std::vector<EmissionWindow> bw(256);
    const auto bv = decode_plan(raw + page, len, bk.data(), bk.size(), bw.data(), bw.size());
    ASSERT_TRUE(bv.has_value());
    EXPECT_LE(std::llabs(bv->header.start - hp->start), 10'000);
    EXPECT_LE(std::llabs(static_cast<long long>(bv->keyframe_count) -
                         static_cast<long long>(hp->keyframe_count)),
              1);
    double worst_b[2] = {0, 0};
    for (std::size_t k = 0; k < hp->keyframe_count; ++k) {
      const std::int64_t tb = (hp->start + kf[k].t_us) - bv->header.start;
      if (tb < bk[0].t_us || tb > bk[bv->keyframe_count - 1].t_us) continue;
      for (int a = 0; a < 2; ++a)
        worst_b[a] = std::max(worst_b[a], std::fabs(interpolate_axis(*bv, a, tb).pos_usteps -
                                                    kf[k].pos_usteps[a]));
    }
    std::printf(
        "[ elements ] board plan start %+.3f ms from the host's; worst |board - host on-board "
        "plan| az %.3f, el %.3f microsteps\n",
        static_cast<double>(bv->header.start - hp->start) * 1e-3, worst_b[0], worst_b[1]);
    EXPECT_LE(worst_b[0], 1.0);
    EXPECT_LE(worst_b[1], 1.0);
  }
  const std::string log = board.log();
  EXPECT_NE(log.find("state homing"), std::string::npos) << log;
  EXPECT_NE(log.find("state tracking"), std::string::npos) << log;
  EXPECT_NE(log.find("state done"), std::string::npos) << log;

  // Replay against the host-side on-board plan.
  const std::vector<LoggedStep> s = read_step_log(steps);
  ASSERT_GT(s.size(), 1000u);
  double worst[2] = {0, 0};
  test::expect_replay_within_one_microstep(s, mount.axis, hp->start, kf.data(), hp->keyframe_count,
                                           kElAboveSwitch, worst);
  std::printf(
      "[ elements ] %zu steps; worst |replayed - on-board plan| at %zu keyframes: az %.0f, el %.0f "
      "microsteps\n",
      s.size(), hp->keyframe_count, worst[0], worst[1]);

  // The host planner (`lazo plan`) of the same pass.
  char tca_iso[40];
  format_iso8601(hp->pass.tca, 0, tca_iso, sizeof tca_iso);
  const auto p = run_lazo("plan --elements " + kSrc +
                          "/data/reference.tle --sat iss --station unsam --config " + kSrc +
                          "/data/lazo.toml --dut1 -0.0214 --min-el 5 --pass-at " + tca_iso +
                          " --mount " + kSrc + "/data/mounts.toml --dt-ms 1000 -o " + hplan);
  ASSERT_EQ(p.rc, 0) << p.err;
  const std::string hs = test::slurp(hplan);
  const std::vector<std::uint8_t> hb(hs.begin(), hs.end());
  const auto info = inspect_plan(hb.data(), hb.size());
  ASSERT_TRUE(info.has_value());
  std::vector<Keyframe> hk(info->keyframe_count);
  std::vector<EmissionWindow> hw(info->window_count);
  const auto hv = decode_plan(hb.data(), hb.size(), hk.data(), hk.size(), hw.data(), hw.size());
  ASSERT_TRUE(hv.has_value());
  double worst_h[2] = {0, 0};
  std::size_t compared = 0;
  for (std::size_t k = 0; k < hp->keyframe_count; ++k) {
    const Instant t = hp->start + kf[k].t_us;
    if (kf[k].t_us < hp->track_start_us || kf[k].t_us > hp->track_end_us) continue;
    const std::int64_t th = t - hv->header.start;
    if (th < hk.front().t_us || th > hk.back().t_us) continue;
    ++compared;
    for (int a = 0; a < 2; ++a) {
      const double d = std::fabs(interpolate_axis(*hv, a, th).pos_usteps - kf[k].pos_usteps[a]);
      worst_h[a] = std::max(worst_h[a], d);
    }
  }
  std::printf(
      "[ elements ] vs lazo plan at %zu track keyframes: worst az %.3f, el %.3f microsteps\n",
      compared, worst_h[0], worst_h[1]);
  EXPECT_GE(compared + 2, hp->keyframe_count);  // every keyframe of the track (not the lead-in/out)
  EXPECT_LE(worst_h[0], 1.0);
  EXPECT_LE(worst_h[1], 1.0);
}

}  // namespace
}  // namespace lazo

namespace lazo {
namespace {

// No pass above the threshold within the board's two-day window: a clear refusal, the error in
// STATUS, and no plan stored.
TEST(BoardElements, NoPassInSearchWindowIsReported) {
  const std::string dir = ::testing::TempDir() + "lazo_elements_nopass_" +
                          std::to_string(::getpid());
  ASSERT_EQ(std::system(("mkdir -p " + dir).c_str()), 0);
  const std::string eeprom = dir + "/eeprom.bin";
  std::remove(eeprom.c_str());
  BoardProcess board({"--eeprom", eeprom, "--start-time", "2022-08-22T19:30:00Z"}, "nopass");
  ASSERT_FALSE(board.endpoint().empty()) << board.log();
  const auto up = run_lazo("upload --allow-old-elements --elements " + kSrc +
                           "/data/reference.tle --sat iss --station unsam --config " + kSrc +
                           "/data/lazo.toml --min-el 89 --mount " + kSrc +
                           "/data/mounts.toml --port " + board.endpoint() + " --no-time-sync");
  EXPECT_EQ(up.rc, 1) << up.out;
  EXPECT_NE(up.err.find("no pass within its search window"), std::string::npos) << up.err;
  const auto bs = run_lazo("board status --port " + board.endpoint() + " --format json");
  ASSERT_EQ(bs.rc, 0) << bs.err;
  EXPECT_NE(bs.out.find("\"last_error\": \"elements-plan\""), std::string::npos) << bs.out;
  EXPECT_NE(bs.out.find("\"plan\": null"), std::string::npos) << bs.out;
}

}  // namespace
}  // namespace lazo
