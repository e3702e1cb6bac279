// The plan executor: every keyframe reached within one microstep at its time, the rate and
// acceleration limits never exceeded (checked on the step times alone), pre-positioning,
// plans that ask too much (lag reported, limits kept), determinism and cost.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "core/sgp4_status.hpp"
#include "lazo/elements/tle.hpp"
#include "lazo/executor/executor.hpp"
#include "lazo/sgp4/sgp4.hpp"
#include "lazo/sky/frames.hpp"
#include "lazo/wire/plan_format.hpp"

namespace {

using namespace lazo;

constexpr double kPer = 0.05625;  // deg per microstep of the reference mount

struct Plan {
  PlanHeader header{};
  std::vector<Keyframe> kf;
  Plan() {
    header.mount.axis[0].min_deg = -720;
    header.mount.axis[0].max_deg = 720;
    header.mount.axis[1].min_deg = -10;
    header.mount.axis[1].max_deg = 190;
  }
  [[nodiscard]] PlanView view() const { return PlanView{header, kf.data(), kf.size(), nullptr, 0}; }
  void limits(double rate_deg_s, double accel_deg_s2) {
    for (auto& a : header.mount.axis) {
      a.max_rate_deg_s = rate_deg_s;
      a.max_accel_deg_s2 = accel_deg_s2;
    }
  }
};

// ---- Running and checking ---------------------------------------------------------------------

struct ExecRun {
  std::vector<StepEvent> ev;
  ExecutorStatus status{};
  std::int64_t end_us = 0;
  double ns_per_event = 0;
};

// Runs to the end in windows of `window_us`, through a small buffer (the resumption path).
ExecRun run(const Plan& p, std::int32_t sx, std::int32_t sy, std::int64_t start_us,
            const ExecutorConfig& cfg = {}, std::int64_t window_us = 50'000) {
  auto ex = Executor::create(p.view(), {sx, sy}, start_us, cfg);
  EXPECT_TRUE(ex.has_value());
  ExecRun r;
  if (!ex.has_value()) return r;
  StepEvent buf[7];
  const auto t0 = std::chrono::steady_clock::now();
  for (std::int64_t t = start_us; !ex->done(); t += window_us) {
    std::size_t n;
    while ((n = ex->run_until(t + window_us, buf, 7)) > 0) r.ev.insert(r.ev.end(), buf, buf + n);
    EXPECT_LT(t, ex->end_time_us() + window_us) << "does not finish";
    if (t > ex->end_time_us() + window_us) break;
  }
  const auto t1 = std::chrono::steady_clock::now();
  r.ns_per_event = std::chrono::duration<double, std::nano>(t1 - t0).count() /
                   static_cast<double>(std::max<std::size_t>(r.ev.size(), 1));
  r.status = ex->status();
  r.end_us = ex->end_time_us();
  return r;
}

struct LimitReport {
  std::int64_t min_interval_us = INT64_MAX;
  double worst_rate_ratio = 0;       // max over steps of (1e6 / interval) / max rate
  double worst_accel_ratio = 0;      // with the 1 us quantisation allowance
  double worst_accel_ratio_raw = 0;  // naive, from the integer intervals
  std::size_t reversals = 0;
};

// Checks one axis's step times against its limits:
//  * no two steps closer than 1 / max rate;
//  * for three consecutive steps in the same direction, the change of the step rate over the
//    time between the interval midpoints is at most max accel. Each event is rounded up to a
//    whole microsecond, so each interval is known to +-1 us: the check uses the smallest rate
//    change compatible with that.
LimitReport check_limits(const std::vector<StepEvent>& ev, int axis, double vmax, double amax) {
  LimitReport r;
  std::vector<StepEvent> a;
  for (const auto& e : ev) {
    if (e.axis == axis) a.push_back(e);
  }
  for (std::size_t i = 1; i < a.size(); ++i) {
    const std::int64_t d = a[i].t_us - a[i - 1].t_us;
    r.min_interval_us = std::min(r.min_interval_us, d);
    EXPECT_GE(static_cast<double>(d) * vmax, 1e6 * (1 - 1e-12)) << "axis " << axis << " step " << i;
    r.worst_rate_ratio = std::max(r.worst_rate_ratio, 1e6 / static_cast<double>(d) / vmax);
    if (a[i].dir != a[i - 1].dir) ++r.reversals;
  }
  for (std::size_t i = 2; i < a.size(); ++i) {
    if (a[i].dir != a[i - 1].dir || a[i - 1].dir != a[i - 2].dir) continue;
    const double d1 = static_cast<double>(a[i - 1].t_us - a[i - 2].t_us);
    const double d2 = static_cast<double>(a[i].t_us - a[i - 1].t_us);
    const double raw = std::fabs(1e6 / d2 - 1e6 / d1) / ((d1 + d2) / 2 * 1e-6);
    r.worst_accel_ratio_raw = std::max(r.worst_accel_ratio_raw, raw / amax);
    // (1.001: the crossing itself is solved to ~1e-16 s; 1e-3 us is a generous margin.)
    constexpr double q = 1.001;
    const double lo1 = 1e6 / (d1 + q), hi1 = 1e6 / std::max(d1 - q, 0.5);
    const double lo2 = 1e6 / (d2 + q), hi2 = 1e6 / std::max(d2 - q, 0.5);
    const double gap = std::max({0.0, lo2 - hi1, lo1 - hi2});
    const double acc = gap / ((d1 + d2 + 2 * q) / 2 * 1e-6);
    r.worst_accel_ratio = std::max(r.worst_accel_ratio, acc / amax);
    EXPECT_LE(acc, amax * (1 + 1e-9))
        << "axis " << axis << " step " << i << " intervals " << d1 << " " << d2;
  }
  return r;
}

// Position of an axis (start + signed steps) after every event with t <= t_us.
struct Positions {
  std::vector<std::int64_t> t[2];
  std::vector<std::int64_t> pos[2];
  std::int64_t start[2];
  [[nodiscard]] std::int64_t at(int axis, std::int64_t t_us) const {
    const auto& tt = t[axis];
    const auto it = std::upper_bound(tt.begin(), tt.end(), t_us);
    if (it == tt.begin()) return start[axis];
    return pos[axis][static_cast<std::size_t>(it - tt.begin()) - 1];
  }
};
Positions positions(const std::vector<StepEvent>& ev, std::int32_t sx, std::int32_t sy) {
  Positions p;
  p.start[0] = sx;
  p.start[1] = sy;
  std::int64_t cur[2] = {sx, sy};
  for (const auto& e : ev) {
    cur[e.axis] += e.dir;
    p.t[e.axis].push_back(e.t_us);
    p.pos[e.axis].push_back(cur[e.axis]);
  }
  return p;
}

struct TrackReport {
  double keyframe_worst = 0;        // max |count - keyframe position| at keyframe times
  double between_worst = 0;         // max |count - Hermite| on a 10 ms grid of the plan
  double between_mean[2] = {0, 0};  // mean (count - Hermite) per axis on that grid
  double between_rms[2] = {0, 0};
};
TrackReport check_tracking(const Plan& p, const Positions& pos, std::int64_t bias_us = 0) {
  TrackReport r;
  for (const Keyframe& k : p.kf) {
    for (int a = 0; a < 2; ++a) {
      const double e = std::fabs(static_cast<double>(pos.at(a, k.t_us - bias_us)) -
                                 k.pos_usteps[a]);
      r.keyframe_worst = std::max(r.keyframe_worst, e);
    }
  }
  double n = 0;
  for (std::int64_t t = p.kf.front().t_us; t <= p.kf.back().t_us; t += 10'000) {
    n += 1;
    for (int a = 0; a < 2; ++a) {
      const double h = interpolate_axis(p.kf.data(), p.kf.size(), a, t).pos_usteps;
      const double d = static_cast<double>(pos.at(a, t - bias_us)) - h;
      r.between_worst = std::max(r.between_worst, std::fabs(d));
      r.between_mean[a] += d;
      r.between_rms[a] += d * d;
    }
  }
  for (int a = 0; a < 2; ++a) {
    r.between_mean[a] /= n;
    r.between_rms[a] = std::sqrt(r.between_rms[a] / n);
  }
  return r;
}

void print_run(const char* name, const ExecRun& r, const TrackReport& tr,
               const LimitReport (&lim)[2]) {
  std::printf(
      "[ exec ] %s: %zu events, keyframes within %.3f ustep, between %.3f; "
      "rate <= %.4f x max, accel <= %.4f x max (raw integer intervals %.3f); "
      "max lag %.3f / %.3f ustep, lag ticks %u / %u, limited ticks %u / %u, "
      "delayed steps %llu / %llu, %.0f ns per event on this host\n",
      name, r.ev.size(), tr.keyframe_worst, tr.between_worst,
      std::max(lim[0].worst_rate_ratio, lim[1].worst_rate_ratio),
      std::max(lim[0].worst_accel_ratio, lim[1].worst_accel_ratio),
      std::max(lim[0].worst_accel_ratio_raw, lim[1].worst_accel_ratio_raw),
      r.status.axis[0].max_lag_usteps, r.status.axis[1].max_lag_usteps, r.status.axis[0].lag_ticks,
      r.status.axis[1].lag_ticks, r.status.axis[0].limited_ticks, r.status.axis[1].limited_ticks,
      static_cast<unsigned long long>(r.status.axis[0].delayed_steps),
      static_cast<unsigned long long>(r.status.axis[1].delayed_steps), r.ns_per_event);
}

double vmax_usteps(const Plan& p, int a) { return p.header.mount.axis[a].max_rate_deg_s / kPer; }
double amax_usteps(const Plan& p, int a) { return p.header.mount.axis[a].max_accel_deg_s2 / kPer; }

// ---- Plans ------------------------------------------------------------------------------------

// Sinusoids on both axes, keyframes every `dt_us`, exact rates, peak rate / accel as fractions
// of the limits.
Plan sine_plan(double rate_frac, double accel_frac, std::int64_t dt_us, double duration_s) {
  Plan p;
  const double vmax = vmax_usteps(p, 0), amax = amax_usteps(p, 0);
  // A sin(w t): peak rate A w, peak accel A w^2.
  const double w0 = (accel_frac * amax) / (rate_frac * vmax);
  const double a0 = rate_frac * vmax / w0;
  const double w1 = 1.7 * w0, a1 = a0 / (1.7 * 1.7) * 0.8;
  for (std::int64_t t = 0; t <= static_cast<std::int64_t>(duration_s * 1e6); t += dt_us) {
    const double s = static_cast<double>(t) * 1e-6;
    Keyframe k{};
    k.t_us = t;
    k.pos_usteps[0] = static_cast<std::int32_t>(std::llround(a0 * std::sin(w0 * s)));
    k.pos_usteps[1] = static_cast<std::int32_t>(std::llround(800 + a1 * std::sin(w1 * s + 0.3)));
    k.rate_usteps_s[0] = static_cast<float>(a0 * w0 * std::cos(w0 * s));
    k.rate_usteps_s[1] = static_cast<float>(a1 * w1 * std::cos(w1 * s + 0.3));
    p.kf.push_back(k);
  }
  return p;
}

// The reference ISS pass (which = 0) or the highest pass in 4 days (which = -1) as keyframes
// every `every_s` seconds, positions from the 100 ms track.
const char* kIss1 = "1 25544U 98067A   22234.80516302  .00007508  00000+0  13799-3 0  9999";
const char* kIss2 = "2 25544  51.6443   6.5497 0005169 147.0432 333.3572 15.50290805355518";

Plan iss_plan(int which, double every_s) {
  auto e = parse_tle(kIss1, std::strlen(kIss1), kIss2, std::strlen(kIss2));
  const auto prop = *sgp4::Propagator::create(*e);
  const auto st = *make_station_frame(Geodetic{-34.587353, -58.520116, 0.0});
  auto look = [&](std::int64_t ms, double* az, double* el) {
    sgp4::StateTeme s{};
    const Instant t = Instant::from_unix_ms(ms);
    EXPECT_EQ(sgp4::testing::propagate_into(prop, t, &s), sgp4::Status::kOk);
    const AzEl ae = az_el(st, earth_rotation_at(t, 0.0), vec3_from(s.r_km));
    *az = ae.az_deg;
    *el = ae.el_geometric_deg;
  };
  double az = 0, el = 0;
  std::int64_t t = prop.epoch().unix_ms_floor();
  look(t, &az, &el);
  while (el > 0) look(t += 10'000, &az, &el);
  std::int64_t best = 0;
  double best_peak = -90;
  for (const std::int64_t stop = t + 4 * 86'400'000LL; t < stop;) {
    while (el <= 0) look(t += 10'000, &az, &el);
    const std::int64_t rise = t;
    double peak = el;
    while (el > 0) {
      peak = std::max(peak, el);
      look(t += 10'000, &az, &el);
    }
    if (peak > best_peak) {
      best_peak = peak;
      best = rise;
    }
    if (which == 0) break;
  }
  std::int64_t g = (best - 10'000) / 1000 * 1000;
  for (look(g, &az, &el); el <= 0; look(g, &az, &el)) g += 1000;
  Plan p;
  const std::int64_t step_ms = static_cast<std::int64_t>(every_s * 1000);
  double prev_az = az, unwrapped = az;
  for (std::int64_t tm = g; el > 0; tm += step_ms) {
    look(tm, &az, &el);
    if (el <= 0) break;
    unwrapped += std::fmod(az - prev_az + 540.0, 360.0) - 180.0;
    prev_az = az;
    double a1, e1, a2, e2;
    look(tm + 50, &a1, &e1);
    look(tm - 50, &a2, &e2);
    Keyframe k{};
    k.t_us = (tm - g) * 1000;
    k.pos_usteps[0] = plan_quantise_position(unwrapped / kPer);  // sub-microstep (format v2)
    k.pos_usteps[1] = plan_quantise_position(el / kPer);
    k.rate_usteps_s[0] = static_cast<float>((std::fmod(a1 - a2 + 540.0, 360.0) - 180.0) / 0.1 /
                                            kPer);
    k.rate_usteps_s[1] = static_cast<float>((e1 - e2) / 0.1 / kPer);
    p.kf.push_back(k);
  }
  std::printf("[ exec ] ISS pass (%s): peak %.2f deg, %zu keyframes every %.1f s, %.1f min\n",
              which == 0 ? "reference" : "highest in 4 days", best_peak, p.kf.size(), every_s,
              static_cast<double>(p.kf.back().t_us) / 60e6);
  return p;
}

// ---- Tests ------------------------------------------------------------------------------------

// run() from (sx, sy), then the tracking against the plan and each axis's steps against its
// limits, printed under `name`.
struct CheckedRun {
  ExecRun r;
  Positions pos;
  TrackReport tr;
  LimitReport lim[2];
};
CheckedRun run_checked(const Plan& p, std::int32_t sx, std::int32_t sy, std::int64_t start_us,
                       const char* name) {
  CheckedRun c;
  c.r = run(p, sx, sy, start_us);
  c.pos = positions(c.r.ev, sx, sy);
  c.tr = check_tracking(p, c.pos);
  for (int a = 0; a < 2; ++a)
    c.lim[a] = check_limits(c.r.ev, a, vmax_usteps(p, a), amax_usteps(p, a));
  print_run(name, c.r, c.tr, c.lim);
  return c;
}

TEST(executor, SmoothPlanWithinOneMicrostepAndLimits) {
  const Plan p = sine_plan(0.7, 0.5, 500'000, 60.0);
  const CheckedRun c = run_checked(p, -1500, 300, -20'000'000, "sine 0.7 vmax / 0.5 amax");
  const ExecRun& r = c.r;
  const TrackReport& tr = c.tr;
  EXPECT_LE(tr.keyframe_worst, 1.0);
  EXPECT_LE(tr.between_worst, 1.0);
  EXPECT_FALSE(r.status.lagged());
  EXPECT_LT(r.status.axis[0].max_lag_usteps, 0.05);
  EXPECT_LT(r.status.axis[1].max_lag_usteps, 0.05);
  EXPECT_FALSE(r.status.preposition_late);
  // Events are in time order over both axes.
  for (std::size_t i = 1; i < r.ev.size(); ++i) ASSERT_LE(r.ev[i - 1].t_us, r.ev[i].t_us);
}

TEST(executor, PlanAtTheLimits) {
  // Peak rate 0.98 x max, peak accel 0.9 x max: feasible, tight.
  const Plan p = sine_plan(0.98, 0.9, 250'000, 40.0);
  const CheckedRun c = run_checked(p, 0, 800, -10'000'000, "sine 0.98 vmax / 0.9 amax");
  const TrackReport& tr = c.tr;
  EXPECT_LE(tr.keyframe_worst, 1.0);
  EXPECT_LE(tr.between_worst, 1.0);
}

TEST(executor, IssReferencePass) {
  const Plan p = iss_plan(0, 1.0);
  const std::int32_t park[2] = {0, 0};
  const CheckedRun c = run_checked(p, park[0], park[1], -60'000'000, "ISS reference pass");
  const ExecRun& r = c.r;
  const TrackReport& tr = c.tr;
  std::printf("[ exec ]   count - Hermite: mean %.4f / %.4f, rms %.4f / %.4f usteps\n",
              tr.between_mean[0], tr.between_mean[1], tr.between_rms[0], tr.between_rms[1]);
  EXPECT_LE(tr.keyframe_worst, 1.0);
  // Round to nearest while an axis moves one way: |count - x| <= 1/2, x within the controller's
  // lag (< 0.05) of the plan; 1/2 + h (0.05) right after the elevation's reversal.
  EXPECT_LE(tr.between_worst, 0.5 + 0.05 + 0.05);
  for (int a = 0; a < 2; ++a) {
    EXPECT_LT(std::fabs(tr.between_mean[a]), 0.02) << a;  // unbiased (was 0.125 with the
    EXPECT_LT(tr.between_rms[a], 1.0 / std::sqrt(12.0) + 0.02) << a;  // old hysteresis)
  }
  EXPECT_FALSE(r.status.lagged());
}

TEST(executor, IssHighPass) {
  const Plan p = iss_plan(-1, 1.0);
  const CheckedRun c = run_checked(p, 0, 0, -60'000'000, "ISS highest pass");
  const ExecRun& r = c.r;
  const TrackReport& tr = c.tr;
  EXPECT_LE(tr.keyframe_worst, 1.0);
  EXPECT_FALSE(r.status.lagged());
}

TEST(executor, PlanThatAsksTooMuchLagsButNeverExceedsLimits) {
  // The high pass with a slow mount: 4 deg/s, 1 deg/s^2 (the azimuth needs ~10 deg/s).
  Plan p = iss_plan(-1, 1.0);
  p.limits(4.0, 1.0);
  const CheckedRun c = run_checked(p, 0, 0, -120'000'000,
                                   "ISS highest pass on a 4 deg/s, 1 deg/s^2 mount");
  const ExecRun& r = c.r;
  const Positions& pos = c.pos;
  EXPECT_TRUE(r.status.lagged());
  EXPECT_GT(r.status.axis[0].max_lag_usteps, 10.0);
  EXPECT_GT(r.status.axis[0].limited_ticks, 0u);
  EXPECT_GT(r.status.axis[0].first_lag_t_us, 0);
  // It catches up: the last keyframes are reached again.
  const Keyframe& last = p.kf.back();
  EXPECT_LE(std::fabs(static_cast<double>(pos.at(0, last.t_us)) - last.pos_usteps[0]), 1.0);
  EXPECT_LE(r.status.axis[0].max_abs_rate_usteps_s, vmax_usteps(p, 0) * (1 + 1e-12));
  EXPECT_LE(r.status.axis[0].max_abs_accel_usteps_s2, amax_usteps(p, 0) * (1 + 1e-12));
}

TEST(executor, PositionJumpIsFollowedAtTheLimits) {
  // A plan that jumps 2000 microsteps (112 deg) in 0.1 s, then holds (-300 usteps = -16.9 deg
  // on axis 1: inside its soft limits here; NeverCommandsBeyondSoftLimits has the other case).
  Plan p;
  p.header.mount.axis[1].min_deg = -30;
  p.kf.push_back(Keyframe{0, {0, 0}, {0, 0}});
  p.kf.push_back(Keyframe{1'000'000, {0, 0}, {0, 0}});
  p.kf.push_back(Keyframe{1'100'000, {2000, -300}, {0, 0}});
  p.kf.push_back(Keyframe{20'000'000, {2000, -300}, {0, 0}});
  const ExecRun r = run(p, 0, 0, -1'000'000);
  const LimitReport lim[2] = {check_limits(r.ev, 0, vmax_usteps(p, 0), amax_usteps(p, 0)),
                              check_limits(r.ev, 1, vmax_usteps(p, 1), amax_usteps(p, 1))};
  const Positions pos = positions(r.ev, 0, 0);
  const TrackReport tr = check_tracking(p, pos);
  print_run("jump of 2000 usteps in 0.1 s", r, tr, lim);
  EXPECT_TRUE(r.status.lagged());
  EXPECT_EQ(pos.at(0, 20'000'000), 2000);
  EXPECT_EQ(pos.at(1, 20'000'000), -300);
  // Minimum time for 2000 usteps at 533 usteps/s, 356 usteps/s^2: ~5.3 s; it arrives within 7 s
  // and does not overshoot by more than the hysteresis band.
  EXPECT_EQ(pos.at(0, 8'100'000), 2000);
  std::int64_t overshoot = 0;
  for (std::size_t i = 0; i < pos.pos[0].size(); ++i)
    overshoot = std::max(overshoot, pos.pos[0][i] - 2000);
  std::printf("[ exec ]   jump: overshoot %lld usteps, reversals %zu\n",
              static_cast<long long>(overshoot), lim[0].reversals);
  EXPECT_LE(overshoot, 1);
}

TEST(executor, PrePositioningIsATrapezoidAndArrivesMoving) {
  // Start 3000 usteps away, 30 s early; the first keyframe moves at 200 usteps/s.
  Plan p;
  for (int k = 0; k <= 20; ++k) {
    p.kf.push_back(Keyframe{k * 500'000, {1000.0 + 100.0 * k, 500}, {200.0f, 0.0f}});
  }
  const std::int32_t s0 = -2000, s1 = 1500;
  auto ex = Executor::create(p.view(), {s0, s1}, -30'000'000);
  ASSERT_TRUE(ex.has_value());
  const double vmax = ex->max_rate_usteps_s(0), amax = ex->max_accel_usteps_s2(0);
  // The reference: 0.8 vmax cruise, 0.8 amax ramps, at rest before the run-up, (p0, r0) at t0.
  double peak_rate = 0;
  for (std::int64_t t = -30'000'000; t < 0; t += 1000) {
    const AxisSample s = ex->reference(0, t);
    peak_rate = std::max(peak_rate, std::fabs(s.rate_usteps_s));
    EXPECT_LE(std::fabs(s.accel_usteps_s2), 0.8 * amax * (1 + 1e-12));
  }
  EXPECT_NEAR(peak_rate, 0.8 * vmax, 1e-6);
  const AxisSample at0 = ex->reference(0, 0);
  EXPECT_NEAR(at0.pos_usteps, 1000.0, 1e-9);
  EXPECT_NEAR(at0.rate_usteps_s, 200.0, 1e-9);
  const AxisSample before = ex->reference(0, -1);
  EXPECT_NEAR(before.pos_usteps, 1000.0, 0.01);
  EXPECT_NEAR(before.rate_usteps_s, 200.0, 0.01);
  const AxisSample wait = ex->reference(0, -1'000'000);  // run-up takes 200 / 285 = 0.7 s
  EXPECT_EQ(wait.rate_usteps_s, 0.0);
  EXPECT_NEAR(wait.pos_usteps, 1000.0 - 200.0 * 200.0 / (2 * 0.8 * amax), 1e-9);

  const CheckedRun c = run_checked(p, s0, s1, -30'000'000,
                                   "pre-positioning 3000 usteps + moving start");
  const ExecRun& r = c.r;
  const Positions& pos = c.pos;
  const TrackReport& tr = c.tr;
  EXPECT_LE(tr.keyframe_worst, 1.0);
  EXPECT_FALSE(r.status.lagged());
  EXPECT_FALSE(r.status.preposition_late);
  // The pre-positioning moves at <= 0.8 x max rate (plus the tracking's tiny correction).
  double pre_rate = 0;
  std::int64_t prev = INT64_MIN;
  for (const auto& e : r.ev) {
    if (e.axis != 0 || e.t_us >= -1'000'000) continue;
    if (prev != INT64_MIN) pre_rate = std::max(pre_rate, 1e6 / static_cast<double>(e.t_us - prev));
    prev = e.t_us;
  }
  EXPECT_LE(pre_rate, 0.8 * vmax * 1.01);
  EXPECT_GT(pre_rate, 0.8 * vmax * 0.99);
  // At rest before the run-up: position = run-up point.
  EXPECT_NEAR(static_cast<double>(pos.at(0, -1'000'000)), wait.pos_usteps, 1.0);
  EXPECT_EQ(pos.at(1, -1'000'000), 500);
}

TEST(executor, FineMicrosteppingManyStepsPerTick) {
  // 256 microsteps and a 3.5:1 gear: 358,400 usteps per turn, 29,867 usteps/s at 30 deg/s
  // (a step every 34 us, ~60 per 2 ms tick).
  Plan p;
  for (auto& a : p.header.mount.axis) {
    a.microsteps = 256;
    a.gear_ratio = 3.5;
  }
  const double per = p.header.mount.axis[0].deg_per_microstep();
  const double vmax = 30.0 / per, amax = 20.0 / per;
  const double w = 0.5 * amax / (0.8 * vmax), amp = 0.8 * vmax / w;
  for (int k = 0; k <= 40; ++k) {
    const double t = 0.25 * k;
    p.kf.push_back(Keyframe{static_cast<std::int64_t>(t * 1e6),
                            {static_cast<double>(std::llround(amp * std::sin(w * t))), 0},
                            {static_cast<float>(amp * w * std::cos(w * t)), 0.0f}});
  }
  const ExecRun r = run(p, 0, 0, -10'000'000);
  const Positions pos = positions(r.ev, 0, 0);
  const TrackReport tr = check_tracking(p, pos);
  const LimitReport lim[2] = {check_limits(r.ev, 0, vmax, amax), check_limits(r.ev, 1, vmax, amax)};
  print_run("256 microsteps, 3.5:1 gear", r, tr, lim);
  EXPECT_GT(r.ev.size(), 100000u);
  EXPECT_LE(tr.keyframe_worst, 1.0);
  EXPECT_LE(tr.between_worst, 1.0);
  EXPECT_FALSE(r.status.lagged());
}

TEST(executor, LateStartIsReported) {
  Plan p = sine_plan(0.5, 0.3, 500'000, 20.0);
  const ExecRun r = run(p, 3000, 0, -500'000);
  const LimitReport lim[2] = {check_limits(r.ev, 0, vmax_usteps(p, 0), amax_usteps(p, 0)),
                              check_limits(r.ev, 1, vmax_usteps(p, 1), amax_usteps(p, 1))};
  (void)lim;
  EXPECT_TRUE(r.status.preposition_late);
  EXPECT_TRUE(r.status.lagged());
  // And starting after the first keyframe joins the plan at the limits.
  const ExecRun mid = run(p, 0, 0, 5'000'000);
  const Positions pos = positions(mid.ev, 0, 0);
  const LimitReport lim2[2] = {check_limits(mid.ev, 0, vmax_usteps(p, 0), amax_usteps(p, 0)),
                               check_limits(mid.ev, 1, vmax_usteps(p, 1), amax_usteps(p, 1))};
  (void)lim2;
  const Keyframe& last = p.kf.back();
  EXPECT_LE(std::fabs(static_cast<double>(pos.at(0, last.t_us)) - last.pos_usteps[0]), 1.0);
}

TEST(executor, AtRestNoChatter) {
  // Positions held at half-integers of the commanded path would make a rounding quantiser
  // chatter; the hysteresis keeps the axes still.
  Plan p;
  p.kf.push_back(Keyframe{0, {10, 20}, {0, 0}});
  p.kf.push_back(Keyframe{30'000'000, {10, 20}, {0, 0}});
  const ExecRun r = run(p, 10, 20, -1'000'000);
  EXPECT_TRUE(r.ev.empty());
  // Sub-microstep positions (format v2): a plan that moves to a half-integer and holds there
  // gives exactly one step, never chatter.
  Plan hp;
  hp.kf.push_back(Keyframe{0, {10, 20}, {0, 0}});
  hp.kf.push_back(Keyframe{5'000'000, {10.5 + 1.0 / 256, 19.5 - 1.0 / 256}, {0, 0}});
  hp.kf.push_back(Keyframe{30'000'000, {10.5 + 1.0 / 256, 19.5 - 1.0 / 256}, {0, 0}});
  const ExecRun rh = run(hp, 10, 20, 0);
  EXPECT_EQ(rh.ev.size(), 2u);
  // A slow ramp of 0.5 ustep over 10 s then back: at most one step each way.
  Plan q;
  q.kf.push_back(Keyframe{0, {0, 0}, {0, 0}});
  q.kf.push_back(Keyframe{10'000'000, {1, 0}, {0, 0}});
  q.kf.push_back(Keyframe{20'000'000, {0, 0}, {0, 0}});
  const ExecRun rq = run(q, 0, 0, 0);
  EXPECT_EQ(rq.ev.size(), 2u);
}

TEST(executor, DeterministicAndSameThroughEveryApi) {
  const Plan p = sine_plan(0.6, 0.4, 400'000, 15.0);
  const ExecRun a = run(p, 100, 200, -5'000'000, {}, 50'000);
  const ExecRun b = run(p, 100, 200, -5'000'000, {}, 1'234'567);
  ASSERT_EQ(a.ev.size(), b.ev.size());
  for (std::size_t i = 0; i < a.ev.size(); ++i) {
    ASSERT_EQ(a.ev[i].t_us, b.ev[i].t_us) << i;
    ASSERT_EQ(a.ev[i].axis, b.ev[i].axis);
    ASSERT_EQ(a.ev[i].dir, b.ev[i].dir);
  }
  auto ex = Executor::create(p.view(), {100, 200}, -5'000'000);
  ASSERT_TRUE(ex.has_value());
  std::vector<StepEvent> c;
  ex->for_each_until(INT64_MAX, [&c](const StepEvent& e) { c.push_back(e); });
  EXPECT_TRUE(ex->done());
  ASSERT_EQ(c.size(), a.ev.size());
  for (std::size_t i = 0; i < c.size(); ++i) ASSERT_EQ(c[i].t_us, a.ev[i].t_us);
  EXPECT_EQ(ex->status().axis[0].position_usteps,
            100 + std::count_if(c.begin(), c.end(), [](const StepEvent& e) {
              return e.axis == 0 && e.dir > 0;
            }) - std::count_if(c.begin(), c.end(), [](const StepEvent& e) {
              return e.axis == 0 && e.dir < 0;
            }));
}

TEST(executor, TimeBiasShiftsTheEvents) {
  Plan p = sine_plan(0.5, 0.3, 500'000, 10.0);
  const ExecRun a = run(p, 0, 800, -10'000'000);
  p.header.time_bias_s = 0.25;  // the plan runs 250 ms earlier on the caller's clock
  const ExecRun b = run(p, 0, 800, -10'250'000);
  EXPECT_FALSE(a.status.lagged());
  EXPECT_FALSE(b.status.lagged());
  ASSERT_EQ(a.ev.size(), b.ev.size());
  const Positions pa = positions(a.ev, 0, 800), pb = positions(b.ev, 0, 800);
  const TrackReport tb = check_tracking(p, pb, 250'000);
  EXPECT_LE(tb.keyframe_worst, 1.0);
  for (std::int64_t t = 0; t < 10'000'000; t += 100'000) {
    EXPECT_LE(std::abs(pb.at(0, t - 250'000) - pa.at(0, t)), 1) << t;
  }
}

TEST(executor, RefusesBadInput) {
  Plan p;
  EXPECT_EQ(Executor::create(p.view(), {0, 0}, 0).error().code, ExecutorErrorCode::kNoKeyframes);
  p.kf.push_back(Keyframe{0, {0, 0}, {0, 0}});
  p.kf.push_back(Keyframe{0, {0, 0}, {0, 0}});
  const auto e = Executor::create(p.view(), {0, 0}, 0);
  EXPECT_EQ(e.error().code, ExecutorErrorCode::kNonMonotonicKeyframes);
  EXPECT_EQ(e.error().index, 1u);
  p.kf[1].t_us = 10;
  ExecutorConfig c;
  c.tick_us = 10;
  EXPECT_EQ(Executor::create(p.view(), {0, 0}, 0, c).error().code, ExecutorErrorCode::kBadConfig);
  c = ExecutorConfig{};
  c.hysteresis_usteps = 0;
  EXPECT_EQ(Executor::create(p.view(), {0, 0}, 0, c).error().code, ExecutorErrorCode::kBadConfig);
  p.header.mount.axis[1].max_accel_deg_s2 = NAN;
  const auto l = Executor::create(p.view(), {0, 0}, 0);
  EXPECT_EQ(l.error().code, ExecutorErrorCode::kBadLimits);
  EXPECT_EQ(l.error().axis, 1);
  EXPECT_NE(std::strlen(to_string(l.error().code)), 0u);
  EXPECT_EQ(motor_direction(p.header.mount.axis[0], -1), -1);
  // reset() in place: an error leaves the executor done, a good plan restarts it.
  Plan good = sine_plan(0.5, 0.3, 500'000, 5.0);
  auto ex = Executor::create(good.view(), {0, 800}, -5'000'000);
  ASSERT_TRUE(ex.has_value());
  EXPECT_FALSE(ex->done());
  EXPECT_FALSE(ex->reset(p.view(), {0, 0}, 0).has_value());
  EXPECT_TRUE(ex->done());
  const auto none = ex->next(INT64_MAX);
  ASSERT_FALSE(none);
  EXPECT_EQ(none.error(), NoStep::kDone);
  ASSERT_TRUE(ex->reset(good.view(), {0, 800}, -5'000'000).has_value());
  std::size_t n = 0;
  while (ex->next(INT64_MAX)) ++n;
  const ExecRun ref = run(good, 0, 800, -5'000'000);
  EXPECT_EQ(n, ref.ev.size());
}

// The configuration's and the limits' bounds: closed where they say <=, NaN and infinities out.
TEST(executor, ConfigAndLimitBounds) {
  const Plan good = sine_plan(0.5, 0.3, 500'000, 5.0);
  struct Case {
    const char* what;
    double value;
    bool accepted;
  };
  // Each case sets one field of a default config or of the plan (the rest stay good).
  const auto run_case = [&good](const std::string& field, double v) {
    ExecutorConfig c;
    Plan p = good;
    if (field == "hysteresis") c.hysteresis_usteps = v;
    if (field == "preposition_rate") c.preposition_rate = v;
    if (field == "lag_threshold") c.lag_threshold_usteps = v;
    if (field == "settle_us") c.settle_us = static_cast<std::int64_t>(v);
    if (field == "time_bias") p.header.time_bias_s = v;
    if (field == "max_rate") p.header.mount.axis[0].max_rate_deg_s = v;
    return Executor::create(p.view(), {0, 800}, -5'000'000, c).has_value();
  };
  const Case cases[] = {
      {"hysteresis", 0.5, true},        {"hysteresis", std::nextafter(0.5, 1.0), false},
      {"hysteresis", NAN, false},       {"preposition_rate", 1.0, true},
      {"preposition_rate", 0.0, false}, {"preposition_rate", NAN, false},
      {"lag_threshold", 0.0, true},     {"lag_threshold", NAN, false},
      {"settle_us", -1.0, false},       {"time_bias", 86400.0, true},
      {"time_bias", -86400.0, true},    {"time_bias", std::nextafter(86400.0, 1e6), false},
      {"time_bias", NAN, false},        {"max_rate", 0.0, false},
      {"max_rate", INFINITY, false},    {"max_rate", NAN, false},
  };
  EXPECT_TRUE(Executor::create(good.view(), {0, 800}, -5'000'000).has_value());
  for (const Case& k : cases) {
    EXPECT_EQ(run_case(k.what, k.value), k.accepted) << k.what << " = " << k.value;
  }
}

TEST(executor, NeverCommandsBeyondSoftLimits) {
  // A ramp that runs past the soft limits of both axes: axis 0 down to -10 deg (limit -5),
  // axis 1 up to 20 deg (limit 10).
  Plan p;
  const auto us = [](double deg) { return static_cast<double>(std::lround(deg / kPer)); };
  for (int k = 0; k <= 10; ++k) {
    p.kf.push_back(Keyframe{k * 1'000'000LL,
                            {us(-1.0 * k), us(2.0 * k)},
                            {static_cast<float>(-1.0 / kPer), static_cast<float>(2.0 / kPer)}});
  }
  p.kf.front().rate_usteps_s[0] = p.kf.front().rate_usteps_s[1] = 0;
  p.kf.back().rate_usteps_s[0] = p.kf.back().rate_usteps_s[1] = 0;
  const ExecRun wide = run(p, 0, 0, -2'000'000);
  EXPECT_EQ(wide.status.axis[0].soft_limit_ticks, 0u);
  EXPECT_EQ(wide.status.axis[1].soft_limit_ticks, 0u);
  EXPECT_LE(wide.status.axis[0].min_position_usteps, us(-10) + 1);
  EXPECT_GE(wide.status.axis[1].max_position_usteps, us(20) - 1);

  p.header.mount.axis[0].min_deg = -5;
  p.header.mount.axis[0].max_deg = 5;
  p.header.mount.axis[1].min_deg = 0;
  p.header.mount.axis[1].max_deg = 10;
  auto ex = Executor::create(p.view(), {0, 0}, -2'000'000);
  ASSERT_TRUE(ex.has_value());
  EXPECT_EQ(ex->soft_min_usteps(0), -88.0);  // ceil(-5 / 0.05625 = -88.9)
  EXPECT_EQ(ex->soft_max_usteps(1), 177.0);  // floor(10 / 0.05625 = 177.8)
  const ExecRun r = run(p, 0, 0, -2'000'000);
  // The step count, rebuilt from the events, never leaves the limits.
  std::int64_t pos[2] = {0, 0}, lo[2] = {0, 0}, hi[2] = {0, 0};
  for (const StepEvent& e : r.ev) {
    pos[e.axis] += e.dir;
    lo[e.axis] = std::min(lo[e.axis], pos[e.axis]);
    hi[e.axis] = std::max(hi[e.axis], pos[e.axis]);
  }
  std::printf(
      "soft limits: axis 0 reaches %lld (limit -88), axis 1 %lld (limit 177); clipped ticks %u / "
      "%u\n",
      static_cast<long long>(lo[0]), static_cast<long long>(hi[1]),
      r.status.axis[0].soft_limit_ticks, r.status.axis[1].soft_limit_ticks);
  EXPECT_GE(lo[0], -88);
  EXPECT_LE(hi[1], 177);
  EXPECT_GE(lo[1], 0);
  EXPECT_EQ(lo[0], r.status.axis[0].min_position_usteps);
  EXPECT_EQ(hi[1], r.status.axis[1].max_position_usteps);
  EXPECT_LE(lo[0], -87);  // it does go up to the limit
  EXPECT_GE(hi[1], 176);
  EXPECT_GT(r.status.axis[0].soft_limit_ticks, 0u);
  EXPECT_GT(r.status.axis[1].soft_limit_ticks, 0u);
  EXPECT_TRUE(r.status.lagged());
  // Braking at the limit still respects the rate and acceleration limits.
  check_limits(r.ev, 0, 30.0 / kPer, 20.0 / kPer);
  check_limits(r.ev, 1, 30.0 / kPer, 20.0 / kPer);
  // A start outside the limits is refused.
  const auto out = Executor::create(p.view(), {0, -1}, 0);
  ASSERT_FALSE(out.has_value());
  EXPECT_EQ(out.error().code, ExecutorErrorCode::kStartOutsideLimits);
  EXPECT_EQ(out.error().axis, 1);
}

// next() without an event says why: nothing before the horizon yet, or the plan is done.
TEST(executor, NextSaysHorizonOrDone) {
  const Plan p = sine_plan(0.5, 0.3, 500'000, 5.0);
  auto ex = Executor::create(p.view(), {0, 800}, -5'000'000);
  ASSERT_TRUE(ex.has_value());
  const auto early = ex->next(-5'000'000);
  ASSERT_FALSE(early);
  EXPECT_EQ(early.error(), NoStep::kHorizon);
  std::size_t n = 0;
  std::int64_t last_t = INT64_MIN;
  while (const auto ev = ex->next(INT64_MAX)) {
    EXPECT_GE(ev->t_us, last_t);
    last_t = ev->t_us;
    ++n;
  }
  EXPECT_GT(n, 0u);
  EXPECT_TRUE(ex->done());
  const auto after = ex->next(INT64_MAX);
  ASSERT_FALSE(after);
  EXPECT_EQ(after.error(), NoStep::kDone);
  EXPECT_STRNE(to_string(NoStep::kHorizon), to_string(NoStep::kDone));
}

TEST(executor, CostPerStepAndTick) {
  // Host timing of a whole high pass; the Cortex-M3 estimate is in docs/formats.md section 3.
  const Plan p = iss_plan(-1, 1.0);
  const ExecRun r = run(p, 0, 0, -60'000'000);
  const double ticks = 2.0 * static_cast<double>(r.end_us + 60'000'000) / 2000.0;
  std::printf(
      "[ exec ] cost: %zu events, %.0f axis-ticks, %.0f ns per event including ticks "
      "(this host)\n",
      r.ev.size(), ticks, r.ns_per_event);
  EXPECT_GT(r.ev.size(), 1000u);
}

}  // namespace
