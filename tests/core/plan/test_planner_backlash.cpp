// Backlash: the planner's take-up at every reversal, the executor's approach move and the one
// load model (BacklashLoad) they share. The realistic ISS pass on a mount with 0.5 deg of play
// in elevation (which reverses at culmination) and 0.3 deg in azimuth: executed step by step
// and pushed through the play model, the LOAD is as close to the track with compensation as
// the motor of a mount without play (~1.07 microsteps worst: stored plan + step quantisation;
// within one microstep of the track but for that quantisation), and lags by about half the
// play without it.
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

TEST(Backlash, LoadModel) {
  BacklashLoad l = BacklashLoad::engaged(4.0, 10.0, +1);
  EXPECT_DOUBLE_EQ(l.load, 8.0);
  EXPECT_DOUBLE_EQ(l.follow(11.0), 9.0);  // dragged
  EXPECT_DOUBLE_EQ(l.follow(8.0), 9.0);   // inside the play: stays
  EXPECT_DOUBLE_EQ(l.follow(7.0), 9.0);   // at the other edge
  EXPECT_DOUBLE_EQ(l.follow(5.0), 7.0);   // dragged down
  BacklashLoad z = BacklashLoad::engaged(0.0, 3.0, -1);
  EXPECT_DOUBLE_EQ(z.follow(-2.5), -2.5);  // no play: the load is the motor
}

struct Outcome {
  PlanResult r{};
  double max_load_error_usteps[2] = {0, 0};  // executed, through the play model, vs the track
  std::vector<double> load[2];               // every 10 ms of the track span
};

// Plans the ISS pass with the given play, executes it from home and replays the load.
Outcome run_pass(double el_play_deg, double az_play_deg, bool compensate, int initial_engagement) {
  IssTrack iss = iss_track();
  PlanRequest rq{};
  rq.mount = reference_mount_config();
  rq.mount.axis[1].min_deg = -5;
  rq.mount.axis[0].backlash_deg = az_play_deg;
  rq.mount.axis[1].backlash_deg = el_play_deg;
  rq.track = track_function(iss);
  rq.track_start = iso("2022-08-22T19:39:58Z");
  rq.track_end = iso("2022-08-22T19:50:23Z");
  rq.safety.station = &iss.station;
  rq.settings.compensate_backlash = compensate;
  std::vector<Keyframe> kf(4000);
  std::vector<EmissionWindow> win(64);
  std::vector<PlanScratch> scratch(200000);
  const PlanBuffers bufs{kf.data(),  kf.size(),      win.data(),
                         win.size(), scratch.data(), scratch.size()};
  const auto res = plan_pass(rq, bufs);
  Outcome o;
  EXPECT_TRUE(res.has_value());
  if (!res) return o;
  o.r = *res;
  PlanHeader h{};
  h.mount = rq.mount;
  const PlanView view = make_plan_view(o.r, bufs, h);
  const MountModel mm = *MountModel::create(rq.mount);
  auto ex = Executor::create(view, {0, 0}, -60'000'000);
  EXPECT_TRUE(ex.has_value());
  if (!ex) return o;
  std::vector<StepEvent> ev;
  ex->for_each_until(o.r.end_us + 10'000'000, [&](const StepEvent& e) { ev.push_back(e); });
  EXPECT_TRUE(ex->done());
  // The load of each axis through the play, from a start engaged on either side.
  double play[2];
  BacklashLoad load[2];
  double motor[2] = {0, 0};
  for (int ax = 0; ax < 2; ++ax) {
    play[ax] = rq.mount.axis[ax].backlash_deg * usteps_per_deg(rq.mount.axis[ax]);
    load[ax] = BacklashLoad::engaged(play[ax], 0.0, initial_engagement);
  }
  std::size_t next = 0;
  for (std::int64_t t = o.r.track_start_us; t <= o.r.track_end_us; t += 10'000) {
    for (; next < ev.size() && ev[next].t_us <= t; ++next) {
      motor[ev[next].axis] += ev[next].dir;
      load[ev[next].axis].follow(motor[ev[next].axis]);
    }
    const auto d = rq.track(o.r.start + t);
    if (!d) continue;
    const AxisAngles want = mm.inverse(*d, 0);
    for (int ax = 0; ax < 2; ++ax) {
      double deg = want.deg[ax];
      if (ax == 0) {
        const double near = deg_from_usteps(mm.axis(0), load[0].load);
        deg += 360.0 * std::nearbyint((near - deg) / 360.0);
      }
      const double err = std::fabs(load[ax].load - usteps_from_deg(mm.axis(ax), deg));
      o.max_load_error_usteps[ax] = std::fmax(o.max_load_error_usteps[ax], err);
      o.load[ax].push_back(load[ax].load);
    }
  }
  return o;
}

