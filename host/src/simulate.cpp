// Whole-chain simulation of a native plan through the core executor (simulate.hpp).
#include "lazo/host/app/simulate.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "lazo/host/io/errors.hpp"
#include "lazo/mount/mount.hpp"
#include "lazo/wire/plan_format.hpp"
#include "lazo/sky/refraction.hpp"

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
    return sky_direction(frame, earth_rotation_at(t, dut1_s), StateVector{r_teme, {}}, refraction).unit;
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

SimulationReport simulate_plan(const PlanView& plan, const sgp4::Propagator& plan_sat, const TruthFunction& truth,
                               const SimulationSettings& st, bool keep_samples) {
  if (plan.keyframe_count < 2) throw InputError("the plan has fewer than 2 keyframes");
  if (st.step_us < 1 || st.step_us > 1'000'000) throw InputError(fmt::format("simulation step {} us is outside 1..1000000", st.step_us));
  const PlanHeader& h = plan.header;
  const auto frame = make_station_frame(h.station);
  if (!frame) throw InputError("the plan's station is not valid");
  const Sky sky{*frame, h.dut1_s, h.refraction};
  const auto nominal = MountModel::create(h.mount, h.station.lat_deg);
  if (!nominal) throw InputError("the plan's mount is not valid");
  MountConfig phys_cfg = h.mount;
  for (int i = 0; i < 2; ++i)
    if (st.backlash_deg[i]) phys_cfg.axis[i].backlash_deg = *st.backlash_deg[i];
  phys_cfg.alignment.az_offset_deg += st.alignment_error.az_offset_deg;
  phys_cfg.alignment.el_index_deg += st.alignment_error.el_index_deg;
  phys_cfg.alignment.tilt_north_deg += st.alignment_error.tilt_north_deg;
  phys_cfg.alignment.tilt_east_deg += st.alignment_error.tilt_east_deg;
  const auto physical = MountModel::create(phys_cfg, h.station.lat_deg);
  if (!physical) throw InputError("the simulated mount (plan's mount with the given backlash/alignment errors) is not valid");

  SimulationReport rep;
  rep.plan_start = h.start;
  const Keyframe* kf = plan.keyframes;
  const std::size_t nk = plan.keyframe_count;
  const std::int64_t plan_bias_us = std::llround(h.time_bias_s * 1e6);
  const double rate_factor = 1.0 + st.clock_ppm * 1e-6;
  const auto bias_us = static_cast<double>(std::llround(st.time_bias_s * 1e6));
  // Board clock at true instant t, and back.
  auto clock_at = [&](Instant t) { return static_cast<double>(t - h.start) * rate_factor + bias_us; };
  auto true_at = [&](double c) { return h.start + std::llround((c - bias_us) / rate_factor); };

  // ---- plan-target helpers --------------------------------------------------------------------
  auto plan_dir = [&](Instant t, Vec3* out) {
    sgp4::StateTeme s{};
    if (plan_sat.propagate_at(t, &s) != sgp4::Status::kOk) return false;
    *out = sky.direction(t, vec3_from(s.r_km));
    return true;
  };
  auto truth_dir = [&](Instant t, Vec3* out) {
    Vec3 r{};
    if (!truth(t, &r)) return false;
    *out = sky.direction(t, r);
    return true;
  };
  auto in_windows = [&](std::int64_t plan_t_us) {
    if (plan.window_count == 0) return true;
    for (std::size_t i = 0; i < plan.window_count; ++i)
      if (plan_t_us >= plan.windows[i].start_us && plan_t_us < plan.windows[i].end_us) return true;
    return false;
  };

  // ---- keyhole detection on the direct track (10 ms grid) ---------------------------------------
  const Instant span0 = h.start + kf[0].t_us, span1 = h.start + kf[nk - 1].t_us;
  {
    constexpr std::int64_t kGrid = 10'000;
    const double dt = 1e-2;
    std::vector<double> a0, a1;
    std::vector<Instant> tg;
    double prev0 = 0;
    for (Instant t = span0; t <= span1; t = t + kGrid) {
      Vec3 u{};
      if (!plan_dir(t, &u)) continue;
      const AxisAngles a = nominal->inverse(u, 0);
      double x0 = a.deg[0];
      if (!a0.empty()) x0 = prev0 + wrap180_deg(x0 - prev0);
      prev0 = x0;
      a0.push_back(x0);
      a1.push_back(a.deg[1]);
      tg.push_back(t);
    }
    const double vmax[2] = {h.mount.axis[0].max_rate_deg_s, h.mount.axis[1].max_rate_deg_s};
    const double amax[2] = {h.mount.axis[0].max_accel_deg_s2, h.mount.axis[1].max_accel_deg_s2};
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
        rep.keyholes.push_back(cur);
        open = false;
      }
    }
    if (open) rep.keyholes.push_back(cur);
    // Widen by the time to stop from full rate (the planner's replacement starts before).
    const auto widen = static_cast<std::int64_t>(std::max(vmax[0] / amax[0], vmax[1] / amax[1]) * 1e6);
    for (KeyholeInterval& k : rep.keyholes) {
      k.start = k.start - widen;
      k.end = k.end + widen;
    }
  }
  auto in_keyhole = [&](Instant t) {
    for (const KeyholeInterval& k : rep.keyholes)
      if (t >= k.start && t <= k.end) return true;
    return false;
  };

  // ---- the executor -----------------------------------------------------------------------------
  const std::int32_t home[2] = {home_usteps(h.mount.axis[0]), home_usteps(h.mount.axis[1])};
  double prepos_s = 0;
  for (int ax = 0; ax < 2; ++ax) {
    const double k = usteps_per_deg(h.mount.axis[ax]);
    const double v = 0.8 * h.mount.axis[ax].max_rate_deg_s * k, a = 0.8 * h.mount.axis[ax].max_accel_deg_s2 * k;
    const double d = std::fabs(static_cast<double>(kf[0].pos_usteps[ax] - home[ax]));
    prepos_s = std::max(prepos_s, d / v + 2 * v / a + std::fabs(static_cast<double>(kf[0].rate_usteps_s[ax])) / a);
  }
  rep.executor_start_us = (kf[0].t_us - plan_bias_us) - static_cast<std::int64_t>((prepos_s + 5.0) * 1e6);
  auto ex = Executor::create(plan, home, rep.executor_start_us, st.executor);
  if (!ex) throw InputError(fmt::format("the executor refuses the plan: {}", to_string(ex.error().code)));

  std::int64_t count[2] = {home[0], home[1]};
  Play play[2];
  for (int ax = 0; ax < 2; ++ax) {
    play[ax].band = phys_cfg.axis[ax].backlash_deg * usteps_per_deg(phys_cfg.axis[ax]);
    play[ax].axis = static_cast<double>(count[ax]);
  }
  auto deg_of = [&](int ax, double usteps) { return deg_from_usteps(h.mount.axis[ax], usteps); };

  // ---- the simulation loop in true time ---------------------------------------------------------
  const Instant t_begin = true_at(static_cast<double>(rep.executor_start_us));
  const Instant t_end = std::max(true_at(static_cast<double>(ex->end_time_us())), span1);
  std::vector<double> v_total, v_out, v_along, v_cross, v_az, v_el, v_mi;
  std::vector<double> v_c[kContributionCount];
  bool have_prev = false;
  Vec3 u_prev{};
  Instant t_prev{};
  double best_el = -90;
  bool first_eval = true;
  for (Instant t = t_begin; t <= t_end; t = t + st.step_us) {
    const double c = clock_at(t);
    const auto c_us = static_cast<std::int64_t>(std::floor(c));
    StepEvent ev{};
    while (ex->next(c_us + 1, &ev)) {
      count[ev.axis] += ev.dir;
      play[ev.axis].follow(static_cast<double>(count[ev.axis]));
    }
    const std::int64_t p_us = c_us + plan_bias_us;  // the plan's time the executor is at
    if (t < span0 || t > span1) continue;
    Vec3 u_true{};
    if (!truth_dir(t, &u_true)) {
      have_prev = false;
      continue;
    }
    double az_t = 0, el_t = 0;
    az_el_of_enu(u_true, &az_t, &el_t);
    const bool motion_ok = have_prev && t - t_prev == st.step_us;
    const Vec3 u_before = u_prev;
    have_prev = true;
    u_prev = u_true;
    t_prev = t;
    if (el_t < st.min_el_deg || !in_windows(p_us) || !motion_ok) continue;
    Vec3 u_plan_true{}, u_plan_board{};
    if (!plan_dir(t, &u_plan_true) || !plan_dir(h.start + p_us, &u_plan_board)) continue;
    const double kp0 = interpolate_axis(plan, 0, p_us).pos_usteps, kp1 = interpolate_axis(plan, 1, p_us).pos_usteps;
    const Vec3 b_interp = nominal->forward(deg_of(0, kp0), deg_of(1, kp1));
    const Vec3 b_quant = nominal->forward(deg_of(0, static_cast<double>(count[0])), deg_of(1, static_cast<double>(count[1])));
    const double ax0 = deg_of(0, play[0].axis), ax1 = deg_of(1, play[1].axis);
    const Vec3 b_back = nominal->forward(ax0, ax1);
    const Vec3 beam = physical->forward(ax0, ax1);

    SimulationSample s{};
    s.t = t;
    s.sep_deg = sep_deg(beam, u_true);
    const Vec3 w = u_true - u_before;
    const Vec3 along_dir = unit(w - dot(w, u_true) * u_true);
    const Vec3 cross_dir = cross(u_true, along_dir);
    s.along_deg = std::asin(std::clamp(dot(beam, along_dir), -1.0, 1.0)) * kRadToDeg;
    s.cross_deg = std::asin(std::clamp(dot(beam, cross_dir), -1.0, 1.0)) * kRadToDeg;
    double az_b = 0, el_b = 0;
    az_el_of_enu(beam, &az_b, &el_b);
    s.az_sky_deg = wrap180_deg(az_b - az_t) * std::cos(el_t * kDegToRad);
    s.el_deg = el_b - el_t;
    s.true_az_deg = az_t;
    s.true_el_deg = el_t;
    s.contrib_deg[0] = sep_deg(u_true, u_plan_true);
    s.contrib_deg[1] = sep_deg(u_plan_true, u_plan_board);
    s.contrib_deg[2] = sep_deg(u_plan_board, b_interp);
    s.contrib_deg[3] = sep_deg(b_interp, b_quant);
    s.contrib_deg[4] = sep_deg(b_quant, b_back);
    s.contrib_deg[5] = sep_deg(b_back, beam);
    s.keyhole = in_keyhole(t);
    if (first_eval) {
      rep.eval_start = t;
      first_eval = false;
    }
    rep.eval_end = t;
    if (el_t > best_el) {
      best_el = el_t;
      rep.tca = t;
    }
    v_total.push_back(s.sep_deg);
    if (!s.keyhole) {
      v_out.push_back(s.sep_deg);
      v_mi.push_back(sep_deg(u_plan_board, b_back));
    }
    v_along.push_back(s.along_deg);
    v_cross.push_back(s.cross_deg);
    v_az.push_back(s.az_sky_deg);
    v_el.push_back(s.el_deg);
    for (int k = 0; k < kContributionCount; ++k) v_c[k].push_back(s.contrib_deg[k]);
    if (s.sep_deg > rep.worst.sep_deg || v_total.size() == 1) rep.worst = s;
    if (keep_samples) rep.samples.push_back(s);
  }
  // Drain the executor (its status covers the whole plan).
  StepEvent ev{};
  while (ex->next(ex->end_time_us() + 1, &ev)) count[ev.axis] += ev.dir;
  rep.executor = ex->status();
  rep.steps[0] = rep.executor.axis[0].steps;
  rep.steps[1] = rep.executor.axis[1].steps;
  if (v_total.empty()) throw InputError("no instant of the plan has the satellite above the minimum elevation (nothing to compare)");
  rep.max_el_deg = best_el;
  const double dt_s = static_cast<double>(st.step_us) * 1e-6;
  rep.time_evaluated_s = static_cast<double>(v_total.size()) * dt_s;

  // ---- the budget over the same interval ------------------------------------------------------
  const std::size_t nb = budget::sample_count(rep.eval_start, rep.eval_end, kMicrosPerSecond);
  std::vector<budget::Sample> bs(nb + 1);
  const auto br = budget::evaluate_pass(plan_sat, *frame, h.dut1_s, rep.eval_start, rep.eval_end, kMicrosPerSecond, rep.tca, st.budget,
                                        bs.data(), bs.size());
  if (!br) throw InputError(fmt::format("budget: {}", budget::to_string(br.error())));
  rep.budget = *br;
  double m2 = 0, p2 = 0;
  for (std::size_t i = 0; i < br->count; ++i) {
    m2 += bs[i].mech_rms.az_sky_deg * bs[i].mech_rms.az_sky_deg + bs[i].mech_rms.el_deg * bs[i].mech_rms.el_deg;
    p2 += bs[i].position.az_sky_deg * bs[i].position.az_sky_deg + bs[i].position.el_deg * bs[i].position.el_deg;
    rep.budget_clock_max_deg = std::max(rep.budget_clock_max_deg, bs[i].clock_deg);
  }
  const auto nbd = static_cast<double>(std::max<std::size_t>(br->count, 1));
  rep.budget_mech_rms_deg = std::sqrt(m2 / nbd);
  rep.budget_position_rms_deg = std::sqrt(p2 / nbd);
  rep.budget_interp_deg = st.budget.interpolation_bound_deg;
  rep.budget_mech_interp_rms_deg = std::hypot(rep.budget_mech_rms_deg, rep.budget_interp_deg);

  // ---- statistics -------------------------------------------------------------------------------
  rep.beam_half_angle_deg = st.beam_half_angle_deg > 0 ? st.beam_half_angle_deg : rep.budget.max_beam_full_angle_deg / 2;
  std::size_t inside = 0;
  for (double x : v_total) inside += x <= rep.beam_half_angle_deg;
  rep.time_inside_beam_s = static_cast<double>(inside) * dt_s;
  rep.total = stats_of(v_total);
  rep.outside_keyhole = stats_of(v_out);
  rep.along = stats_of(v_along);
  rep.cross = stats_of(v_cross);
  rep.az_sky = stats_of(v_az);
  rep.el = stats_of(v_el);
  for (int k = 0; k < kContributionCount; ++k) rep.contrib[k] = stats_of(v_c[k]);
  {
    std::vector<double> mi = v_mi;
    rep.measured_mech_interp_rms_deg = stats_of(mi).rms_deg;
  }
  rep.mech_ratio = rep.budget_mech_interp_rms_deg > 0 ? rep.measured_mech_interp_rms_deg / rep.budget_mech_interp_rms_deg : 0;

  // ---- the worst moment and why -------------------------------------------------------------------
  const SimulationSample& w = rep.worst;
  int big = 0;
  for (int k = 1; k < kContributionCount; ++k)
    if (w.contrib_deg[k] > w.contrib_deg[big]) big = k;
  rep.worst_cause = static_cast<Contribution>(big);
  rep.worst_in_keyhole = w.keyhole;
  static const char* kWhy[kContributionCount] = {
      "the truth differs from the plan's element set (prediction error)",
      "the board's clock is off (the mount points where the satellite was)",
      "the stored keyframes differ from the track (interpolation, or a deliberate deviation)",
      "the issued whole microsteps differ from the continuous planned position",
      "the axis lags the motor inside the backlash dead band",
      "the mount's alignment differs from the one planned for",
  };
  rep.worst_reason = fmt::format("{}{}: {:.5f} deg of {:.5f} deg; {}", w.keyhole ? "keyhole; largest term " : "", to_string(rep.worst_cause),
                                 w.contrib_deg[big], w.sep_deg, kWhy[big]);
  return rep;
}

}  // namespace lazo::host
