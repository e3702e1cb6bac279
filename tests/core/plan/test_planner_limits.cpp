// The planner at the soft limits: the ISS pass from AOS (elevation 0) on the reference mount
// whose elevation axis stops at 0 deg -- no lead-in below the horizon is possible, so the axis
// waits at the first point and catches up inside the track (kLeadIn), and slows down to rest
// inside the track at the end (kLeadOut), emission off in both; the stored plan never leaves
// 0..90 and the executor follows it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include "core/reference_iss.hpp"
#include "lazo/elements/tle.hpp"
#include "lazo/executor/executor.hpp"
#include "lazo/plan/planner.hpp"
#include "lazo/sgp4/sgp4.hpp"
#include "lazo/sky/frames.hpp"

namespace lazo {
namespace {

using test::iso;
using test::iss_track;
using test::IssTrack;

// The k*360 shift alone: the fitting k nearest the park position (the lowest on a tie), or none.
TEST(PlannerLimits, PrimaryTurnsNearestTheParkOrNone) {
  AxisConfig a = reference_mount_config().axis[0];
  a.min_deg = -180.0;
  a.max_deg = 540.0;  // [0, 100] fits at k = 0 and k = 1
  const auto near_home = choose_primary_turns(a, 0.0, 100.0, 0.0, 0.0);
  ASSERT_TRUE(near_home);
  EXPECT_EQ(*near_home, 0);
  const auto near_park = choose_primary_turns(a, 0.0, 100.0, 0.0, 400.0);
  ASSERT_TRUE(near_park);
  EXPECT_EQ(*near_park, 1);
  const auto tie = choose_primary_turns(a, 0.0, 100.0, 0.0, 180.0);
  ASSERT_TRUE(tie);
  EXPECT_EQ(*tie, 0);
  const auto too_wide = choose_primary_turns(a, 0.0, 800.0, 0.0, 0.0);
  ASSERT_FALSE(too_wide);
  EXPECT_EQ(too_wide.error(), ShiftError::kNoneFits);
}

TEST(PlannerLimits, ElevationZeroToNinetyCatchesUpInsideTheTrack) {
  IssTrack iss = iss_track();
  PlanRequest rq{};
  rq.mount = reference_mount_config();  // elevation 0..90
  rq.track = track_function(iss);
  // AOS and LOS of the pass above 0 deg (geometric), to the second.
  rq.track_start = iso("2022-08-22T19:39:58Z");
  rq.track_end = iso("2022-08-22T19:50:23Z");
  rq.safety.station = &iss.station;
  rq.safety.min_emission_elevation_deg = -1.0;  // so that only the catch-up blocks the ends
  std::vector<Keyframe> kf(4000);
  std::vector<EmissionWindow> win(64);
  std::vector<PlanScratch> scratch(200000);
  const PlanBuffers bufs{kf.data(),  kf.size(),      win.data(),
                         win.size(), scratch.data(), scratch.size()};
  const auto r = plan_pass(rq, bufs);
  ASSERT_TRUE(r.has_value()) << static_cast<int>(r.error().code);
  const Deviation* in = nullptr;
  const Deviation* out = nullptr;
  for (std::size_t i = 0; i < r->deviation_count; ++i) {
    if (r->deviations[i].kind == DeviationKind::kLeadIn) in = &r->deviations[i];
    if (r->deviations[i].kind == DeviationKind::kLeadOut) out = &r->deviations[i];
  }
  ASSERT_NE(in, nullptr);
  ASSERT_NE(out, nullptr);
  std::printf(
      "elevation 0..90: lead-in catch-up %.2f s (max error %.4f deg), lead-out %.2f s (max error "
      "%.4f deg); "
      "el range %.4f..%.4f deg; tracking error elsewhere %.5f deg; emission %.1f s\n",
      static_cast<double>(in->end_us - in->start_us) * 1e-6, in->max_error_deg,
      static_cast<double>(out->end_us - out->start_us) * 1e-6, out->max_error_deg,
      r->axis[1].min_deg, r->axis[1].max_deg, r->sampling.max_tracking_error_deg,
      r->emission.emission_s);
  EXPECT_EQ(in->axis, 1);
  EXPECT_EQ(in->start_us, r->track_start_us);
  EXPECT_LT(in->end_us - in->start_us, 5'000'000);  // joins the track within seconds
  EXPECT_GT(in->max_error_deg, 0.0);
  EXPECT_LT(in->max_error_deg, 0.5);
  EXPECT_EQ(out->end_us, r->track_end_us);
  // The stored plan stays in 0..90 (to the half microstep of knot rounding).
  EXPECT_GE(r->axis[1].min_deg, -0.5 * 0.05625);
  EXPECT_LE(r->axis[1].max_deg, 90.0);
  EXPECT_LT(r->sampling.max_tracking_error_deg, 0.05625);
  // No emission while catching up or slowing down.
  for (std::size_t i = 0; i < r->window_count; ++i) {
    EXPECT_GT(win[i].start_us, in->end_us);
    EXPECT_LT(win[i].end_us, out->start_us);
  }
  EXPECT_GT(r->emission.blocked_s[static_cast<std::size_t>(EmissionBlock::kNotTracking)], 0.0);
  // The executor follows it from home without ever commanding below 0.
  PlanHeader h{};
  h.mount = rq.mount;
  auto ex = Executor::create(make_plan_view(*r, bufs, h), {0, 0}, -30'000'000);
  ASSERT_TRUE(ex.has_value());
  ex->for_each_until(r->end_us + 10'000'000, [](const StepEvent&) {});
  EXPECT_TRUE(ex->done());
  // (the stored plan touches -0.16 microstep at rest on the horizon: the executor holds 0 there,
  // counted as soft-limit ticks, well inside the lag threshold)
  std::printf("executor: el steps from %lld, soft-limit ticks %u, max lag %.3f usteps\n",
              static_cast<long long>(ex->status().axis[1].min_position_usteps),
              ex->status().axis[1].soft_limit_ticks, ex->status().axis[1].max_lag_usteps);
  EXPECT_GE(ex->status().axis[1].min_position_usteps, 0);
  EXPECT_FALSE(ex->status().lagged())
      << "max lag " << ex->status().axis[1].max_lag_usteps << " usteps at "
      << ex->status().axis[1].max_lag_t_us << " us, limited ticks "
      << ex->status().axis[1].limited_ticks;
}

// With backlash the motor may pass the elevation limit by half the play while the load (the
// axis) stays inside: the compensated plan ends 0.15 deg below 0 in motor terms, the executed
// load never goes below 0.
TEST(PlannerLimits, BacklashAtTheHorizonKeepsTheLoadInside) {
  IssTrack iss = iss_track();
  PlanRequest rq{};
  rq.mount = reference_mount_config();
  rq.mount.axis[1].backlash_deg = 0.3;  // 5.3 microsteps
  rq.track = track_function(iss);
  rq.track_start = iso("2022-08-22T19:39:58Z");
  rq.track_end = iso("2022-08-22T19:50:23Z");
  rq.safety.station = &iss.station;
  std::vector<Keyframe> kf(4000);
  std::vector<EmissionWindow> win(64);
  std::vector<PlanScratch> scratch(200000);
  const PlanBuffers bufs{kf.data(),  kf.size(),      win.data(),
                         win.size(), scratch.data(), scratch.size()};
  const auto r = plan_pass(rq, bufs);
  ASSERT_TRUE(r.has_value()) << static_cast<int>(r.error().code);
  EXPECT_LT(r->axis[1].min_deg, -0.1);  // the motor, compensated, below the limit
  EXPECT_GE(r->axis[1].min_deg, -0.15 - 0.03);
  PlanHeader h{};
  h.mount = rq.mount;
  auto ex = Executor::create(make_plan_view(*r, bufs, h), {0, 0}, -30'000'000);
  ASSERT_TRUE(ex.has_value());
  const double play = 0.3 / 0.05625;
  BacklashLoad load = BacklashLoad::engaged(play, 0.0, -1);  // resting on the home switch
  double motor = 0, min_load = 0;
  ex->for_each_until(r->end_us + 10'000'000, [&](const StepEvent& e) {
    if (e.axis != 1) return;
    motor += e.dir;
    min_load = std::fmin(min_load, load.follow(motor));
  });
  std::printf(
      "backlash 0.3 deg at the horizon: motor down to %lld usteps, load down to %.3f usteps\n",
      static_cast<long long>(ex->status().axis[1].min_position_usteps), min_load);
  EXPECT_GE(ex->status().axis[1].min_position_usteps, -3);  // floor of half the play (2.67)
  EXPECT_GE(min_load, 0.0 - 1e-9);
  // Since plan format v2 the stored motor track reaches -2.67 usteps (the exact compensation)
  // while the executor's command band is whole microsteps (-2): the executor clips there,
  // which its status reports as lag of at most the fraction cut off, never more.
  const lazo::AxisExecStatus& el = ex->status().axis[1];
  std::printf("elevation lag at the band: max %.3f usteps, %u ticks\n", el.max_lag_usteps,
              el.lag_ticks);
  EXPECT_LE(el.max_lag_usteps, play / 2 - 2.0 + 0.05);
  EXPECT_EQ(ex->status().axis[0].lag_ticks, 0u);
}

// The secondary alone too fast: a 5 deg elevation bump of 0.35 s sigma (peak 8.7 deg/s,
// 41 deg/s^2, twice the 20 deg/s^2 limit) at constant azimuth: smoothed (kAxisLimit), the stated
// error is the replayed one, the stored plan within the limits.
struct Bump {
  Instant t0;
  Result<Vec3, TrackGap> operator()(Instant t) const {
    const double s = static_cast<double>(t - t0) * 1e-6 - 30.0;
    const double el = (30.0 + 5.0 * std::exp(-s * s / (2 * 0.1225))) * kDegToRad,
                 az = 100.0 * kDegToRad;
    return Vec3{std::cos(el) * std::sin(az), std::cos(el) * std::cos(az), std::sin(el)};
  }
};

TEST(PlannerLimits, SecondaryAxisSmoothed) {
  Bump b{iso("2024-01-01T00:00:00Z")};
  PlanRequest rq{};
  rq.mount = reference_mount_config();
  rq.track = track_function(b);
  rq.track_start = b.t0;
  rq.track_end = b.t0 + 60'000'000;
  rq.safety.sun_exclusion_deg = 0;
  std::vector<Keyframe> kf(4000);
  std::vector<EmissionWindow> win(64);
  std::vector<PlanScratch> scratch(20000);
  const PlanBuffers bufs{kf.data(),  kf.size(),      win.data(),
                         win.size(), scratch.data(), scratch.size()};
  const auto r = plan_pass(rq, bufs);
  ASSERT_TRUE(r.has_value()) << static_cast<int>(r.error().code);
  ASSERT_EQ(r->deviation_count, 1u);
  const Deviation& d = r->deviations[0];
  EXPECT_EQ(d.kind, DeviationKind::kAxisLimit);
  EXPECT_EQ(d.axis, 1);
  EXPECT_GT(d.needed_accel_deg_s2, 30.0);
  // The replayed error at 1 ms, independently.
  const MountModel mm = *MountModel::create(rq.mount);
  double worst = 0;
  for (std::int64_t t = d.start_us; t <= d.end_us; t += 1000) {
    const auto dir = rq.track(r->start + t);
    ASSERT_TRUE(dir);
    const Vec3 v = *dir;
    const AxisAngles a = keyframe_axis_deg(mm, kf.data(), r->keyframe_count, t);
    worst = std::fmax(
        worst, angle_between_rad(mm.forward(a.deg[0], a.deg[1]), (1.0 / norm(v)) * v) * kRadToDeg);
  }
  std::printf(
      "secondary smoothing: %.2f s, needed %.1f deg/s^2, max error %.4f deg (replay %.4f), el "
      "accel %.2f of 20\n",
      static_cast<double>(d.end_us - d.start_us) * 1e-6, d.needed_accel_deg_s2, d.max_error_deg,
      worst, r->axis[1].max_accel_deg_s2);
  EXPECT_NEAR(d.max_error_deg, worst, 1e-6);
  EXPECT_GT(d.max_error_deg, 0.05);
  EXPECT_LT(d.max_error_deg, 5.0);
  EXPECT_LE(r->axis[1].max_accel_deg_s2, 20.0);
  EXPECT_LE(r->axis[1].max_rate_deg_s, 30.0);
  // Refused when cutting is off.
  rq.settings.allow_corner_cut = false;
  const auto off = plan_pass(rq, bufs);
  ASSERT_FALSE(off.has_value());
  EXPECT_EQ(off.error().code, PlanErrorCode::kKeyhole);
  EXPECT_EQ(off.error().axis, 1);
}

// A synthetic track circling in azimuth 0 -> 500 deg at 1 deg/s, elevation 30 deg (a LEO pass
// never turns more than 360 deg; a long track of a slow, high target can), on a mount whose
// azimuth spans 410 deg (-10..400): no k*360 shift fits, a rewind does.
struct Circle {
  Instant t0;
  Result<Vec3, TrackGap> operator()(Instant t) const {
    const double s = static_cast<double>(t - t0) * 1e-6;
    const double az = s * kDegToRad, el = 30.0 * kDegToRad;
    return Vec3{std::cos(el) * std::sin(az), std::cos(el) * std::cos(az), std::sin(el)};
  }
};

struct RewindCase {
  Circle c{iso("2024-01-01T00:00:00Z")};
  TimeInterval forbidden[1];
  std::vector<Keyframe> kf = std::vector<Keyframe>(4000);
  std::vector<EmissionWindow> win = std::vector<EmissionWindow>(64);
  std::vector<PlanScratch> scratch = std::vector<PlanScratch>(100000);
  PlanRequest rq{};
  RewindCase(RewindPolicy policy, bool with_forbidden) {
    rq.mount = reference_mount_config();
    rq.mount.axis[0].min_deg = -10;
    rq.mount.axis[0].max_deg = 400;
    rq.mount.axis[1].min_deg = -5;
    rq.track = track_function(c);
    rq.track_start = c.t0;
    rq.track_end = c.t0 + 500'000'000;
    rq.safety.sun_exclusion_deg = 0;
    rq.settings.rewind = policy;
    // (a rewind fits only between ~336 s and ~400 s: before, the track after it would still
    // need azimuths below -10; after, the track before it above 400)
    forbidden[0] = TimeInterval{c.t0 + 350'000'000, c.t0 + 390'000'000};
    if (with_forbidden) {
      rq.safety.forbidden = forbidden;
      rq.safety.forbidden_count = 1;
    }
  }
  Result<PlanResult, PlanError> plan() {
    return plan_pass(rq, PlanBuffers{kf.data(), kf.size(), win.data(), win.size(), scratch.data(),
                                     scratch.size()});
  }
};

TEST(PlannerLimits, RewindRefusedByDefault) {
  RewindCase c(RewindPolicy::kRefuse, false);
  const auto r = c.plan();
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, PlanErrorCode::kNoShiftFits);
}

void check_rewind(RewindCase& c, const PlanResult& r, const Deviation** out) {
  const Deviation* rw = nullptr;
  for (std::size_t i = 0; i < r.deviation_count; ++i)
    if (r.deviations[i].kind == DeviationKind::kRewind) rw = &r.deviations[i];
  ASSERT_NE(rw, nullptr);
  *out = rw;
  EXPECT_EQ(r.rewind_count, 1u);
  // The stored plan stays inside the azimuth limits, and it really turns back ~360 deg.
  EXPECT_GE(r.axis[0].min_deg, -10.0 - 0.03);
  EXPECT_LE(r.axis[0].max_deg, 400.0 + 0.03);
  EXPECT_LE(r.axis[0].max_rate_deg_s, 30.0);
  // Emission never during the rewind; tracking is exact outside it.
  for (std::size_t i = 0; i < r.window_count; ++i) {
    EXPECT_TRUE(c.win[i].end_us < rw->start_us || c.win[i].start_us > rw->end_us)
        << "window " << i << " overlaps the rewind";
  }
  EXPECT_LT(r.sampling.max_tracking_error_deg, 0.05625);
  EXPECT_GT(rw->max_error_deg, 10.0);  // the beam is off the target while rewinding
}

TEST(PlannerLimits, RewindScheduledWhereEmissionIsOffAnyway) {
  RewindCase c(RewindPolicy::kOutsideEmission, true);
  const auto r = c.plan();
  ASSERT_TRUE(r.has_value()) << static_cast<int>(r.error().code);
  const Deviation* rw = nullptr;
  check_rewind(c, *r, &rw);
  ASSERT_NE(rw, nullptr);
  std::printf(
      "rewind inside the forbidden interval: %.1f .. %.1f s of the track (%.1f s), max error %.1f "
      "deg\n",
      static_cast<double>(rw->start_us - r->track_start_us) * 1e-6,
      static_cast<double>(rw->end_us - r->track_start_us) * 1e-6,
      static_cast<double>(rw->end_us - rw->start_us) * 1e-6, rw->max_error_deg);
  EXPECT_GE(rw->start, c.forbidden[0].start);
  EXPECT_LE(rw->end, c.forbidden[0].end);
}

TEST(PlannerLimits, RewindWithEmissionOffDuringIt) {
  RewindCase c(RewindPolicy::kOutsideEmission, false);
  const auto r = c.plan();
  ASSERT_TRUE(r.has_value()) << static_cast<int>(r.error().code);
  const Deviation* rw = nullptr;
  check_rewind(c, *r, &rw);
  ASSERT_NE(rw, nullptr);
  std::printf(
      "rewind (no blocked time): %.1f .. %.1f s of the track, %zu emission windows, blocked "
      "not-tracking %.1f s\n",
      static_cast<double>(rw->start_us - r->track_start_us) * 1e-6,
      static_cast<double>(rw->end_us - r->track_start_us) * 1e-6, r->window_count,
      r->emission.blocked_s[static_cast<std::size_t>(EmissionBlock::kNotTracking)]);
  EXPECT_EQ(r->window_count, 2u);
  EXPECT_GT(r->emission.blocked_s[static_cast<std::size_t>(EmissionBlock::kNotTracking)], 10.0);
}

}  // namespace
}  // namespace lazo
