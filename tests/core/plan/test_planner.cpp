// Planner: realistic ISS pass (lazo::sgp4 + frames), north-crossing wrap, near-zenith keyhole
// on az-el (corner cut, replayed at 1 ms) and with flip, keyframe accuracy at 1 ms, emission
// windows (Sun cone, minimum elevation, horizon mask, forbidden intervals, refused requests).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "core/plan/planner_fixtures.hpp"
#include "core/reference_iss.hpp"
#include "lazo/elements/tle.hpp"
#include "lazo/plan/planner.hpp"
#include "lazo/sgp4/sgp4.hpp"
#include "lazo/sky/frames.hpp"
#include "lazo/sky/sun.hpp"

namespace lazo {
namespace {

using test::Buffers;
using test::great_circle;
using test::GreatCircle;
using test::iso;
using test::iss_request;
using test::iss_track;
using test::IssTrack;
using test::replay_error;
using test::sep_deg;
using test::test_mount;
using test::unit;

std::string describe_error(const Result<PlanResult, PlanError>& r) {
  if (r.has_value()) return "ok";
  char text[300];
  describe(r.error(), text, sizeof text);
  return text;
}

TEST(Planner, IssPassReferenceMountAdaptiveKeyframes) {
  IssTrack iss = iss_track();
  PlanRequest rq = iss_request(iss);
  Buffers b;
  const auto r = plan_pass(rq, b.view());
  ASSERT_TRUE(r.has_value()) << describe_error(r);
  const MountModel mm = *MountModel::create(rq.mount);
  EXPECT_EQ(r->deviation_count, 0u);
  EXPECT_LE(r->axis[0].max_rate_deg_s, 30.0);
  const std::size_t bytes = r->keyframe_count * 12;
  std::printf(
      "ISS adaptive: %zu keyframes (%zu B at 12 B), spacing min %.3f max %.3f s, "
      "stored-vs-planned max %.3f/%.3f usteps, knots over bound %zu, "
      "tracking error %.5f deg, ref rule dt %.3f s dtheta %.4f/%.4f deg, "
      "dt 1 s dtheta %.4f/%.4f\n",
      r->keyframe_count, bytes, r->sampling.spacing_min_s, r->sampling.spacing_max_s,
      r->sampling.max_error_usteps[0], r->sampling.max_error_usteps[1],
      r->sampling.knots_over_bound, r->sampling.max_tracking_error_deg,
      r->sampling.reference_rule_step_s, r->sampling.reference_rule_dtheta_max_deg[0],
      r->sampling.reference_rule_dtheta_max_deg[1], r->sampling.compare_dtheta_max_deg[0],
      r->sampling.compare_dtheta_max_deg[1]);
  EXPECT_LE(bytes, 8192u);
  EXPECT_NEAR(r->sampling.reference_rule_step_s, 0.225, 1e-12);
  // Every 1 ms: stored plan (interpolated) vs the exact axis angles of the track, in microsteps.
  double worst_us[2] = {0, 0};
  for (std::int64_t t = r->track_start_us; t <= r->track_end_us; t += 1000) {
    const auto dir = rq.track(r->start + t);
    ASSERT_TRUE(dir);
    const AxisAngles ex = mm.inverse(*dir, 0);
    for (int ax = 0; ax < 2; ++ax) {
      const double st = keyframe_state(b.kf.data(), r->keyframe_count, ax, t).pos_usteps;
      double deg = ex.deg[ax];
      if (ax == 0)
        deg = deg + 360.0 * std::nearbyint((deg_from_usteps(mm.axis(0), st) - deg) / 360.0);
      const double err = std::fabs(st - usteps_from_deg(mm.axis(ax), deg));
      worst_us[ax] = std::fmax(worst_us[ax], err);
    }
  }
  std::printf("ISS 1 ms check: max |stored - exact| = %.4f / %.4f usteps\n", worst_us[0],
              worst_us[1]);
  // Interpolation <= bound (0.25) plus knot rounding (<= 0.5).
  EXPECT_LE(worst_us[0], 0.75);
  EXPECT_LE(worst_us[1], 0.75);
  EXPECT_GT(r->emission.windows, 0u);
}

TEST(Planner, FixedStepCountsAndError) {
  IssTrack iss = iss_track();
  PlanRequest rq{};
  rq.mount = test_mount();
  rq.track = track_function(iss);
  rq.track_start = iso("2022-08-22T19:39:58Z");
  rq.track_end = iso("2022-08-22T19:50:23Z");
  rq.safety.sun_exclusion_deg = 0;
  rq.settings.sampling = SamplingMode::kFixed;
  rq.settings.fixed_step_us = 1'000'000;
  Buffers b;
  const auto r = plan_pass(rq, b.view());
  ASSERT_TRUE(r.has_value());
  std::printf("ISS fixed 1 s: %zu keyframes, stored-vs-planned max %.4f/%.4f usteps\n",
              r->keyframe_count, r->sampling.max_error_usteps[0], r->sampling.max_error_usteps[1]);
  EXPECT_GT(r->keyframe_count, 620u);
  EXPECT_LT(r->keyframe_count, 640u);
}

TEST(Planner, NorthCrossingPassNoRewind) {
  // Moves from azimuth ~300 through north to ~60: the first solution wraps 360 -> 0.
  const Instant t0 = iso("2022-08-22T19:45:00Z");
  GreatCircle gc = great_circle(t0, 0.0, 35.0, 0.6);
  PlanRequest rq{};
  rq.mount = test_mount();
  rq.track = track_function(gc);
  rq.track_start = t0 - 120'000'000;
  rq.track_end = t0 + 120'000'000;
  rq.safety.sun_exclusion_deg = 0;
  rq.has_current_position = true;
  rq.current_axis_deg[0] = 200;  // parked at +200: the plan should use the 0..360 side
  Buffers b;
  const auto r = plan_pass(rq, b.view());
  ASSERT_TRUE(r.has_value()) << describe_error(r);
  EXPECT_EQ(r->rewind_count, 0u);
  EXPECT_EQ(r->deviation_count, 0u);
  EXPECT_LT(r->axis[0].max_deg - r->axis[0].min_deg, 180.0);  // one sweep, no 360 rewind
  EXPECT_GE(r->axis[0].min_deg, -270.0);
  EXPECT_LE(r->axis[0].max_deg, 270.0);
  // Monotone primary over the track (it moves one way: through north, no rewind).
  const MountModel mm = *MountModel::create(rq.mount);
  double prev = keyframe_axis_deg(mm, b.kf.data(), r->keyframe_count, r->track_start_us).deg[0];
  const double dir = keyframe_axis_deg(mm, b.kf.data(), r->keyframe_count, r->track_end_us).deg[0] -
                     prev;
  for (std::int64_t t = r->track_start_us; t <= r->track_end_us; t += 100'000) {
    const double x = keyframe_axis_deg(mm, b.kf.data(), r->keyframe_count, t).deg[0];
    EXPECT_GE((x - prev) * dir, -1e-6);
    prev = x;
  }
  std::printf("north crossing: primary %.2f .. %.2f deg\n", r->axis[0].min_deg, r->axis[0].max_deg);
  // South-crossing pass: two shifts fit -270..270; the one nearest the park position wins.
  GreatCircle south = great_circle(t0, 180.0, 35.0, 0.6);
  rq.track = track_function(south);
  rq.current_axis_deg[0] = 100;
  const auto r1 = plan_pass(rq, b.view());
  ASSERT_TRUE(r1.has_value());
  EXPECT_GT(r1->axis[0].min_deg, 90.0);
  rq.current_axis_deg[0] = -100;
  const auto r2 = plan_pass(rq, b.view());
  ASSERT_TRUE(r2.has_value());
  EXPECT_LT(r2->axis[0].max_deg, -90.0);
  // Soft limits 0..360 only: the north crossing fits no shift, refused with context.
  rq.track = track_function(gc);
  rq.mount.axis[0].min_deg = 0;
  rq.mount.axis[0].max_deg = 360;
  const auto r3 = plan_pass(rq, b.view());
  ASSERT_FALSE(r3.has_value());
  EXPECT_EQ(r3.error().code, PlanErrorCode::kNoShiftFits);
}

TEST(Planner, KeyholeAzEl895CornerCutStatedErrorMatchesReplay) {
  const Instant t0 = iso("2022-08-22T19:45:00Z");
  GreatCircle gc = great_circle(t0, 90.0, 89.5, 1.05);  // ~ISS at 420 km near the zenith
  PlanRequest rq{};
  rq.mount = test_mount();  // 30 deg/s, 20 deg/s^2
  rq.track = track_function(gc);
  rq.track_start = t0 - 75'000'000;
  rq.track_end = t0 + 75'000'000;
  rq.safety.sun_exclusion_deg = 0;
  rq.safety.max_emission_error_deg = 0.1;
  Buffers b;
  const auto r = plan_pass(rq, b.view());
  ASSERT_TRUE(r.has_value()) << describe_error(r);
  ASSERT_EQ(r->deviation_count, 1u);
  const Deviation& d = r->deviations[0];
  EXPECT_EQ(d.kind, DeviationKind::kKeyhole);
  EXPECT_FALSE(d.switches_solution);
  EXPECT_GT(d.needed_rate_deg_s, 30.0);
  EXPECT_LE(r->axis[0].max_rate_deg_s, 30.0);
  EXPECT_LE(r->axis[0].max_accel_deg_s2, 20.0);
  EXPECT_LE(r->axis[1].max_rate_deg_s, 30.0);
  const MountModel mm = *MountModel::create(rq.mount);
  const double replayed = replay_error(mm, *r, b.kf.data(), rq.track, d.start_us, d.end_us + 1000);
  std::printf(
      "keyhole az-el 89.5: interval %.3f s .. %.3f s (%.3f s), stated %.4f deg, "
      "replayed %.4f deg, direct peak %.1f deg/s, %zu keyframes\n",
      static_cast<double>(d.start_us - r->track_start_us) * 1e-6 - 75.0,
      static_cast<double>(d.end_us - r->track_start_us) * 1e-6 - 75.0,
      static_cast<double>(d.end_us - d.start_us) * 1e-6, d.max_error_deg, replayed,
      d.needed_rate_deg_s, r->keyframe_count);
  EXPECT_NEAR(replayed, d.max_error_deg, 1e-9);
  EXPECT_GT(d.max_error_deg, 0.5);
  // Outside the keyhole the beam follows.
  const double outside_before = replay_error(mm, *r, b.kf.data(), rq.track, r->track_start_us,
                                             d.start_us);
  EXPECT_LT(outside_before, 0.1);
  // No emission inside the keyhole where the error exceeds 0.1 deg.
  for (std::size_t w = 0; w < r->window_count; ++w) {
    EXPECT_LT(replay_error(mm, *r, b.kf.data(), rq.track, b.win[w].start_us, b.win[w].end_us),
              0.1 + 0.05);
  }
  // Corner cutting off: refused, never a violation.
  rq.settings.allow_corner_cut = false;
  const auto r2 = plan_pass(rq, b.view());
  ASSERT_FALSE(r2.has_value());
  EXPECT_EQ(r2.error().code, PlanErrorCode::kKeyhole);
  char text[200];
  describe(r2.error(), text, sizeof text);
  std::printf("refused: %s\n", text);
}

TEST(Planner, KeyholeWithFlipGoesOverTheTop) {
  const Instant t0 = iso("2022-08-22T19:45:00Z");
  GreatCircle gc = great_circle(t0, 90.0, 89.5, 1.05);
  PlanRequest rq{};
  rq.mount = test_mount();
  rq.mount.type = MountType::kAzElFlip;
  rq.mount.axis[1].max_deg = 185;
  rq.track = track_function(gc);
  rq.track_start = t0 - 75'000'000;
  rq.track_end = t0 + 75'000'000;
  rq.safety.sun_exclusion_deg = 0;
  Buffers b;
  const auto r = plan_pass(rq, b.view());
  ASSERT_TRUE(r.has_value()) << describe_error(r);
  ASSERT_EQ(r->deviation_count, 1u);
  EXPECT_TRUE(r->deviations[0].switches_solution);
  EXPECT_EQ(r->end_solution, 1);
  EXPECT_GT(r->axis[1].max_deg, 90.0);
  std::printf("keyhole flip: stated %.4f deg over %.3f s\n", r->deviations[0].max_error_deg,
              static_cast<double>(r->deviations[0].end_us - r->deviations[0].start_us) * 1e-6);
  EXPECT_LT(r->deviations[0].max_error_deg, 0.6);
}

Vec3 sun_enu(const StationFrame& st, Instant t) {
  const SunPosition s = sun_position_at(t);
  return unit(pef_to_enu(st, teme_to_pef(earth_rotation_at(t, 0.0), s.teme_unit)));
}

TEST(Planner, EmissionSunConeRefusesRequestedWindowAndSplitsAutomatic) {
  IssTrack iss = iss_track();  // only for its station
  const Instant t0 = iso("2022-08-22T19:45:00Z");
  const Vec3 sun = sun_enu(iss.station, t0);
  ASSERT_GT(sun.z, 0.1);
  // A slow great circle through the Sun direction at t0.
  double saz = 0, sel = 0;
  az_el_of_enu(sun, &saz, &sel);
  GreatCircle gc{t0, enu_unit_from_az_el(saz + 90.0, 0.0), sun, 0.5};
  PlanRequest rq{};
  rq.mount = test_mount();
  rq.track = track_function(gc);
  rq.track_start = t0 - 120'000'000;
  rq.track_end = t0 + 120'000'000;
  rq.safety.station = &iss.station;
  Buffers b;
  const auto r = plan_pass(rq, b.view());
  ASSERT_TRUE(r.has_value()) << describe_error(r);
  ASSERT_EQ(r->window_count, 2u);
  const MountModel mm = *MountModel::create(rq.mount);
  for (std::size_t w = 0; w < r->window_count; ++w) {
    for (std::int64_t t = b.win[w].start_us; t < b.win[w].end_us; t += 1000) {
      const AxisAngles a = keyframe_axis_deg(mm, b.kf.data(), r->keyframe_count, t);
      ASSERT_GE(sep_deg(mm.forward(a.deg[0], a.deg[1]), sun_enu(iss.station, r->start + t)), 30.0);
    }
  }
  EXPECT_GT(r->emission.blocked_s[static_cast<std::size_t>(EmissionBlock::kSun)], 100.0);
  // A requested window over the whole track sweeps through the cone: refused.
  const TimeInterval req{rq.track_start, rq.track_end};
  rq.safety.requested = &req;
  rq.safety.requested_count = 1;
  const auto r2 = plan_pass(rq, b.view());
  ASSERT_FALSE(r2.has_value());
  EXPECT_EQ(r2.error().code, PlanErrorCode::kEmissionUnsafe);
  EXPECT_EQ(r2.error().block, EmissionBlock::kSun);
  char text[200];
  describe(r2.error(), text, sizeof text);
  std::printf("refused: %s\n", text);
  // A requested window outside the cone is kept.
  const TimeInterval ok{rq.track_start, rq.track_start + 20'000'000};
  rq.safety.requested = &ok;
  const auto r3 = plan_pass(rq, b.view());
  ASSERT_TRUE(r3.has_value());
  EXPECT_EQ(r3->window_count, 1u);
}

void expect_windows(const PlanResult& r, const Buffers& b, const PlanRequest& rq, double min_el,
                    const HorizonMask* mask) {
  const MountModel mm = *MountModel::create(rq.mount);
  for (std::size_t w = 0; w < r.window_count; ++w) {
    for (std::int64_t t = b.win[w].start_us; t < b.win[w].end_us; t += 1000) {
      const AxisAngles a = keyframe_axis_deg(mm, b.kf.data(), r.keyframe_count, t);
      double az = 0, el = 0;
      az_el_of_enu(mm.forward(a.deg[0], a.deg[1]), &az, &el);
      ASSERT_GE(el, min_el);
      if (mask != nullptr) {
        ASSERT_GE(el, horizon_mask_elevation_deg(*mask, az));
      }
      for (std::size_t i = 0; i < rq.safety.forbidden_count; ++i) {
        ASSERT_FALSE(r.start + t >= rq.safety.forbidden[i].start &&
                     r.start + t < rq.safety.forbidden[i].end);
      }
    }
  }
}

TEST(Planner, EmissionMinimumElevation) {
  IssTrack iss = iss_track();
  PlanRequest rq = iss_request(iss);
  rq.safety.min_emission_elevation_deg = 20;
  Buffers b;
  const auto r = plan_pass(rq, b.view());
  ASSERT_TRUE(r.has_value());
  ASSERT_GE(r->window_count, 1u);
  expect_windows(*r, b, rq, 20.0, nullptr);
  EXPECT_GT(r->emission.blocked_s[static_cast<std::size_t>(EmissionBlock::kElevation)], 60.0);
}

TEST(Planner, EmissionHorizonMask) {
  IssTrack iss = iss_track();
  PlanRequest rq = iss_request(iss);
  const double az[4] = {0, 90, 180, 270};
  const double el[4] = {40, 40, 5, 5};
  HorizonMask mask{az, el, 4};
  EXPECT_NEAR(horizon_mask_elevation_deg(mask, 45), 40.0, 1e-12);
  EXPECT_NEAR(horizon_mask_elevation_deg(mask, 135), 22.5, 1e-12);
  EXPECT_NEAR(horizon_mask_elevation_deg(mask, 315), 22.5, 1e-12);  // wraps through 360
  rq.safety.horizon = mask;
  Buffers b;
  const auto r = plan_pass(rq, b.view());
  ASSERT_TRUE(r.has_value());
  expect_windows(*r, b, rq, 0.0, &mask);
  EXPECT_GT(r->emission.blocked_s[static_cast<std::size_t>(EmissionBlock::kHorizonMask)], 10.0);
}

TEST(Planner, EmissionForbiddenInterval) {
  IssTrack iss = iss_track();
  PlanRequest rq = iss_request(iss);
  const TimeInterval forb{iso("2022-08-22T19:44:00Z"), iso("2022-08-22T19:45:00Z")};
  rq.safety.forbidden = &forb;
  rq.safety.forbidden_count = 1;
  Buffers b;
  const auto r = plan_pass(rq, b.view());
  ASSERT_TRUE(r.has_value());
  EXPECT_GE(r->window_count, 2u);
  expect_windows(*r, b, rq, 0.0, nullptr);
  EXPECT_NEAR(r->emission.blocked_s[static_cast<std::size_t>(EmissionBlock::kForbidden)], 60.0,
              0.05);
  // A request inside the forbidden interval is refused.
  rq.safety.requested = &forb;
  rq.safety.requested_count = 1;
  const auto r2 = plan_pass(rq, b.view());
  ASSERT_FALSE(r2.has_value());
  EXPECT_EQ(r2.error().block, EmissionBlock::kForbidden);
}

// The bang-coast-bang profile between two states: it reaches them, or says why not.
TEST(Planner, ProfileReachesItsEndsOrSaysWhy) {
  const auto p = detail::solve_profile(0.0, 0.0, 10.0, 1.0, 20.0, 2.0, 0.5);
  ASSERT_TRUE(p) << to_string(p.error());
  const detail::ProfileState end = detail::profile_state(*p, 20.0);
  EXPECT_NEAR(end.x, 10.0, 1e-9);
  EXPECT_NEAR(end.v, 1.0, 1e-12);
  using E = detail::ProfileError;
  const auto code = [](const Result<detail::Profile, E>& r) { return r ? E{0xff} : r.error(); };
  EXPECT_EQ(code(detail::solve_profile(0, 0, 1, 0, 0.0, 1, 1)), E::kInvalidArgument);
  EXPECT_EQ(code(detail::solve_profile(0, 0, 1, 0, 1, -1, 1)), E::kInvalidArgument);
  EXPECT_EQ(code(detail::solve_profile(NAN, 0, 1, 0, 1, 1, 1)), E::kInvalidArgument);
  EXPECT_EQ(code(detail::solve_profile(0, 3, 1, 0, 10, 2, 1)), E::kEndRate);
  EXPECT_EQ(code(detail::solve_profile(0, -1, 1, 1, 1, 2, 1)), E::kRateChange);
  EXPECT_EQ(code(detail::solve_profile(0, 0, 100, 0, 10, 2, 1)), E::kDistance);
}

TEST(Planner, ErrorsAreValues) {
  IssTrack iss = iss_track();
  PlanRequest rq = iss_request(iss);
  Buffers b;
  PlanBuffers small = b.view();
  small.keyframe_capacity = 10;
  auto r = plan_pass(rq, small);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, PlanErrorCode::kKeyframeCapacity);
  EXPECT_GT(r.error().needed, 10u);
  small = b.view();
  small.scratch_capacity = 100;
  r = plan_pass(rq, small);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, PlanErrorCode::kScratchCapacity);
  rq.settings.rate_margin = 2;
  r = plan_pass(rq, b.view());
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, PlanErrorCode::kInvalidSettings);
}

}  // namespace
}  // namespace lazo