double max_diff(const std::vector<double>& a, const std::vector<double>& b) {
  double m = 0;
  for (std::size_t i = 0; i < a.size() && i < b.size(); ++i)
    m = std::fmax(m, std::fabs(a[i] - b[i]));
  return m;
}

TEST(Backlash, CompensatedLoadWithinOneMicrostepUncompensatedLags) {
  const double el_play = 0.5, az_play = 0.3;  // 8.9 and 5.3 microsteps
  // The same pass on a mount without play: what the executor achieves at best (stored plan
  // within 0.75 microstep of the track, issued steps within 0.625 of the command).
  const Outcome ideal = run_pass(0.0, 0.0, true, +1);
  std::printf("no play: motor vs track max %.3f / %.3f usteps\n", ideal.max_load_error_usteps[0],
              ideal.max_load_error_usteps[1]);
  for (int engaged : {+1, -1}) {
    const Outcome with = run_pass(el_play, az_play, true, engaged);
    const Outcome without = run_pass(el_play, az_play, false, engaged);
    const double d_with[2] = {max_diff(with.load[0], ideal.load[0]),
                              max_diff(with.load[1], ideal.load[1])};
    const double d_without[2] = {max_diff(without.load[0], ideal.load[0]),
                                 max_diff(without.load[1], ideal.load[1])};
    std::printf(
        "  load vs the no-play mount's motor: max %.3f / %.3f usteps with compensation, %.3f / "
        "%.3f without\n",
        d_with[0], d_with[1], d_without[0], d_without[1]);
    // Without compensation the load trails the play-free mount by about half the play
    // (4.4 / 2.7 usteps); with it, the difference is the two quantisations (the load is the
    // whole-step motor count minus a fractional half play), below 2 microsteps.
    EXPECT_LT(d_with[0], 2.0);
    EXPECT_LT(d_with[1], 2.0);
    EXPECT_GT(d_without[1], 0.5 * 8.9 - 1.0);
    EXPECT_GT(d_without[0], 0.5 * 5.3 - 1.0);
    std::printf(
        "backlash el %.2f / az %.2f deg, start engaged %+d: load vs track max %.3f / %.3f usteps "
        "with "
        "compensation, %.3f / %.3f without; planner replay error %.5f / %.5f deg; reversals az %u "
        "el %u\n",
        el_play, az_play, engaged, with.max_load_error_usteps[0], with.max_load_error_usteps[1],
        without.max_load_error_usteps[0], without.max_load_error_usteps[1],
        with.r.sampling.max_tracking_error_deg, without.r.sampling.max_tracking_error_deg,
        with.r.axis[0].backlash_reversals, with.r.axis[1].backlash_reversals);
    EXPECT_EQ(with.r.axis[1].backlash_reversals, 1u);  // elevation turns once, at culmination
    EXPECT_EQ(with.r.axis[0].backlash_reversals, 0u);  // azimuth never turns on this pass
    // Against the track itself: as close as the mount without play (within 0.1 microstep).
    EXPECT_LE(with.max_load_error_usteps[0], ideal.max_load_error_usteps[0] + 0.1);
    EXPECT_LE(with.max_load_error_usteps[1], ideal.max_load_error_usteps[1] + 0.1);
    EXPECT_GT(without.max_load_error_usteps[1], 0.5 * 8.9 - 1.0);
    // The planner's own replay (the same load model) states the same thing.
    EXPECT_LT(with.r.sampling.max_tracking_error_deg, 0.05625);
    EXPECT_GT(without.r.sampling.max_tracking_error_deg, 0.2);
  }
}

TEST(Backlash, NoPlayNoChange) {
  const Outcome a = run_pass(0.0, 0.0, true, +1);
  const Outcome b = run_pass(0.0, 0.0, false, +1);
  EXPECT_EQ(a.r.keyframe_count, b.r.keyframe_count);
  EXPECT_EQ(a.r.axis[1].backlash_reversals, 0u);
  EXPECT_DOUBLE_EQ(a.max_load_error_usteps[1], b.max_load_error_usteps[1]);
  // Stored plan (<= 0.75 microstep from the track) + issued steps (<= 0.625 from the command).
  EXPECT_LE(a.max_load_error_usteps[0], 1.375);
  EXPECT_LE(a.max_load_error_usteps[1], 1.375);
}

}  // namespace
}  // namespace lazo
