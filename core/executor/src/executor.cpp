// Plan executor: reference trajectory, tracking controller, step timing. See executor.hpp.
#include "lazo/executor/executor.hpp"

#include <cmath>

#include "lazo/base/range.hpp"
#include "lazo/base/text.hpp"
#include "lazo/mount/mount.hpp"

namespace lazo {

namespace {

constexpr double kUsPerS = 1e6;
constexpr double kSPerUs = 1e-6;
constexpr std::int64_t kMinTickUs = 100;
constexpr std::int64_t kMaxTickUs = 100000;
constexpr double kMaxStepRate = 1e6;  // one step per microsecond at most
// Fraction of max accel the catch-up braking curve assumes available (the rest is margin for
// the reference's own acceleration).
constexpr double kBrakeFraction = 0.5;

double sign(double v) { return v > 0.0 ? 1.0 : (v < 0.0 ? -1.0 : 0.0); }
double clamp(double v, double lo, double hi) { return v < lo ? lo : (v > hi ? hi : v); }

// 0 < f <= 1.
bool in_unit(double f) { return positive(f) && f <= 1.0; }

bool config_ok(const ExecutorConfig& config, const PlanHeader& header) {
  return config.tick_us >= kMinTickUs && config.tick_us <= kMaxTickUs &&
         in_unit(config.preposition_rate) && in_unit(config.preposition_accel) &&
         config.hysteresis_usteps > 0.0 && config.hysteresis_usteps <= 0.5 &&
         config.lag_threshold_usteps >= 0.0 && config.settle_us >= 0 &&
         within(header.time_bias_s, -86400.0, 86400.0);
}

bool axis_limits_ok(const AxisConfig& cfg) {
  const double per = cfg.deg_per_microstep();
  return positive(per) && positive(cfg.max_rate_deg_s) && positive(cfg.max_accel_deg_s2) &&
         cfg.max_rate_deg_s / per <= kMaxStepRate;
}

// The soft limits bound the axis (the load). With backlash b the load stays within b/2 of the
// motor and reaches its extreme only when dragged, so a motor inside the limits widened by b/2
// keeps the load inside them (docs/mounts.md). Whole microsteps; kStartOutsideLimits when they
// are not finite, empty, or the start position is outside.
struct MotorLimits {
  double lo;
  double hi;
};
Result<MotorLimits, ExecutorErrorCode> motor_limits(const AxisConfig& cfg,
                                                    std::int32_t start_usteps) {
  const double lo = usteps_from_deg(cfg, cfg.min_deg), hi = usteps_from_deg(cfg, cfg.max_deg);
  const double half_play = std::isfinite(cfg.backlash_deg) && cfg.backlash_deg > 0
                               ? 0.5 * usteps_from_deg(cfg, cfg.backlash_deg)
                               : 0.0;
  const double hp = half_play < 0 ? -half_play : half_play;
  const MotorLimits m{std::ceil((lo < hi ? lo : hi) - hp - 1e-9),
                      std::floor((lo < hi ? hi : lo) + hp + 1e-9)};
  const auto s0 = static_cast<double>(start_usteps);
  if (!std::isfinite(lo) || !std::isfinite(hi) || !(m.lo < m.hi) || s0 < m.lo || s0 > m.hi)
    return fail(ExecutorErrorCode::kStartOutsideLimits);
  return m;
}

// The direction (+1 / -1) an axis first moves in a plan: the first non-zero keyframe rate or
// position change (+1 if it never moves).
double first_motion(const Keyframe* kf, std::size_t n, int axis) {
  const double p0 = kf[0].pos_usteps[axis];
  for (std::size_t k = 0; k < n; ++k) {
    if (kf[k].rate_usteps_s[axis] != 0.0f) return kf[k].rate_usteps_s[axis] > 0.0f ? 1.0 : -1.0;
    if (kf[k].pos_usteps[axis] != p0) return kf[k].pos_usteps[axis] > p0 ? 1.0 : -1.0;
  }
  return 1.0;
}
// The same over a stream (a copy of its reader, from keyframe 0).
double first_motion(KeyframeReader keys, int axis) {
  keys.rewind();
  auto k = keys.next();
  if (!k) return 1.0;
  const double p0 = k->pos_usteps[axis];
  do {
    if (k->rate_usteps_s[axis] != 0.0f) return k->rate_usteps_s[axis] > 0.0f ? 1.0 : -1.0;
    if (k->pos_usteps[axis] != p0) return k->pos_usteps[axis] > p0 ? 1.0 : -1.0;
    k = keys.next();
  } while (k);
  return 1.0;
}

// create() over either plan form: a fresh executor set up in place by reset().
template <class Plan>
Result<Executor, ExecutorError> create_by_reset(const Plan& plan,
                                                const std::int32_t (&start_usteps)[2],
                                                std::int64_t start_t_us,
                                                const ExecutorConfig& config) {
  Executor ex;
  auto r = ex.reset(plan, start_usteps, start_t_us, config);
  if (!r) return fail(r.error());
  return ex;
}

}  // namespace

const char* to_string(ExecutorErrorCode c) {
  switch (c) {
    case ExecutorErrorCode::kNoKeyframes: return "plan has no keyframe";
    case ExecutorErrorCode::kNonMonotonicKeyframes: return "keyframe times not strictly increasing";
    case ExecutorErrorCode::kBadLimits: return "axis max rate / acceleration / microstep unusable";
    case ExecutorErrorCode::kBadConfig: return "executor configuration out of range";
    case ExecutorErrorCode::kStartOutsideLimits:
      return "start position outside the axis's soft limits";
  }
  return "unknown executor error";
}

const char* to_string(NoStep c) {
  switch (c) {
    case NoStep::kHorizon: return "no event before the horizon";
    case NoStep::kDone: return "the plan is done";
  }
  return "unknown executor stop";
}

std::size_t describe(const ExecutorError& e, char* out, std::size_t cap) {
  TextWriter w(out, cap);
  w.put(to_string(e.code));
  switch (e.code) {
    case ExecutorErrorCode::kNonMonotonicKeyframes: w.put(": keyframe ").put_uint(e.index); break;
    case ExecutorErrorCode::kBadLimits:
    case ExecutorErrorCode::kStartOutsideLimits: w.put(": axis ").put_uint(e.axis); break;
    case ExecutorErrorCode::kNoKeyframes:
    case ExecutorErrorCode::kBadConfig: break;
  }
  return w.size();
}

Result<Executor, ExecutorError> Executor::create(const PlanView& plan,
                                                 const std::int32_t (&start_usteps)[2],
                                                 std::int64_t start_t_us,
                                                 const ExecutorConfig& config) {
  return create_by_reset(plan, start_usteps, start_t_us, config);
}

Result<Executor, ExecutorError> Executor::create(const PlanStream& plan,
                                                 const std::int32_t (&start_usteps)[2],
                                                 std::int64_t start_t_us,
                                                 const ExecutorConfig& config) {
  return create_by_reset(plan, start_usteps, start_t_us, config);
}

Result<void, ExecutorError> Executor::reset(const PlanView& plan,
                                            const std::int32_t (&start_usteps)[2],
                                            std::int64_t start_t_us, const ExecutorConfig& config) {
  *this = Executor{};
  ax_[0].finished = ax_[1].finished = true;  // until set up
  if (plan.keyframes == nullptr || plan.keyframe_count == 0) {
    return fail(ExecutorError{ExecutorErrorCode::kNoKeyframes});
  }
  for (std::size_t k = 1; k < plan.keyframe_count; ++k) {
    if (plan.keyframes[k].t_us <= plan.keyframes[k - 1].t_us) {
      ExecutorError e{ExecutorErrorCode::kNonMonotonicKeyframes};
      e.index = k;
      return fail(e);
    }
  }
  kf_ = plan.keyframes;
  kf_n_ = plan.keyframe_count;
  return setup(plan.header, plan.keyframes[0], plan.keyframes[plan.keyframe_count - 1], nullptr,
               start_usteps, start_t_us, config);
}

Result<void, ExecutorError> Executor::reset(const PlanStream& plan,
                                            const std::int32_t (&start_usteps)[2],
                                            std::int64_t start_t_us, const ExecutorConfig& config) {
  *this = Executor{};
  ax_[0].finished = ax_[1].finished = true;  // until set up
  if (plan.keyframe_count == 0) return fail(ExecutorError{ExecutorErrorCode::kNoKeyframes});
  // open_plan() has checked that the times increase.
  streamed_ = true;
  return setup(plan.header, plan.first, plan.last, &plan, start_usteps, start_t_us, config);
}

Result<void, ExecutorError> Executor::setup(const PlanHeader& header, const Keyframe& first,
                                            const Keyframe& last, const PlanStream* stream,
                                            const std::int32_t (&start_usteps)[2],
                                            std::int64_t start_t_us, const ExecutorConfig& config) {
  if (!config_ok(config, header)) return fail(ExecutorError{ExecutorErrorCode::kBadConfig});

  Executor& ex = *this;
  ex.cfg_ = config;
  ex.bias_us_ = static_cast<std::int64_t>(std::llround(header.time_bias_s * kUsPerS));
  ex.tick_s_ = static_cast<double>(config.tick_us) * kSPerUs;
  // Velocity loop time constant Tv = 2 ticks; position gain k = 1 / (4 Tv): critically damped
  // in continuous time, two real poles (0.82, 0.65 per tick) in discrete time.
  ex.inv_tv_ = 1.0 / (2.0 * ex.tick_s_);
  ex.gain_k_ = 1.0 / (8.0 * ex.tick_s_);
  ex.hyst_ = config.hysteresis_usteps;

  const std::int64_t t_start_plan = start_t_us + ex.bias_us_;

  for (int i = 0; i < 2; ++i) {
    if (!axis_limits_ok(header.mount.axis[i])) {
      ExecutorError e{ExecutorErrorCode::kBadLimits};
      e.axis = static_cast<std::uint8_t>(i);
      return fail(e);
    }
  }

  for (int i = 0; i < 2; ++i) {
    const auto lim = motor_limits(header.mount.axis[i], start_usteps[i]);
    if (!lim) {
      ExecutorError e{lim.error()};
      e.axis = static_cast<std::uint8_t>(i);
      return fail(e);
    }
    ex.ax_[i].lim_lo = lim->lo;
    ex.ax_[i].lim_hi = lim->hi;
  }

  for (int i = 0; i < 2; ++i) {
    const AxisConfig& cfg = header.mount.axis[i];
    Axis& ax = ex.ax_[i];
    const double per = cfg.deg_per_microstep();
    // The rate limit as a whole number m of microseconds per step, and the controller's speed
    // limit 1e6 / m <= max rate: exact crossings at least m us apart stay >= m apart after
    // rounding up to whole microseconds, so the interval guard does not fire at full speed
    // (where it would otherwise make the steps fall behind, a fraction of a us per step).
    ax.min_interval_us = static_cast<std::int64_t>(std::ceil(kUsPerS * per / cfg.max_rate_deg_s));
    if (ax.min_interval_us < 1) ax.min_interval_us = 1;
    ax.vmax = kUsPerS / static_cast<double>(ax.min_interval_us);
    ax.amax = cfg.max_accel_deg_s2 / per;
    ax.brake_a = kBrakeFraction * ax.amax;

    // Run-up: at rest at x_runup until t_run, then constant acceleration to (p0, r0) at t0.
    const double p0 = static_cast<double>(first.pos_usteps[i]);
    const double r0 = static_cast<double>(first.rate_usteps_s[i]);
    const double a_pp = config.preposition_accel * ax.amax;
    const double run_s = std::fabs(r0) / a_pp;
    ax.run_a = sign(r0) * a_pp;
    ax.x_runup = p0 - 0.5 * ax.run_a * run_s * run_s;
    ax.t_run = static_cast<double>(first.t_us) - run_s * kUsPerS;

    // Trapezoid(s) from the start position to the run-up point. With backlash, the last leg
    // must arrive moving in the plan's first direction over more than the play.
    ax.t_pp0 = t_start_plan;
    ax.x_start = static_cast<double>(start_usteps[i]);
    const double v_pp = config.preposition_rate * ax.vmax;
    const double play = cfg.backlash_deg / per;
    double via = ax.x_start;
    if (play > 0.0) {
      const double dir0 = stream != nullptr ? first_motion(stream->keys, i)
                                            : first_motion(kf_, kf_n_, i);
      const double need = play + 1.0;
      if (dir0 * (ax.x_runup - ax.x_start) < need) via = ax.x_runup - dir0 * need;
      via = clamp(via, ax.lim_lo, ax.lim_hi);  // at a soft limit the approach is shorter
    }
    ax.leg[0] = make_leg(ax.x_start, via, v_pp, a_pp);
    ax.leg[1] = make_leg(via, ax.x_runup, v_pp, a_pp);
    ax.pp_total = ax.leg[0].total + ax.leg[1].total;
    const double pp_end = static_cast<double>(ax.t_pp0) + ax.pp_total * kUsPerS;
    if (t_start_plan < first.t_us && pp_end > ax.t_run) {
      ex.status_.preposition_late = true;
      ax.t_run = pp_end;  // the run-up starts late (and is cut at t0: the controller catches up)
    }

    // The plan and the stop after it.
    ax.cursor = stream != nullptr ? HermiteCursor(*stream, i) : HermiteCursor(kf_, kf_n_, i);
    ax.t_first = first.t_us;
    ax.t_last = last.t_us;
    ax.p_last = static_cast<double>(last.pos_usteps[i]);
    ax.r_last = static_cast<double>(last.rate_usteps_s[i]);
    ax.stop_a = -sign(ax.r_last) * a_pp;
    ax.stop_s = std::fabs(ax.r_last) / a_pp;
    ax.t_final = last.t_us - ex.bias_us_ +
                 static_cast<std::int64_t>(std::ceil(ax.stop_s * kUsPerS)) + config.settle_us;

    // Controller and stepping state.
    ax.tick_t = start_t_us;
    ax.x0 = ax.x_start;
    ax.v0 = 0.0;
    ax.count = start_usteps[i];
    ex.status_.axis[i].position_usteps = ax.count;
    ex.status_.axis[i].min_position_usteps = ax.count;
    ex.status_.axis[i].max_position_usteps = ax.count;
    ax.ref0 = ex.reference_cursor(ax, ax.tick_t + ex.bias_us_);
    ax.finished = ax.tick_t >= ax.t_final;
  }
  for (int i = 0; i < 2; ++i) {
    if (!ex.ax_[i].finished) ex.begin_tick(i);
  }
  return {};
}

// ---- Reference trajectory -------------------------------------------------------------------

namespace {
template <class Leg>
AxisSample trapezoid(const Leg& p, double tau) {
  if (tau <= 0.0) return AxisSample{p.x_from, 0.0, 0.0};
  if (tau < p.ta) {
    return AxisSample{p.x_from + p.dir * 0.5 * p.a * tau * tau, p.dir * p.a * tau, p.dir * p.a};
  }
  if (tau < p.ta + p.tc) {
    return AxisSample{p.x_from + p.dir * (0.5 * p.peak * p.ta + p.peak * (tau - p.ta)),
                      p.dir * p.peak, 0.0};
  }
  if (tau < p.total) {
    const double rem = p.total - tau;
    return AxisSample{p.x_to - p.dir * 0.5 * p.a * rem * rem, p.dir * p.a * rem, -p.dir * p.a};
  }
  return AxisSample{p.x_to, 0.0, 0.0};
}

// The piecewise reference of one axis at plan time t; `hermite` evaluates the plan segment
// (a cursor when ticking, a binary search for the const query).
template <class A, class H>
AxisSample piecewise_reference(const A& ax, std::int64_t t_plan_us, H&& hermite) {
  if (t_plan_us >= ax.t_first) {
    if (t_plan_us <= ax.t_last) return hermite(t_plan_us);
    const double tau = static_cast<double>(t_plan_us - ax.t_last) * kSPerUs;
    if (tau < ax.stop_s) {
      return AxisSample{ax.p_last + tau * (ax.r_last + 0.5 * ax.stop_a * tau),
                        ax.r_last + ax.stop_a * tau, ax.stop_a};
    }
    return AxisSample{ax.p_last + 0.5 * ax.r_last * ax.stop_s, 0.0, 0.0};
  }
  if (static_cast<double>(t_plan_us) >= ax.t_run) {
    const double tr = (static_cast<double>(t_plan_us) - ax.t_run) * kSPerUs;
    return AxisSample{ax.x_runup + 0.5 * ax.run_a * tr * tr, ax.run_a * tr, ax.run_a};
  }
  const double tau = static_cast<double>(t_plan_us - ax.t_pp0) * kSPerUs;
  if (tau < ax.leg[0].total) return trapezoid(ax.leg[0], tau);
  return trapezoid(ax.leg[1], tau - ax.leg[0].total);
}
}  // namespace

Executor::PreLeg Executor::make_leg(double x_from, double x_to, double v_peak, double accel) {
  PreLeg l;
  l.x_from = x_from;
  l.x_to = x_to;
  const double dist = x_to - x_from;
  const double d = std::fabs(dist);
  l.dir = sign(dist);
  l.a = accel;
  if (d * accel >= v_peak * v_peak) {
    l.peak = v_peak;
    l.ta = v_peak / accel;
    l.tc = (d - v_peak * v_peak / accel) / v_peak;
  } else {
    l.peak = std::sqrt(d * accel);
    l.ta = l.peak / accel;
    l.tc = 0.0;
  }
  l.total = 2.0 * l.ta + l.tc;
  return l;
}

AxisSample Executor::reference_cursor(Axis& ax, std::int64_t t_plan_us) {
  return piecewise_reference(ax, t_plan_us, [&ax](std::int64_t t) { return ax.cursor.at(t); });
}

AxisSample Executor::reference(int axis, std::int64_t t_us) const {
  if (streamed_) {
    HermiteCursor c = ax_[axis].cursor;  // a copy: rewinds its own reader when t is earlier
    return piecewise_reference(ax_[axis], t_us + bias_us_,
                               [&c](std::int64_t t) { return c.at(t); });
  }
  const Keyframe* kf = kf_;
  const std::size_t n = kf_n_;
  return piecewise_reference(ax_[axis], t_us + bias_us_, [kf, n, axis](std::int64_t t) {
    return interpolate_axis(kf, n, axis, t);
  });
}

// ---- Controller: one constant acceleration per tick ------------------------------------------

// Whether acceleration a for this tick keeps the axis inside its soft limits -- during the tick
// and, braking at max acceleration from its end, until it stops: 0 yes, +1 it would pass the
// upper limit, -1 the lower. Monotone in a (a larger a reaches further up and less far down),
// so the feasible accelerations are an interval.
int Executor::limit_side(const Axis& ax, double a) const {
  const double ts = tick_s_;
  const double v1 = ax.v0 + a * ts;
  const double x1 = ax.x0 + ts * (ax.v0 + 0.5 * a * ts);
  double top = ax.x0 > x1 ? ax.x0 : x1;
  double bottom = ax.x0 < x1 ? ax.x0 : x1;
  if (((ax.v0 > 0.0 && v1 < 0.0) || (ax.v0 < 0.0 && v1 > 0.0)) && a != 0.0) {
    const double xv = ax.x0 - 0.5 * ax.v0 * ax.v0 / a;  // the turning point inside the tick
    top = xv > top ? xv : top;
    bottom = xv < bottom ? xv : bottom;
  }
  const double stop = 0.5 * v1 * v1 / ax.amax;
  if (v1 > 0.0) top = x1 + stop > top ? x1 + stop : top;
  if (v1 < 0.0) bottom = x1 - stop < bottom ? x1 - stop : bottom;
  constexpr double kEps = 1e-9;
  if (top > ax.lim_hi + kEps) return 1;
  if (bottom < ax.lim_lo - kEps) return -1;
  return 0;
}

void Executor::begin_tick(int i) {
  Axis& ax = ax_[i];
  const double ts = tick_s_;
  const std::int64_t t_plan = ax.tick_t + bias_us_;
  ax.ref1 = reference_cursor(ax, t_plan + cfg_.tick_us);

  const double e = ax.x0 - ax.ref0.pos_usteps;
  const double ev = ax.v0 - ax.ref0.rate_usteps_s;
  const double a_ff = (ax.ref1.rate_usteps_s - ax.ref0.rate_usteps_s) / ts;
  // Wanted error rate: -k e near zero, the braking curve -sgn(e) sqrt(2 B (|e| - e_lin / 2))
  // beyond e_lin = B / k^2 (value and slope continuous there).
  const double k = gain_k_;
  const double e_lin = ax.brake_a / (k * k);
  const double ae = std::fabs(e);
  const double target = ae <= e_lin ? -k * e
                                    : -sign(e) * std::sqrt(2.0 * ax.brake_a * (ae - 0.5 * e_lin));
  const double a_want = a_ff + (target - ev) * inv_tv_;
  double a = clamp(a_want, -ax.amax, ax.amax);
  double v1 = ax.v0 + a * ts;
  if (v1 > ax.vmax || v1 < -ax.vmax) {
    v1 = clamp(v1, -ax.vmax, ax.vmax);
    a = (v1 - ax.v0) / ts;
  }
  if (const int side = limit_side(ax, a); side != 0) {
    // The nearest feasible acceleration, by bisection towards full braking away from that
    // limit (feasible by the invariant: the axis can always stop inside).
    double good = side > 0 ? clamp((-ax.vmax - ax.v0) / ts, -ax.amax, ax.amax)
                           : clamp((ax.vmax - ax.v0) / ts, -ax.amax, ax.amax);
    double bad = a;
    if (limit_side(ax, good) == 0) {
      for (int it = 0; it < 40; ++it) {
        const double mid = 0.5 * (good + bad);
        if (limit_side(ax, mid) == 0) good = mid;
        else bad = mid;
      }
    }
    a = good;
    v1 = ax.v0 + a * ts;
    ++status_.axis[i].soft_limit_ticks;
  }
  ax.a = a;
  ax.tau = 0.0;
  ax.x_tau = ax.x0;
  ax.x_end = ax.x0 + ts * (ax.v0 + 0.5 * a * ts);
  ax.v_end = v1;
  ax.t_vertex = ts;
  ax.x_vertex = ax.x_end;
  if ((ax.v0 > 0.0 && v1 < 0.0) || (ax.v0 < 0.0 && v1 > 0.0)) {  // reverses inside the tick
    ax.t_vertex = -ax.v0 / a;
    ax.x_vertex = ax.x0 + ax.t_vertex * (ax.v0 + 0.5 * a * ax.t_vertex);
  }

  AxisExecStatus& st = status_.axis[i];
  if (std::fabs(v1) > st.max_abs_rate_usteps_s) st.max_abs_rate_usteps_s = std::fabs(v1);
  if (std::fabs(a) > st.max_abs_accel_usteps_s2) st.max_abs_accel_usteps_s2 = std::fabs(a);
  if (t_plan >= ax.t_first && t_plan <= ax.t_last) {
    if (ae > st.max_lag_usteps) {
      st.max_lag_usteps = ae;
      st.max_lag_t_us = ax.tick_t;
    }
    if (ae > cfg_.lag_threshold_usteps) {
      if (st.lag_ticks == 0) st.first_lag_t_us = ax.tick_t;
      ++st.lag_ticks;
    }
    if (a != a_want) ++st.limited_ticks;
  }
}

// ---- Steps: crossings of the thresholds by x(tau) = x0 + v0 tau + a tau^2 / 2 ------------------

namespace {
struct Quadratic {
  double x0, v0, a;
  [[nodiscard]] double at(double tau) const { return x0 + tau * (v0 + 0.5 * a * tau); }
};

// The root of q(tau) = level in [lo, hi], where q is monotone and flo = q(lo) - level and
// fhi = q(hi) - level have opposite signs (or fhi is 0). Secant start, then Newton with a
// bisection safeguard. Within a 2 ms tick q is nearly linear unless the axis is slow: one
// Newton step (~8 flops, one division) after the secant settles it; a slow axis, whose steps
// are rare, takes 2..4.
double crossing(const Quadratic& q, double level, double lo, double flo, double hi, double fhi) {
  if (fhi == 0.0) return hi;
  if (flo == 0.0) return lo;
  double tau = lo + (hi - lo) * (flo / (flo - fhi));
  for (int it = 0; it < 16; ++it) {
    const double f = q.at(tau) - level;
    if (f == 0.0) return tau;
    if ((f < 0.0) == (flo < 0.0)) {
      lo = tau;
      flo = f;
    } else {
      hi = tau;
    }
    const double slope = q.v0 + q.a * tau;
    double next = slope != 0.0 ? tau - f / slope : 0.5 * (lo + hi);
    if (!(next >= lo && next <= hi)) {
      next = 0.5 * (lo + hi);
    } else {
      // Newton's error on a quadratic: |a| d^2 / (2 |slope|) after a step d. Done when below
      // 1e-10 s (tested without a division).
      const double d = next - tau;
      if (std::fabs(q.a) * d * d < 2e-10 * std::fabs(slope)) return next;
    }
    tau = next;
  }
  return hi;  // the bracket's far end: never before the true crossing
}

// Whole microseconds at or after x (x >= 0), without a libm call.
std::int64_t ceil_us(double x) {
  auto c = static_cast<std::int64_t>(x);
  if (static_cast<double>(c) < x) ++c;
  return c;
}
}  // namespace

bool Executor::find_step(int i) {
  Axis& ax = ax_[i];
  // Round to nearest in the direction of the last step (and before the first); the hysteresis
  // only against it, so a reversal needs x to come back h further: no chatter at rest.
  const double c = static_cast<double>(ax.count);
  const double up = c + 0.5 + (ax.last_dir < 0 ? hyst_ : 0.0);
  const double down = c - 0.5 - (ax.last_dir > 0 ? hyst_ : 0.0);
  double found = -1.0;
  int dir = 0;
  if (ax.x_tau >= up) {
    found = ax.tau;
    dir = 1;
  } else if (ax.x_tau <= down) {
    found = ax.tau;
    dir = -1;
  } else {
    // Monotone pieces: [tau, vertex] and [vertex, tick end] (the first empty when past it).
    const Quadratic q{ax.x0, ax.v0, ax.a};
    double lo = ax.tau;
    double xlo = ax.x_tau;
    for (int p = 0; p < 2 && dir == 0; ++p) {
      const double hi = p == 0 ? ax.t_vertex : tick_s_;
      const double xhi = p == 0 ? ax.x_vertex : ax.x_end;
      if (hi <= lo) continue;
      if (xhi >= up) {
        found = crossing(q, up, lo, xlo - up, hi, xhi - up);
        dir = 1;
      } else if (xhi <= down) {
        found = crossing(q, down, lo, xlo - down, hi, xhi - down);
        dir = -1;
      }
      lo = hi;
      xlo = xhi;
    }
  }
  if (dir == 0) return false;

  std::int64_t t = ax.tick_t + ceil_us(found * kUsPerS);
  if (ax.stepped && t < ax.last_step_t + ax.min_interval_us) {
    t = ax.last_step_t + ax.min_interval_us;
    ++status_.axis[i].delayed_steps;
  }
  ax.tau = found;
  ax.x_tau = dir > 0 ? up : down;
  ax.count += dir;
  ax.last_dir = static_cast<std::int8_t>(dir);
  ax.ev = StepEvent{t, static_cast<std::uint8_t>(i), static_cast<std::int8_t>(dir)};
  ax.pending = true;
  ax.stepped = true;
  ax.last_step_t = t;
  return true;
}

bool Executor::ensure_pending(int i, std::int64_t horizon_us) {
  Axis& ax = ax_[i];
  while (!ax.pending && !ax.finished) {
    if (find_step(i)) break;
    const std::int64_t next_t = ax.tick_t + cfg_.tick_us;
    if (next_t >= ax.t_final) {
      ax.finished = true;
      break;
    }
    if (next_t >= horizon_us) break;  // later ticks only have events at >= next_t
    // Close this tick, open the next.
    ax.x0 = ax.x_end;
    ax.v0 = ax.v_end;
    ax.ref0 = ax.ref1;
    ax.tick_t = next_t;
    begin_tick(i);
  }
  return ax.pending;
}

Result<StepEvent, NoStep> Executor::next(std::int64_t horizon_us) {
  ensure_pending(0, horizon_us);
  ensure_pending(1, horizon_us);
  int best = -1;
  for (int i = 0; i < 2; ++i) {
    const Axis& ax = ax_[i];
    if (!ax.pending || ax.ev.t_us >= horizon_us) continue;
    if (best < 0 || ax.ev.t_us < ax_[best].ev.t_us) best = i;
  }
  if (best < 0) return fail(done() ? NoStep::kDone : NoStep::kHorizon);
  Axis& ax = ax_[best];
  ax.pending = false;
  AxisExecStatus& st = status_.axis[best];
  st.position_usteps += ax.ev.dir;
  if (st.position_usteps < st.min_position_usteps) st.min_position_usteps = st.position_usteps;
  if (st.position_usteps > st.max_position_usteps) st.max_position_usteps = st.position_usteps;
  ++st.steps;
  return ax.ev;
}

std::size_t Executor::run_until(std::int64_t until_us, StepEvent* out, std::size_t cap) {
  std::size_t n = 0;
  for (; n < cap; ++n) {
    const auto ev = next(until_us);
    if (!ev) break;
    out[n] = *ev;
  }
  return n;
}

bool Executor::done() const {
  return ax_[0].finished && ax_[1].finished && !ax_[0].pending && !ax_[1].pending;
}

std::int64_t Executor::end_time_us() const {
  return ax_[0].t_final > ax_[1].t_final ? ax_[0].t_final : ax_[1].t_final;
}

}  // namespace lazo
