// On-board planning (onboard.hpp) against the host path on the reference ISS pass (station
// unsam of data/lazo.toml, mount labosat of data/mounts.toml = reference_mount_config()):
//  - AOS/LOS within 0.1 s of core find_passes (1 ms tolerance);
//  - the encoded plan decodes to the generated keyframes;
//  - axis positions within one microstep of the core planner's plan (plan_pass, the planner of
//    `lazo plan`, same track function as cmd_plan.cpp) when both are sampled every 10 ms over
//    the track, for 1 Hz and 10 Hz keyframes;
//  - emission windows (Sun cone) agree with the planner's;
//  - keyhole: an overhead pass is refused on az-el and planned on the flipped solution on
//    az-el-flip; unwrap picks the k*360 that fits from the park position.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include "core/reference_iss.hpp"
#include "core/sgp4_status.hpp"
#include "lazo/elements/tle.hpp"
#include "lazo/executor/executor.hpp"
#include "lazo/mount/mount.hpp"
#include "lazo/onboard/onboard.hpp"
#include "lazo/passes/passes.hpp"
#include "lazo/plan/planner.hpp"
#include "lazo/sky/refraction.hpp"
#include "lazo/wire/element_record.hpp"
#include "lazo/wire/plan_format.hpp"

namespace lazo {
namespace {

using test::iso;
ElementSet iss() { return test::iss_elements(); }
StationRecord unsam() { return test::unsam_station(); }

// The track of host/cli/sky_track.cpp (SkyTrack::enu): SGP4, then sky_direction at
// earth_rotation_at(t, dut1) with refraction.
struct HostTrack {
  const sgp4::Propagator* prop;
  StationFrame frame;
  double dut1_s;
  RefractionSettings refraction;
  Result<Vec3, TrackGap> operator()(Instant t) const {
    sgp4::StateTeme st{};
    if (sgp4::testing::propagate_into(*prop, t, &st) != sgp4::Status::kOk)
      return fail(TrackGap::kUnavailable);
    return sky_direction(frame, earth_rotation_at(t, dut1_s),
                         StateVector{vec3_from(st.r_km), vec3_from(st.v_km_s)}, refraction)
        .unit;
  }
};

struct Onboard {
  std::vector<Keyframe> kf = std::vector<Keyframe>(20000);
  std::vector<EmissionWindow> win = std::vector<EmissionWindow>(16);
  std::vector<std::uint8_t> plan = std::vector<std::uint8_t>(200000);
  OnboardBuffers buffers() {
    return OnboardBuffers{kf.data(), kf.size(), win.data(), win.size(), plan.data(), plan.size()};
  }
};

Pass host_pass(const sgp4::Propagator& sat, const StationFrame& frame, const StationRecord& st,
               Instant from) {
  PassSettings ps{};
  ps.min_elevation_deg = st.min_elevation_deg;
  ps.refraction = st.refraction;
  ps.dut1_s = st.dut1_s;
  ps.compute_lighting = false;
  Pass out[64];
  const auto r = find_passes(sat, frame, PassWindow{from, from + 2 * kMicrosPerDay}, ps, out, 64);
  EXPECT_TRUE(r.has_value());
  EXPECT_GE(r->count, 1u);
  return out[r->count > 0 && out[0].starts_before_window ? 1 : 0];
}

// park_deg: the axes' current position (null: home) for both planners; *turns_out: the k*360
// shift both chose.
void compare_with_host_planner(std::int64_t step_us, const MountConfig& mount, bool host_fixed,
                               const char* now_iso = "2022-08-22T19:20:00Z",
                               const double* park_deg = nullptr, int* turns_out = nullptr) {
  const ElementSet e = iss();
  StationRecord st = unsam();
  // A 5 deg threshold (`lazo plan --min-el 5`): the host planner refuses a lead-in/out that
  // dips below the 0 deg soft limit by any amount, the board only by a rounded microstep.
  st.min_elevation_deg = 5.0;
  const Instant now = iso(now_iso);
  OnboardSettings s{};
  s.keyframe_step_us = step_us;
  if (park_deg != nullptr) {
    s.has_current_position = true;
    s.current_axis_deg[0] = park_deg[0];
    s.current_axis_deg[1] = park_deg[1];
  }
  Onboard ob;
  const auto r = plan_onboard(e, st, mount, now, s, ob.buffers());
  ASSERT_TRUE(r.has_value()) << [&] {
    char t[160];
    describe(r.error(), t, sizeof t);
    return std::string(t);
  }();

  const auto sat = sgp4::Propagator::create(e);
  const auto frame = make_station_frame(st.station);
  const Pass hp = host_pass(*sat, *frame, st, now);
  EXPECT_LE(std::llabs(r->pass.aos - hp.aos.t), 100'000) << r->pass.aos - hp.aos.t;
  EXPECT_LE(std::llabs(r->pass.los - hp.los.t), 100'000) << r->pass.los - hp.los.t;
  std::printf("AOS diff %lld us, LOS diff %lld us, TCA diff %lld us; max el %.4f vs %.4f\n",
              static_cast<long long>(r->pass.aos - hp.aos.t),
              static_cast<long long>(r->pass.los - hp.los.t),
              static_cast<long long>(r->pass.tca - hp.tca.t), r->pass.max_elevation_deg,
              hp.tca.el_apparent_deg);

  // The bytes decode to the generated keyframes.
  std::vector<Keyframe> dk(r->keyframe_count);
  std::vector<EmissionWindow> dw(16);
  const auto view = decode_plan(ob.plan.data(), r->plan_bytes, dk.data(), dk.size(), dw.data(),
                                dw.size());
  ASSERT_TRUE(view.has_value());
  ASSERT_EQ(view->keyframe_count, r->keyframe_count);
  for (std::size_t k = 0; k < dk.size(); ++k) {
    EXPECT_EQ(dk[k].t_us, ob.kf[k].t_us);
    EXPECT_EQ(dk[k].pos_usteps[0], ob.kf[k].pos_usteps[0]);
    EXPECT_EQ(dk[k].pos_usteps[1], ob.kf[k].pos_usteps[1]);
    EXPECT_EQ(dk[k].rate_usteps_s[0], ob.kf[k].rate_usteps_s[0]);
    EXPECT_EQ(dk[k].rate_usteps_s[1], ob.kf[k].rate_usteps_s[1]);
  }
  EXPECT_EQ(view->header.start.utc_us, r->start.utc_us);
  EXPECT_EQ(view->header.norad_id, 25544u);

  // The host planner on the same track span (AOS..LOS of the on-board search).
  HostTrack track{&*sat, *frame, st.dut1_s, st.refraction};
  PlanRequest rq{};
  rq.mount = mount;
  rq.station_lat_deg = st.station.lat_deg;
  rq.track = track_function(track);
  // The span the board tracks (AOS..LOS less the seconds where a lead-in from rest would take the
  // elevation axis below 0: cmd_plan.cpp raises its start elevation for the same reason).
  rq.track_start = r->start + r->track_start_us;
  rq.track_end = r->start + r->track_end_us;
  rq.safety.station = &*frame;
  rq.safety.dut1_s = st.dut1_s;
  rq.safety.sun_exclusion_deg = st.sun_exclusion_deg;
  rq.safety.min_emission_elevation_deg = st.min_elevation_deg;
  if (park_deg != nullptr) {
    rq.has_current_position = true;
    rq.current_axis_deg[0] = park_deg[0];
    rq.current_axis_deg[1] = park_deg[1];
  }
  // `lazo plan --dt-ms` (fixed keyframes at the board's cadence): the keyframe instants coincide.
  if (host_fixed) {
    rq.settings.sampling = SamplingMode::kFixed;
    rq.settings.fixed_step_us = step_us;
  }
  std::vector<Keyframe> hk(20000);
  std::vector<EmissionWindow> hw(64);
  std::vector<PlanScratch> scratch(plan_scratch_count(rq.track_start, rq.track_end, 10'000) +
                                   20000);
  const PlanBuffers pb{hk.data(), hk.size(), hw.data(), hw.size(), scratch.data(), scratch.size()};
  const auto hr = plan_pass(rq, pb);
  ASSERT_TRUE(hr.has_value()) << [&] {
    char t[200];
    describe(hr.error(), t, sizeof t);
    return std::string(t);
  }();
  EXPECT_EQ(hr->turns, r->turns);
  EXPECT_EQ(hr->start_solution, r->solution);
  if (turns_out != nullptr) *turns_out = r->turns;

  // Lead-in from rest and lead-out to rest, a second implementation on the board (per end, in
  // whole milliseconds and whole microsteps from the stored keyframe rates; the host: one
  // length for both ends in whole grid steps from the planned rates): the same lengths to a grid
  // step where min_lead_in_us dominates, the same rest points to rounding.
  EXPECT_LE(std::llabs(r->track_start_us - hr->track_start_us), 10'000);
  EXPECT_LE(std::llabs((r->end_us - r->track_end_us) - (hr->end_us - hr->track_end_us)), 10'000);
  const std::size_t ob_last = r->keyframe_count - 1, h_last = hr->keyframe_count - 1;
  for (int a = 0; a < 2; ++a) {
    EXPECT_LE(std::fabs(ob.kf[0].pos_usteps[a] - hr->preposition_usteps[a]), 2.0) << "axis " << a;
    EXPECT_LE(std::fabs(ob.kf[0].pos_usteps[a] - hk[0].pos_usteps[a]), 2.0) << "axis " << a;
    EXPECT_LE(std::fabs(ob.kf[ob_last].pos_usteps[a] - hk[h_last].pos_usteps[a]), 2.0)
        << "axis " << a;
    EXPECT_EQ(ob.kf[0].rate_usteps_s[a], 0.0f);
    EXPECT_EQ(ob.kf[ob_last].rate_usteps_s[a], 0.0f);
  }

  double max_diff[2] = {0, 0};
  std::int64_t worst_at[2] = {0, 0};
  const Instant ob_from = r->start + r->track_start_us, ob_to = r->start + r->track_end_us;
  std::printf("on-board track %+.3f .. %+.3f s after AOS (LOS at %+.3f)\n",
              static_cast<double>(ob_from - r->pass.aos) * 1e-6,
              static_cast<double>(ob_to - r->pass.aos) * 1e-6,
              static_cast<double>(r->pass.los - r->pass.aos) * 1e-6);
  for (std::size_t d = 0; d < hr->deviation_count; ++d) {
    std::printf("host deviation %s axis %u: %+.3f .. %+.3f s after AOS\n",
                to_string(hr->deviations[d].kind), hr->deviations[d].axis,
                static_cast<double>(hr->deviations[d].start - r->pass.aos) * 1e-6,
                static_cast<double>(hr->deviations[d].end - r->pass.aos) * 1e-6);
  }
  // Compared where both follow the track: the on-board track span minus the host's lead-in /
  // lead-out catch-ups (deviations).
  std::int64_t compared = 0;
  for (Instant t = ob_from; t <= ob_to; t = t + 10'000) {
    bool in_dev = false;
    for (std::size_t d = 0; d < hr->deviation_count; ++d) {
      if (t >= hr->deviations[d].start && t <= hr->deviations[d].end) in_dev = true;
    }
    if (in_dev) continue;
    ++compared;
    for (int a = 0; a < 2; ++a) {
      const double p_ob = interpolate_axis(dk.data(), dk.size(), a, t - r->start).pos_usteps;
      const double p_h =
          interpolate_axis(hk.data(), hr->keyframe_count, a, t - hr->start).pos_usteps;
      const double d = std::fabs(p_ob - p_h);
      if (d > max_diff[a]) {
        max_diff[a] = d;
        worst_at[a] = t - r->pass.aos;
      }
    }
  }
  EXPECT_GT(compared, (ob_to - ob_from) / 10'000 - 1000);
  std::printf(
      "step %lld ms: %zu keyframes, %zu plan bytes, %u SGP4 calls; max |onboard - host| "
      "az %.3f usteps (at AOS+%.2f s), el %.3f usteps (at AOS+%.2f s); host %zu keyframes\n",
      static_cast<long long>(step_us / 1000), r->keyframe_count, r->plan_bytes, r->evaluations,
      max_diff[0], static_cast<double>(worst_at[0]) * 1e-6, max_diff[1],
      static_cast<double>(worst_at[1]) * 1e-6, hr->keyframe_count);
  EXPECT_LE(max_diff[0], 1.0);
  EXPECT_LE(max_diff[1], 1.0);

  // Emission windows: same count, edges within 0.1 s (plan times differ by the lead-ins).
  ASSERT_EQ(r->window_count, hr->window_count);
  for (std::size_t w = 0; w < r->window_count; ++w) {
    const Instant ob_a = r->start + ob.win[w].start_us, ob_b = r->start + ob.win[w].end_us;
    const Instant h_a = hr->start + hw[w].start_us, h_b = hr->start + hw[w].end_us;
    std::printf("window %zu: onboard %+.3f .. %+.3f s, host %+.3f .. %+.3f s after AOS\n", w,
                static_cast<double>(ob_a - r->pass.aos) * 1e-6,
                static_cast<double>(ob_b - r->pass.aos) * 1e-6,
                static_cast<double>(h_a - r->pass.aos) * 1e-6,
                static_cast<double>(h_b - r->pass.aos) * 1e-6);
    // The host applies the limits to the replayed beam of its stored plan as well as to the
    // target, the board to the target: <= 1 microstep (0.056 deg) apart, ~0.25 s at 5 deg.
    EXPECT_LE(std::llabs(ob_a - h_a), 300'000);
    EXPECT_LE(std::llabs(ob_b - h_b), 300'000);
  }
}

// 1 Hz on the reference mount against `lazo plan --dt-ms 1000` (same keyframe instants) and
// against the default adaptive plan.
TEST(Onboard, ReferencePassAgreesWithHostPlanner1Hz) {
  compare_with_host_planner(1'000'000, reference_mount_config(), true);
}
// The pass search, track, lead-in/out and emission windows of the board stay a second, compact
// implementation (flash): both planners on the passes of three days, and with the axes parked
// where the k*360 shift (choose_primary_turns, shared) must move the primary by a turn.
TEST(Onboard, PassesOfThreeDaysAgreeWithHostPlanner) {
  for (const char* now : {"2022-08-22T21:00:00Z", "2022-08-23T08:00:00Z", "2022-08-24T00:00:00Z",
                          "2022-08-24T12:00:00Z"}) {
    SCOPED_TRACE(now);
    compare_with_host_planner(1'000'000, reference_mount_config(), true, now);
  }
  // The pass after 2022-08-24T00:00Z spans about -236 .. -166 deg of azimuth: +360 fits the
  // 270 deg limit and puts its start nearer an azimuth parked at 150 deg.
  const double park[2] = {150.0, 30.0};
  int turns = 0;
  compare_with_host_planner(1'000'000, reference_mount_config(), true, "2022-08-24T00:00:00Z", park,
                            &turns);
  EXPECT_EQ(turns, 1);
}

TEST(Onboard, ReferencePassAgreesWithAdaptiveHostPlan1Hz) {
  compare_with_host_planner(1'000'000, reference_mount_config(), false);
}
// The board runs the on-board plan through the same executor as uploaded plans: decoded from
// the bytes, executed from a 60 s early start, every step issued, no lag, the axes end where the
// last keyframe says, and each step event lies within one microstep of the plan.
TEST(Onboard, ExecutorRunsTheOnboardPlan) {
  Onboard ob;
  StationRecord st = unsam();
  st.min_elevation_deg = 5.0;
  const auto r = plan_onboard(iss(), st, reference_mount_config(), iso("2022-08-22T19:20:00Z"),
                              OnboardSettings{}, ob.buffers());
  ASSERT_TRUE(r.has_value());
  std::vector<Keyframe> dk(r->keyframe_count);
  std::vector<EmissionWindow> dw(16);
  const auto view = decode_plan(ob.plan.data(), r->plan_bytes, dk.data(), dk.size(), dw.data(),
                                dw.size());
  ASSERT_TRUE(view.has_value());
  static Executor ex;
  const std::int32_t start[2] = {static_cast<std::int32_t>(dk[0].pos_usteps[0]),
                                 static_cast<std::int32_t>(dk[0].pos_usteps[1])};
  ASSERT_TRUE(ex.reset(*view, start, -60'000'000).has_value());
  std::vector<StepEvent> ev(4096);
  std::int64_t until = -60'000'000;
  std::int64_t pos[2] = {start[0], start[1]};
  double worst = 0;
  std::size_t events = 0;
  while (!ex.done() && until < r->end_us + 10'000'000) {
    until += 100'000;
    std::size_t n = 0;
    while ((n = ex.run_until(until, ev.data(), ev.size())) > 0) {
      for (std::size_t k = 0; k < n; ++k) {
        pos[ev[k].axis] += ev[k].dir;
        const double p = interpolate_axis(dk.data(), dk.size(), ev[k].axis, ev[k].t_us).pos_usteps;
        worst = std::max(worst, std::fabs(static_cast<double>(pos[ev[k].axis]) - p));
      }
      events += n;
    }
  }
  ASSERT_TRUE(ex.done());
  EXPECT_FALSE(ex.status().lagged());
  EXPECT_GT(events, 1000u);
  EXPECT_EQ(pos[0], dk.back().pos_usteps[0]);
  EXPECT_EQ(pos[1], dk.back().pos_usteps[1]);
  EXPECT_LE(worst, 1.0);
  std::printf("%zu step events, max |step position - plan| %.3f usteps\n", events, worst);
}

// 10 Hz: on the reference mount the rounding of positions to whole microsteps makes the stored
// plan's acceleration exceed 20 deg/s^2 (the host planner refuses `--dt-ms 100` for the same
// reason); with 60 deg/s^2 axes it plans, and agrees with the host's adaptive plan.
TEST(Onboard, TenHertzNeedsAxesThatTakeTheRoundingNoise) {
  Onboard ob;
  StationRecord st = unsam();
  st.min_elevation_deg = 5.0;
  OnboardSettings s{};
  s.keyframe_step_us = 100'000;
  const auto r = plan_onboard(iss(), st, reference_mount_config(), iso("2022-08-22T19:20:00Z"), s,
                              ob.buffers());
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, OnboardErrorCode::kStoredLimit);
  EXPECT_TRUE(r.error().accel);
  EXPECT_GT(r.error().value, 20.0);
  MountConfig fast = reference_mount_config();
  fast.axis[0].max_accel_deg_s2 = fast.axis[1].max_accel_deg_s2 = 60.0;
  compare_with_host_planner(100'000, fast, false);
}

TEST(Onboard, ErrorsAreValues) {
  const ElementSet e = iss();
  const StationRecord st = unsam();
  Onboard ob;
  OnboardSettings s{};
  s.keyframe_step_us = 50'000;  // 20 Hz: outside 1..10 Hz
  EXPECT_EQ(plan_onboard(e, st, reference_mount_config(), iso("2022-08-22T19:20:00Z"), s,
                         ob.buffers())
                .error()
                .code,
            OnboardErrorCode::kSettings);
  s = OnboardSettings{};
  OnboardBuffers small = ob.buffers();
  small.keyframe_capacity = 10;
  const auto r = plan_onboard(e, st, reference_mount_config(), iso("2022-08-22T19:20:00Z"), s,
                              small);
  ASSERT_EQ(r.error().code, OnboardErrorCode::kKeyframeCapacity);
  EXPECT_GT(r.error().needed, 600u);
  small = ob.buffers();
  small.plan_capacity = 100;
  EXPECT_EQ(plan_onboard(e, st, reference_mount_config(), iso("2022-08-22T19:20:00Z"), s, small)
                .error()
                .code,
            OnboardErrorCode::kEncode);
  // No pass: an equatorial GEO never rises over a station at 80 deg north (threshold 10 deg).
  StationRecord north = st;
  north.station.lat_deg = 85.0;
  north.min_elevation_deg = 10.0;
  s.search_span_us = 86'400'000'000LL;
  EXPECT_EQ(plan_onboard(e, north, reference_mount_config(), iso("2022-08-22T19:20:00Z"), s,
                         ob.buffers())
                .error()
                .code,
            OnboardErrorCode::kNoPass);
}

// The next pass search finds every pass find_passes finds over two days, in order.
TEST(Onboard, NextPassMatchesFindPassesOverTwoDays) {
  const ElementSet e = iss();
  StationRecord st = unsam();
  st.min_elevation_deg = 10.0;  // shorter passes, some grazing
  const auto sat = sgp4::Propagator::create(e);
  const auto frame = make_station_frame(st.station);
  PassSettings ps{};
  ps.min_elevation_deg = st.min_elevation_deg;
  ps.refraction = st.refraction;
  ps.dut1_s = st.dut1_s;
  ps.compute_lighting = false;
  const Instant from = iso("2022-08-22T00:00:00Z");
  Pass out[64];
  const auto r = find_passes(*sat, *frame, PassWindow{from, from + 2 * kMicrosPerDay}, ps, out, 64);
  ASSERT_TRUE(r.has_value());
  ASSERT_GE(r->count, 4u);
  Instant now = from;
  double min_max_el = 90;
  for (std::size_t i = 0; i < r->count; ++i) {
    if (out[i].starts_before_window || out[i].ends_after_window) continue;
    const auto p = onboard_next_pass(*sat, *frame, st, now, OnboardSettings{});
    ASSERT_TRUE(p.has_value()) << i;
    EXPECT_LE(std::llabs(p->aos - out[i].aos.t), 100'000) << i;
    EXPECT_LE(std::llabs(p->los - out[i].los.t), 100'000) << i;
    EXPECT_NEAR(p->max_elevation_deg, out[i].tca.el_apparent_deg, 1e-3) << i;
    if (out[i].tca.el_apparent_deg < min_max_el) min_max_el = out[i].tca.el_apparent_deg;
    now = p->los;
  }
  std::printf("%zu passes, lowest culmination %.2f deg\n", r->count, min_max_el);
}

// An overhead pass (the station put under the ground track): a keyhole, refused with the instant,
// the axis, the rate it needs and the limit -- on az-el and on az-el-flip alike.
TEST(Onboard, KeyholeIsRefusedWithContext) {
  const ElementSet e = iss();
  const auto sat = sgp4::Propagator::create(e);
  const Instant t = iso("2022-08-22T19:45:00Z");
  sgp4::StateTeme stt{};
  ASSERT_EQ(sgp4::testing::propagate_into(*sat, t, &stt), sgp4::Status::kOk);
  const Vec3 pef = teme_to_pef(earth_rotation_at(t, 0.0), vec3_from(stt.r_km));
  StationRecord st = unsam();
  st.station.lat_deg = std::atan2(pef.z, std::hypot(pef.x, pef.y)) * kRadToDeg;
  st.station.lon_deg = std::atan2(pef.y, pef.x) * kRadToDeg;
  Onboard ob;
  const Instant now = t - 20 * 60 * kMicrosPerSecond;
  MountConfig flip = reference_mount_config();
  flip.type = MountType::kAzElFlip;
  flip.axis[1].max_deg = 180.0;
  for (const MountConfig& m : {reference_mount_config(), flip}) {
    const auto r = plan_onboard(e, st, m, now, OnboardSettings{}, ob.buffers());
    ASSERT_FALSE(r.has_value());
    EXPECT_EQ(r.error().code, OnboardErrorCode::kKeyhole);
    EXPECT_EQ(r.error().axis, 0);
    EXPECT_GT(r.error().value, r.error().limit);
    EXPECT_LE(std::llabs(r.error().at - t), 30 * kMicrosPerSecond);
  }
}

// A cable wrap narrower than the pass: az-el refuses (kNoShiftFits); az-el-flip plans the pass
// on the second solution (azimuth + 180, elevation over the top).
TEST(Onboard, FlipWhenTheAzimuthRangeDoesNotFit) {
  const ElementSet e = iss();
  const StationRecord st = unsam();
  Onboard ob;
  const Instant now = iso("2022-08-22T19:20:00Z");
  const auto base = plan_onboard(e, st, reference_mount_config(), now, OnboardSettings{},
                                 ob.buffers());
  ASSERT_TRUE(base.has_value());
  double lo = 1e9, hi = -1e9;
  for (std::size_t k = 1; k + 1 < base->keyframe_count; ++k) {
    const double a = deg_from_usteps(reference_mount_config().axis[0], ob.kf[k].pos_usteps[0]);
    lo = std::min(lo, a);
    hi = std::max(hi, a);
  }
  ASSERT_LT(hi - lo, 170.0);
  MountConfig m = reference_mount_config();
  m.axis[0].min_deg = lo + 180.0 - 360.0 - 2.0;  // fits the second solution only
  m.axis[0].max_deg = hi + 180.0 - 360.0 + 2.0;
  m.axis[0].home_deg = 0.5 * (m.axis[0].min_deg + m.axis[0].max_deg);
  m.axis[1].max_deg = 180.0;
  const auto refused = plan_onboard(e, st, m, now, OnboardSettings{}, ob.buffers());
  ASSERT_FALSE(refused.has_value());
  EXPECT_EQ(refused.error().code, OnboardErrorCode::kNoShiftFits);
  m.type = MountType::kAzElFlip;
  const auto r = plan_onboard(e, st, m, now, OnboardSettings{}, ob.buffers());
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->solution, 1);
  // Elevation mirrored: 180 - el, so above 90 over the whole track.
  for (std::size_t k = 1; k + 1 < r->keyframe_count; ++k) {
    EXPECT_GE(deg_from_usteps(m.axis[1], ob.kf[k].pos_usteps[1]), 90.0 - 1e-9);
  }
}

// Unwrap: the k*360 closest to the park position among those that fit the soft limits.
TEST(Onboard, UnwrapChoosesTheShiftFromThePark) {
  const ElementSet e = iss();
  const StationRecord st = unsam();
  const MountConfig mc = reference_mount_config();
  const Instant now = iso("2022-08-22T19:20:00Z");
  Onboard ob;
  OnboardSettings s{};
  const auto base = plan_onboard(e, st, mc, now, s, ob.buffers());
  ASSERT_TRUE(base.has_value());
  double lo = 1e9, hi = -1e9;
  for (std::size_t k = 1; k + 1 < base->keyframe_count; ++k) {
    const double a = deg_from_usteps(mc.axis[0], ob.kf[k].pos_usteps[0]);
    lo = std::min(lo, a);
    hi = std::max(hi, a);
  }
  const auto p0 = static_cast<std::int32_t>(ob.kf[1].pos_usteps[0]);
  const double first = deg_from_usteps(mc.axis[0], p0);
  for (int dk : {-1, 1}) {
    const bool fits = lo + 360.0 * dk >= mc.axis[0].min_deg &&
                      hi + 360.0 * dk <= mc.axis[0].max_deg;
    s.has_current_position = true;
    s.current_axis_deg[0] = first + 360.0 * dk;
    const auto r = plan_onboard(e, st, mc, now, s, ob.buffers());
    ASSERT_TRUE(r.has_value());
    EXPECT_EQ(r->turns - base->turns, fits ? dk : 0) << dk;
    EXPECT_EQ(ob.kf[1].pos_usteps[0] - p0, 6400 * (r->turns - base->turns));
  }
  MountConfig narrow = mc;
  narrow.axis[0].min_deg = -20.0;
  narrow.axis[0].max_deg = 20.0;
  const auto refused = plan_onboard(e, st, narrow, now, OnboardSettings{}, ob.buffers());
  ASSERT_FALSE(refused.has_value());
  EXPECT_EQ(refused.error().code, OnboardErrorCode::kNoShiftFits);
}

}  // namespace
}  // namespace lazo
