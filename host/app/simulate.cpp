// Whole-chain simulation of a native plan through the core executor (simulate.hpp).
#include "lazo/host/app/simulate.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "lazo/host/io/errors.hpp"
#include "lazo/mount/mount.hpp"
#include "lazo/sky/refraction.hpp"
#include "lazo/wire/plan_format.hpp"

namespace lazo::host {
namespace {

Vec3 unit(Vec3 v) { return (1.0 / norm(v)) * v; }
double sep_deg(Vec3 a, Vec3 b) { return angle_between_rad(a, b) * kRadToDeg; }

// The apparent topocentric direction of a TEME position (as the planner's track).
struct Sky {
  StationFrame frame;
  double dut1_s;
  RefractionSettings refraction;
  Vec3 direction(Instant t, Vec3 r_teme) const {
    return sky_direction(frame, earth_rotation_at(t, dut1_s), StateVector{r_teme, {}}, refraction)
        .unit;
  }
};

ErrorStats stats_of(std::vector<double>& v) {
  ErrorStats s;
  s.count = v.size();
  if (v.empty()) return s;
  double sum2 = 0;
  for (double x : v) {
    sum2 += x * x;
    s.max_deg = std::max(s.max_deg, std::fabs(x));
  }
  s.rms_deg = std::sqrt(sum2 / static_cast<double>(v.size()));
  for (double& x : v) x = std::fabs(x);
  const auto k = static_cast<std::size_t>(std::ceil(0.95 * static_cast<double>(v.size()))) - 1;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  s.p95_deg = v[k];
  return s;
}

// Backlash: the axis follows the motor with a dead band of `band` microsteps.
struct Play {
  double band = 0;
  double axis = 0;
  void follow(double motor) {
    if (motor - axis > band / 2) axis = motor - band / 2;
    else if (motor - axis < -band / 2) axis = motor + band / 2;
  }
};

// The plan's mount with the simulated backlash and alignment errors, and the truth model.
MountConfig physical_mount(const MountConfig& planned, const SimulationSettings& st) {
  MountConfig phys_cfg = planned;
  for (int i = 0; i < 2; ++i)
    if (st.backlash_deg[i]) phys_cfg.axis[i].backlash_deg = *st.backlash_deg[i];
  phys_cfg.alignment.az_offset_deg += st.alignment_error.az_offset_deg;
  phys_cfg.alignment.el_index_deg += st.alignment_error.el_index_deg;
  phys_cfg.alignment.tilt_north_deg += st.alignment_error.tilt_north_deg;
  phys_cfg.alignment.tilt_east_deg += st.alignment_error.tilt_east_deg;
  if (st.truth_model) phys_cfg.model = *st.truth_model;
  return phys_cfg;
}

// The directions compared: the plan's element set and the truth, both as the planner's track.
struct Directions {
  const Sky& sky;
  const sgp4::Propagator& plan_sat;
  const TruthFunction& truth;
  bool of_plan(Instant t, Vec3* out) const {
    const auto s = plan_sat.propagate_at(t);
    if (!s) return false;
    *out = sky.direction(t, vec3_from(s->r_km));
    return true;
  }
  bool of_truth(Instant t, Vec3* out) const {
    Vec3 r{};
    if (!truth(t, &r)) return false;
    *out = sky.direction(t, r);
    return true;
  }
};

bool in_windows(const PlanView& plan, std::int64_t plan_t_us) {
  if (plan.window_count == 0) return true;
  for (std::size_t i = 0; i < plan.window_count; ++i)
    if (plan_t_us >= plan.windows[i].start_us && plan_t_us < plan.windows[i].end_us) return true;
  return false;
}

bool in_keyhole(const std::vector<KeyholeInterval>& keyholes, Instant t) {
  for (const KeyholeInterval& k : keyholes)
    if (t >= k.start && t <= k.end) return true;
  return false;
}

// Keyhole intervals on the direct track (10 ms grid): where it needs more than 0.95 x the axis
// rate or 0.9 x the acceleration, widened by the time to stop from full rate (the planner's
// replacement starts before).
std::vector<KeyholeInterval> find_keyholes(const Directions& dir, const MountModel& nominal,
                                           const MountConfig& mount, Instant span0, Instant span1) {
  constexpr std::int64_t kGrid = 10'000;
  const double dt = 1e-2;
  std::vector<double> a0, a1;
  std::vector<Instant> tg;
  double prev0 = 0;
  for (Instant t = span0; t <= span1; t = t + kGrid) {
    Vec3 u{};
    if (!dir.of_plan(t, &u)) continue;
    const AxisAngles a = nominal.inverse(u, 0);
    double x0 = a.deg[0];
    if (!a0.empty()) x0 = prev0 + wrap180_deg(x0 - prev0);
    prev0 = x0;
    a0.push_back(x0);
    a1.push_back(a.deg[1]);
    tg.push_back(t);
  }
  const double vmax[2] = {mount.axis[0].max_rate_deg_s, mount.axis[1].max_rate_deg_s};
  const double amax[2] = {mount.axis[0].max_accel_deg_s2, mount.axis[1].max_accel_deg_s2};
  std::vector<KeyholeInterval> keyholes;
  bool open = false;
  KeyholeInterval cur{};
  for (std::size_t k = 1; k + 1 < tg.size(); ++k) {
    double rate = 0, accel = 0;
    bool over = false;
    for (int ax = 0; ax < 2; ++ax) {
      const std::vector<double>& a = ax == 0 ? a0 : a1;
      const double r = std::fabs(a[k + 1] - a[k - 1]) / (2 * dt);
      const double acc = std::fabs(a[k + 1] - 2 * a[k] + a[k - 1]) / (dt * dt);
      if (r > 0.95 * vmax[ax] || acc > 0.9 * amax[ax]) over = true;
      rate = std::max(rate, r);
      accel = std::max(accel, acc);
    }
    if (over) {
      if (!open) {
        cur = KeyholeInterval{tg[k], tg[k], 0, 0};
        open = true;
      }
      cur.end = tg[k];
      cur.needed_rate_deg_s = std::max(cur.needed_rate_deg_s, rate);
      cur.needed_accel_deg_s2 = std::max(cur.needed_accel_deg_s2, accel);
    } else if (open) {
      keyholes.push_back(cur);
      open = false;
    }
  }
  if (open) keyholes.push_back(cur);
  const auto widen = static_cast<std::int64_t>(std::max(vmax[0] / amax[0], vmax[1] / amax[1]) *
                                               1e6);
  for (KeyholeInterval& k : keyholes) {
    k.start = k.start - widen;
    k.end = k.end + widen;
  }
  return keyholes;
}

// The board clock at which the executor starts: time to pre-position from home at 0.8 x the
// axis limits before the first keyframe, and 5 s more.
std::int64_t executor_start_us(const PlanView& plan, const std::int32_t home[2],
                               std::int64_t plan_bias_us) {
  const MountConfig& mount = plan.header.mount;
  const Keyframe* kf = plan.keyframes;
  double prepos_s = 0;
  for (int ax = 0; ax < 2; ++ax) {
    const double k = usteps_per_deg(mount.axis[ax]);
    const double v = 0.8 * mount.axis[ax].max_rate_deg_s * k,
                 a = 0.8 * mount.axis[ax].max_accel_deg_s2 * k;
    const double d = std::fabs(static_cast<double>(kf[0].pos_usteps[ax] - home[ax]));
    prepos_s = std::max(prepos_s, d / v + 2 * v / a +
                                      std::fabs(static_cast<double>(kf[0].rate_usteps_s[ax])) / a);
  }
  return (kf[0].t_us - plan_bias_us) - static_cast<std::int64_t>((prepos_s + 5.0) * 1e6);
}

// The board's clock c at true instant t, and back: c(t) = (t - plan start)(1 + ppm 1e-6) + bias.
struct BoardClock {
  Instant start;
  double rate_factor;
  double bias_us;
  [[nodiscard]] double at(Instant t) const {
    return static_cast<double>(t - start) * rate_factor + bias_us;
  }
  [[nodiscard]] Instant true_at(double c) const {
    return start + std::llround((c - bias_us) / rate_factor);
  }
};

// The motors' step counts and the axes behind them through the backlash dead band.
struct Motors {
  std::int64_t count[2];
  Play play[2];
  void step(const StepEvent& ev) {
    count[ev.axis] += ev.dir;
    play[ev.axis].follow(static_cast<double>(count[ev.axis]));
  }
};

// What a sample compares: the target's chain from the truth to the physical beam, each
// contribution the angle between two successive directions.
struct Chain {
  const PlanView& plan;
  const Directions& dir;
  const MountModel& nominal;
  const MountModel& physical;
};

struct Beams {
  Vec3 u_true, u_plan_true, u_plan_board, b_interp, b_quant, b_back, beam;
};

// The beams at true instant t with the executor at plan time p_us; false when the plan's
// element set has no direction there.
bool beams_at(const Chain& c, Instant t, std::int64_t p_us, const Motors& mo, Beams* b) {
  const PlanHeader& h = c.plan.header;
  if (!c.dir.of_plan(t, &b->u_plan_true) || !c.dir.of_plan(h.start + p_us, &b->u_plan_board))
    return false;
  auto deg_of = [&](int ax, double usteps) { return deg_from_usteps(h.mount.axis[ax], usteps); };
  const double kp0 = interpolate_axis(c.plan, 0, p_us).pos_usteps,
               kp1 = interpolate_axis(c.plan, 1, p_us).pos_usteps;
  b->b_interp = c.nominal.forward(deg_of(0, kp0), deg_of(1, kp1));
  b->b_quant = c.nominal.forward(deg_of(0, static_cast<double>(mo.count[0])),
                                 deg_of(1, static_cast<double>(mo.count[1])));
  const double ax0 = deg_of(0, mo.play[0].axis), ax1 = deg_of(1, mo.play[1].axis);
  b->b_back = c.nominal.forward(ax0, ax1);
  b->beam = c.physical.forward(ax0, ax1);
  return true;
}

// u_before: the true direction one step earlier (the direction of the apparent motion).
SimulationSample sample_of(Instant t, const Beams& b, Vec3 u_before, double az_t, double el_t) {
  SimulationSample s{};
  s.t = t;
  s.sep_deg = sep_deg(b.beam, b.u_true);
  const Vec3 w = b.u_true - u_before;
  const Vec3 along_dir = unit(w - dot(w, b.u_true) * b.u_true);
  const Vec3 cross_dir = cross(b.u_true, along_dir);
  s.along_deg = std::asin(std::clamp(dot(b.beam, along_dir), -1.0, 1.0)) * kRadToDeg;
  s.cross_deg = std::asin(std::clamp(dot(b.beam, cross_dir), -1.0, 1.0)) * kRadToDeg;
  double az_b = 0, el_b = 0;
  az_el_of_enu(b.beam, &az_b, &el_b);
  s.az_sky_deg = wrap180_deg(az_b - az_t) * std::cos(el_t * kDegToRad);
  s.el_deg = el_b - el_t;
  s.true_az_deg = az_t;
  s.true_el_deg = el_t;
  s.contrib_deg[0] = sep_deg(b.u_true, b.u_plan_true);
  s.contrib_deg[1] = sep_deg(b.u_plan_true, b.u_plan_board);
  s.contrib_deg[2] = sep_deg(b.u_plan_board, b.b_interp);
  s.contrib_deg[3] = sep_deg(b.b_interp, b.b_quant);
  s.contrib_deg[4] = sep_deg(b.b_quant, b.b_back);
  s.contrib_deg[5] = sep_deg(b.b_back, b.beam);
  return s;
}

// The measured values, one per evaluated sample (mech_interp: outside keyholes only).
struct Measured {
  std::vector<double> total, outside_keyhole, along, cross, az_sky, el, mech_interp;
  std::vector<double> contrib[kContributionCount];
  double best_el = -90;

  void add(const SimulationSample& s, double mech_interp_deg, bool keep_samples,
           SimulationReport* rep) {
    if (total.empty()) rep->eval_start = s.t;
    rep->eval_end = s.t;
    if (s.true_el_deg > best_el) {
      best_el = s.true_el_deg;
      rep->tca = s.t;
    }
    total.push_back(s.sep_deg);
    if (!s.keyhole) {
      outside_keyhole.push_back(s.sep_deg);
      mech_interp.push_back(mech_interp_deg);
    }
    along.push_back(s.along_deg);
    cross.push_back(s.cross_deg);
    az_sky.push_back(s.az_sky_deg);
    el.push_back(s.el_deg);
    for (int k = 0; k < kContributionCount; ++k) contrib[k].push_back(s.contrib_deg[k]);
    if (s.sep_deg > rep->worst.sep_deg || total.size() == 1) rep->worst = s;
    if (keep_samples) rep->samples.push_back(s);
  }
};

// The simulation loop in true time: the executor runs to the board's clock at each instant;
// inside the keyframes' span, where the truth is above min_el, in an emission window and one
// step after the previous instant, the sample is measured.
Measured run_in_true_time(const Chain& c, const SimulationSettings& st, const BoardClock& clock,
                          Executor& ex, Motors& mo, Instant t_end, bool keep_samples,
                          SimulationReport* rep) {
  const PlanHeader& h = c.plan.header;
  const std::int64_t plan_bias_us = std::llround(h.time_bias_s * 1e6);
  const Instant span0 = h.start + c.plan.keyframes[0].t_us,
                span1 = h.start + c.plan.keyframes[c.plan.keyframe_count - 1].t_us;
  Measured v;
  bool have_prev = false;
  Vec3 u_prev{};
  Instant t_prev{};
  for (Instant t = clock.true_at(static_cast<double>(rep->executor_start_us)); t <= t_end;
       t = t + st.step_us) {
    const auto c_us = static_cast<std::int64_t>(std::floor(clock.at(t)));
    while (const auto ev = ex.next(c_us + 1)) mo.step(*ev);
    const std::int64_t p_us = c_us + plan_bias_us;  // the plan's time the executor is at
    if (t < span0 || t > span1) continue;
    Beams b{};
    if (!c.dir.of_truth(t, &b.u_true)) {
      have_prev = false;
      continue;
    }
    double az_t = 0, el_t = 0;
    az_el_of_enu(b.u_true, &az_t, &el_t);
    const bool motion_ok = have_prev && t - t_prev == st.step_us;
    const Vec3 u_before = u_prev;
    have_prev = true;
    u_prev = b.u_true;
    t_prev = t;
    if (el_t < st.min_el_deg || !in_windows(c.plan, p_us) || !motion_ok) continue;
    if (!beams_at(c, t, p_us, mo, &b)) continue;
    SimulationSample s = sample_of(t, b, u_before, az_t, el_t);
    s.keyhole = in_keyhole(rep->keyholes, t);
    v.add(s, sep_deg(b.u_plan_board, b.b_back), keep_samples, rep);
  }
  return v;
}

// The budget over the evaluated interval (1 s samples) and the numbers comparable with the
// measurement.
void add_budget(const sgp4::Propagator& plan_sat, const StationFrame& frame, double dut1_s,
                const SimulationSettings& st, SimulationReport* rep) {
  const std::size_t nb = budget::sample_count(rep->eval_start, rep->eval_end, kMicrosPerSecond);
  std::vector<budget::Sample> bs(nb + 1);
  const auto br = budget::evaluate_pass(plan_sat, frame, dut1_s, rep->eval_start, rep->eval_end,
                                        kMicrosPerSecond, rep->tca, st.budget, bs.data(),
                                        bs.size());
  if (!br) throw InputError(fmt::format("budget: {}", budget::to_string(br.error())));
  rep->budget = *br;
  double m2 = 0, p2 = 0;
  for (std::size_t i = 0; i < br->count; ++i) {
    m2 += bs[i].mech_rms.az_sky_deg * bs[i].mech_rms.az_sky_deg +
          bs[i].mech_rms.el_deg * bs[i].mech_rms.el_deg;
    p2 += bs[i].position.az_sky_deg * bs[i].position.az_sky_deg +
          bs[i].position.el_deg * bs[i].position.el_deg;
    rep->budget_clock_max_deg = std::max(rep->budget_clock_max_deg, bs[i].clock_deg);
  }
  const auto nbd = static_cast<double>(std::max<std::size_t>(br->count, 1));
  rep->budget_mech_rms_deg = std::sqrt(m2 / nbd);
  rep->budget_position_rms_deg = std::sqrt(p2 / nbd);
  rep->budget_interp_deg = st.budget.interpolation_bound_deg;
  rep->budget_mech_interp_rms_deg = std::hypot(rep->budget_mech_rms_deg, rep->budget_interp_deg);
}

void add_statistics(Measured& v, const SimulationSettings& st, SimulationReport* rep) {
  const double dt_s = static_cast<double>(st.step_us) * 1e-6;
  rep->beam_half_angle_deg = st.beam_half_angle_deg > 0 ? st.beam_half_angle_deg
                                                        : rep->budget.max_beam_full_angle_deg / 2;
  std::size_t inside = 0;
  for (double x : v.total) inside += x <= rep->beam_half_angle_deg;
  rep->time_inside_beam_s = static_cast<double>(inside) * dt_s;
  rep->total = stats_of(v.total);
  rep->outside_keyhole = stats_of(v.outside_keyhole);
  rep->along = stats_of(v.along);
  rep->cross = stats_of(v.cross);
  rep->az_sky = stats_of(v.az_sky);
  rep->el = stats_of(v.el);
  for (int k = 0; k < kContributionCount; ++k) rep->contrib[k] = stats_of(v.contrib[k]);
  rep->measured_mech_interp_rms_deg = stats_of(v.mech_interp).rms_deg;
  rep->mech_ratio = rep->budget_mech_interp_rms_deg > 0
                        ? rep->measured_mech_interp_rms_deg / rep->budget_mech_interp_rms_deg
                        : 0;
}

// The worst moment and why: its largest contribution.
void explain_worst(SimulationReport* rep) {
  const SimulationSample& w = rep->worst;
  int big = 0;
  for (int k = 1; k < kContributionCount; ++k)
    if (w.contrib_deg[k] > w.contrib_deg[big]) big = k;
  rep->worst_cause = static_cast<Contribution>(big);
  rep->worst_in_keyhole = w.keyhole;
  static const char* kWhy[kContributionCount] = {
      "the truth differs from the plan's element set (prediction error)",
      "the board's clock is off (the mount points where the satellite was)",
      "the stored keyframes differ from the track (interpolation, or a deliberate deviation)",
      "the issued whole microsteps differ from the continuous planned position",
      "the axis lags the motor inside the backlash dead band",
      "the mount's alignment or pointing model differs from the one planned for",
  };
  rep->worst_reason =
      fmt::format("{}{}: {:.5f} deg of {:.5f} deg; {}", w.keyhole ? "keyhole; largest term " : "",
                  to_string(rep->worst_cause), w.contrib_deg[big], w.sep_deg, kWhy[big]);
}

}  // namespace

const char* to_string(Contribution c) {
  switch (c) {
    case Contribution::kPrediction: return "prediction";
    case Contribution::kClock: return "clock";
    case Contribution::kInterpolation: return "interpolation";
    case Contribution::kQuantisation: return "quantisation";
    case Contribution::kBacklash: return "backlash";
    case Contribution::kAlignment: return "alignment";
  }
  return "?";
}

SimulationReport simulate_plan(const PlanView& plan, const sgp4::Propagator& plan_sat,
                               const TruthFunction& truth, const SimulationSettings& st,
                               bool keep_samples) {
  if (plan.keyframe_count < 2) throw InputError("the plan has fewer than 2 keyframes");
  if (st.step_us < 1 || st.step_us > 1'000'000)
    throw InputError(fmt::format("simulation step {} us is outside 1..1000000", st.step_us));
  const PlanHeader& h = plan.header;
  const auto frame = make_station_frame(h.station);
  if (!frame) throw InputError("the plan's station is not valid");
  const Sky sky{*frame, h.dut1_s, h.refraction};
  const auto nominal = MountModel::create(h.mount, h.station.lat_deg);
  if (!nominal) throw InputError("the plan's mount is not valid");
  const MountConfig phys_cfg = physical_mount(h.mount, st);
  const auto physical = MountModel::create(phys_cfg, h.station.lat_deg);
  if (!physical)
    throw InputError(
        "the simulated mount (plan's mount with the given backlash/alignment errors and truth "
        "model) is not valid");

  SimulationReport rep;
  rep.plan_start = h.start;
  const Directions dir{sky, plan_sat, truth};
  const Instant span1 = h.start + plan.keyframes[plan.keyframe_count - 1].t_us;
  rep.keyholes = find_keyholes(dir, *nominal, h.mount, h.start + plan.keyframes[0].t_us, span1);

  // The executor, from home, and the motors it drives.
  const std::int32_t home[2] = {home_usteps(h.mount.axis[0]), home_usteps(h.mount.axis[1])};
  rep.executor_start_us = executor_start_us(plan, home, std::llround(h.time_bias_s * 1e6));
  auto ex = Executor::create(plan, home, rep.executor_start_us, st.executor);
  if (!ex)
    throw InputError(fmt::format("the executor refuses the plan: {}", to_string(ex.error().code)));
  Motors mo{{home[0], home[1]}, {}};
  for (int ax = 0; ax < 2; ++ax) {
    mo.play[ax].band = phys_cfg.axis[ax].backlash_deg * usteps_per_deg(phys_cfg.axis[ax]);
    mo.play[ax].axis = static_cast<double>(mo.count[ax]);
  }

  const BoardClock clock{h.start, 1.0 + st.clock_ppm * 1e-6,
                         static_cast<double>(std::llround(st.time_bias_s * 1e6))};
  const Instant t_end = std::max(clock.true_at(static_cast<double>(ex->end_time_us())), span1);
  Measured v = run_in_true_time(Chain{plan, dir, *nominal, *physical}, st, clock, *ex, mo, t_end,
                                keep_samples, &rep);
  // Drain the executor (its status covers the whole plan).
  while (const auto ev = ex->next(ex->end_time_us() + 1)) mo.count[ev->axis] += ev->dir;
  rep.executor = ex->status();
  rep.steps[0] = rep.executor.axis[0].steps;
  rep.steps[1] = rep.executor.axis[1].steps;
  if (v.total.empty())
    throw InputError(
        "no instant of the plan has the satellite above the minimum elevation (nothing to "
        "compare)");
  rep.max_el_deg = v.best_el;
  rep.time_evaluated_s = static_cast<double>(v.total.size()) *
                         (static_cast<double>(st.step_us) * 1e-6);

  add_budget(plan_sat, *frame, h.dut1_s, st, &rep);
  add_statistics(v, st, &rep);
  explain_worst(&rep);
  return rep;
}

}  // namespace lazo::host
