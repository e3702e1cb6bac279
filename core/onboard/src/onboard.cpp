// On-board pass search and plan generation (onboard.hpp).
#include "lazo/onboard/onboard.hpp"

#include <cmath>

#include "lazo/base/text.hpp"
#include "lazo/mount/mount.hpp"
#include "lazo/plan/planner.hpp"
#include "lazo/sky/refraction.hpp"
#include "lazo/sky/sun.hpp"

namespace lazo {

namespace {

constexpr double kGrazingMarginDeg =
    10.0;  // refine coarse local maxima this close under the threshold
constexpr double kGolden = 0.38196601125010515;  // 2 - phi

OnboardError make_error(OnboardErrorCode c) {
  OnboardError e{};
  e.code = c;
  return e;
}

// The satellite as the station sees it: SGP4 + TEME->PEF + ENU (+ refraction), as the host's
// `lazo plan` track does.
struct Sky {
  const sgp4::Propagator* sat;
  const StationFrame* frame;
  double dut1_s;
  RefractionSettings refraction;
  std::uint32_t evaluations = 0;
  sgp4::Status status = sgp4::Status::kOk;
  Instant failed_at{};

  // Unit ENU direction and elevation (apparent when refraction is on), deg; or the SGP4
  // status, which is also kept (with the instant) for propagation_error.
  struct Look {
    Vec3 unit;
    double el_deg;
  };
  Result<Look, sgp4::Status> look(Instant t) {
    ++evaluations;
    const auto st = sat->propagate_at(t);
    if (!st) {
      status = st.error().code;
      failed_at = t;
      return fail(status);
    }
    const SkyDirection d = sky_direction(*frame, earth_rotation_at(t, dut1_s),
                                         StateVector{vec3_from(st->r_km), vec3_from(st->v_km_s)},
                                         refraction);
    return Look{d.unit, d.el_deg};
  }
  Result<double, sgp4::Status> elevation(Instant t) {
    const auto l = look(t);
    if (!l) return fail(l.error());
    return l->el_deg;
  }
};

// Out of line: built once for every prop_failure<T> below.
[[gnu::noinline]] OnboardError propagation_error(const Sky& sky) {
  OnboardError e = make_error(OnboardErrorCode::kPropagation);
  e.status = sky.status;
  e.at = sky.failed_at;
  return e;
}

// Out-of-line failure returns: the error is built in the callee, so the many error exits of the
// planner do not each reserve an OnboardError (~150 B) in its stack frame.
template <class T>
[[gnu::noinline]] Result<T, OnboardError> failure(const OnboardError& e) {
  return fail(e);
}
// Through failure<T>: the OnboardError is copied into the Result once, by one shared body per T.
template <class T>
[[gnu::noinline]] Result<T, OnboardError> prop_failure(const Sky& sky) {
  return failure<T>(propagation_error(sky));
}
template <class T>
[[gnu::noinline]] Result<T, OnboardError> code_failure(OnboardErrorCode c) {
  return failure<T>(make_error(c));
}
// kSettings with the first value out of its range (settings_ok).
template <class T>
[[gnu::noinline]] Result<T, OnboardError> settings_failure(double value) {
  OnboardError e = make_error(OnboardErrorCode::kSettings);
  e.value = value;
  return failure<T>(e);
}

// The crossing of the threshold in (lo, hi]: lo on one side, hi on the other; returns the first
// instant on hi's side to within tol.
Result<Instant, sgp4::Status> bisect(Sky& sky, Instant lo, Instant hi, double thr,
                                     std::int64_t tol_us) {
  const auto el_lo = sky.elevation(lo);
  if (!el_lo) return fail(el_lo.error());
  const bool lo_above = *el_lo >= thr;
  while (hi - lo > tol_us) {
    const Instant mid = lo + (hi - lo) / 2;
    const auto el = sky.elevation(mid);
    if (!el) return fail(el.error());
    if ((*el >= thr) == lo_above) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return hi;
}

// The highest point of the elevation found by golden_max.
struct Peak {
  Instant t;
  double el_deg;
};

// Golden-section maximum of the elevation in [a, b] to within tol.
Result<Peak, sgp4::Status> golden_max(Sky& sky, Instant a, Instant b, std::int64_t tol_us) {
  Instant c = a + static_cast<std::int64_t>(kGolden * static_cast<double>(b - a));
  Instant d = b - (c - a);
  double fc = 0, fd = 0;
  if (const auto e = sky.elevation(c)) fc = *e;
  else return fail(e.error());
  if (const auto e = sky.elevation(d)) fd = *e;
  else return fail(e.error());
  while (b - a > tol_us) {
    if (fc >= fd) {
      b = d;
      d = c;
      fd = fc;
      c = a + (b - d);
      if (const auto e = sky.elevation(c)) fc = *e;
      else return fail(e.error());
    } else {
      a = c;
      c = d;
      fc = fd;
      d = b - (c - a);
      if (const auto e = sky.elevation(d)) fd = *e;
      else return fail(e.error());
    }
    if (c > d) {  // integer rounding of a tiny bracket
      const Instant t = c;
      c = d;
      d = t;
      const double f = fc;
      fc = fd;
      fd = f;
    }
  }
  return Peak{fc >= fd ? c : d, fc >= fd ? fc : fd};
}

std::int64_t coarse_step(const sgp4::Propagator& sat, const OnboardSettings& s) {
  if (s.coarse_step_us > 0) return s.coarse_step_us;
  const double step_s = sat.period_min() * 60.0 / 100.0;
  const double clamped = step_s < 10.0 ? 10.0 : (step_s > 300.0 ? 300.0 : step_s);
  return static_cast<std::int64_t>(clamped * 1e6);
}

// The settings in their ranges, or the first value that is not (the kSettings error's value).
Result<void, double> settings_ok(const OnboardSettings& s) {
  const auto out = [](double v) -> Result<void, double> { return fail(v); };
  if (s.keyframe_step_us < 100'000 || s.keyframe_step_us > 1'000'000) {
    return out(static_cast<double>(s.keyframe_step_us));
  }
  if (s.coarse_step_us < 0 || s.coarse_step_us > 600'000'000)
    return out(static_cast<double>(s.coarse_step_us));
  if (s.edge_tolerance_us < 1'000 || s.edge_tolerance_us > 100'000) {
    return out(static_cast<double>(s.edge_tolerance_us));
  }
  if (s.search_span_us <= 0 || s.search_span_us > 30 * 86'400'000'000LL) {
    return out(static_cast<double>(s.search_span_us));
  }
  if (!(s.rate_margin >= 0.5 && s.rate_margin <= 1.0)) return out(s.rate_margin);
  if (!(s.accel_margin >= 0.5 && s.accel_margin <= 1.0)) return out(s.accel_margin);
  if (s.min_lead_in_us < 0 || s.min_lead_in_us > 60'000'000)
    return out(static_cast<double>(s.min_lead_in_us));
  for (double v : s.current_axis_deg) {
    if (!std::isfinite(v)) return out(v);
  }
  return {};
}

Result<OnboardPass, OnboardError> next_pass(Sky& sky, const StationRecord& station, Instant now,
                                            const OnboardSettings& s) {
  const double thr = station.min_elevation_deg;
  const std::int64_t step = coarse_step(*sky.sat, s);
  const Instant end = now + s.search_span_us;
  // Coarse samples: the last three (t0 < t1 < t2) for the local-maximum test.
  Instant t1 = now;
  double e1 = 0;
  if (const auto e = sky.elevation(t1)) e1 = *e;
  else return prop_failure<OnboardPass>(sky);
  bool above = e1 >= thr;  // in progress at now: skipped until it sets
  Instant t0 = t1;
  double e0 = e1;
  while (t1 < end) {
    const Instant t2 = t1 + step;
    double e2 = 0;
    if (const auto e = sky.elevation(t2)) e2 = *e;
    else return prop_failure<OnboardPass>(sky);
    Instant aos{};
    bool rises = false;
    Instant search_from = t1;
    if (!above && e2 >= thr) {
      const auto edge = bisect(sky, t1, t2, thr, s.edge_tolerance_us);
      if (!edge) return prop_failure<OnboardPass>(sky);
      aos = *edge;
      rises = true;
    } else if (!above && t0 < t1 && e1 > e0 && e1 > e2 && e1 >= thr - kGrazingMarginDeg) {
      // A maximum under the threshold between t0 and t2: is the true maximum above it?
      const auto peak = golden_max(sky, t0, t2, s.edge_tolerance_us);
      if (!peak) return prop_failure<OnboardPass>(sky);
      if (peak->el_deg >= thr) {
        const auto edge = bisect(sky, t0, peak->t, thr, s.edge_tolerance_us);
        if (!edge) return prop_failure<OnboardPass>(sky);
        aos = *edge;
        rises = true;
        search_from = peak->t;
      }
    }
    if (rises) {
      // Step from the rise until it sets, then bisect the set.
      Instant a = search_from < aos ? aos : search_from;
      for (;;) {
        const Instant b = a + step;
        const auto eb = sky.elevation(b);
        if (!eb) return prop_failure<OnboardPass>(sky);
        if (*eb < thr) {
          const auto los = bisect(sky, a, b, thr, s.edge_tolerance_us);
          if (!los) return prop_failure<OnboardPass>(sky);
          // The last instant above is los - tolerance at worst; LOS = first instant below.
          const auto peak = golden_max(sky, aos, *los, s.edge_tolerance_us);
          if (!peak) return prop_failure<OnboardPass>(sky);
          return OnboardPass{aos, peak->t, *los, peak->el_deg};
        }
        a = b;
        if (a - aos > s.search_span_us) return code_failure<OnboardPass>(OnboardErrorCode::kNoPass);
      }
    }
    if (above && e2 < thr) above = false;
    t0 = t1;
    e0 = e1;
    t1 = t2;
    e1 = e2;
  }
  return code_failure<OnboardPass>(OnboardErrorCode::kNoPass);
}

// ---- Track generation --------------------------------------------------------------------------

struct Track {
  Sky* sky;
  const MountModel* mount;
  Instant aos;
  Instant los;
  std::int64_t step_us;
  std::size_t n;  // keyframes on the track: aos, aos + h, ..., los
  [[nodiscard]] Instant at(std::ptrdiff_t k) const {
    if (k >= static_cast<std::ptrdiff_t>(n) - 1) {
      return los + (k - (static_cast<std::ptrdiff_t>(n) - 1)) * step_us;
    }
    return aos + k * step_us;
  }
};

// Axis angles at keyframe k of solution `branch`, primary continued from prev_primary (the
// previous keyframe's; unused for the first).
struct Angles {
  double deg[2];
};
Result<Angles, sgp4::Status> angles(const Track& tr, std::ptrdiff_t k, int branch,
                                    double prev_primary, bool first) {
  const auto l = tr.sky->look(tr.at(k));
  if (!l) return fail(l.error());
  const AxisAngles a = tr.mount->inverse(l->unit, branch);
  return Angles{{first ? a.deg[0] : prev_primary + wrap180_deg(a.deg[0] - prev_primary), a.deg[1]}};
}

// Receives track keyframe k (1..n; t_us not set) as it is generated (null: ranges only).
struct KeyframeOut {
  void (*fn)(void* ctx, std::size_t k, const Keyframe& kf) = nullptr;
  void* ctx = nullptr;
};

struct Generated {
  double min_deg[2];
  double max_deg[2];
  double first_deg[2];   // axis angles at AOS (primary unwrapped, before the shift)
  double first_rate[2];  // deg/s at AOS
  double last_deg[2];
  double last_rate[2];
  double peak_rate[2];
  double peak_accel[2];
  bool violates;           // rate or accel over the planning limits
  OnboardError violation;  // the first one

  // Generates keyframes 1..n of the track (index 0 is the lead-in keyframe) with the primary
  // shifted by shift_deg (plus shift_usteps whole microsteps), in order, into `emit`, and
  // collects the ranges, end states and limit violations above. The failure: SGP4's (the Sky
  // keeps when and why for the plan's error).
  Result<void, sgp4::Status> generate(const Track& tr, int branch, double shift_deg,
                                      std::int32_t shift_usteps, const OnboardSettings& s,
                                      const KeyframeOut& emit);
};

Result<void, sgp4::Status> Generated::generate(const Track& tr, int branch, double shift_deg,
                                               std::int32_t shift_usteps, const OnboardSettings& s,
                                               const KeyframeOut& emit) {
  const MountConfig& cfg = tr.mount->config();
  const auto first = angles(tr, -1, branch, 0.0, true);
  if (!first) return fail(first.error());
  const auto second = angles(tr, 0, branch, first->deg[0], false);
  if (!second) return fail(second.error());
  Angles prev = *first;
  Angles cur = *second;
  double* a_prev = prev.deg;
  double* a_cur = cur.deg;
  double rate_prev[2] = {0, 0};
  violates = false;
  for (int i = 0; i < 2; ++i) {
    min_deg[i] = a_cur[i];
    max_deg[i] = a_cur[i];
    peak_rate[i] = 0;
    peak_accel[i] = 0;
  }
  for (std::size_t k = 0; k < tr.n; ++k) {
    const auto ks = static_cast<std::ptrdiff_t>(k);
    // a_cur[0]: the primary of the keyframe before (a_next moves there below).
    const auto next = angles(tr, ks + 1, branch, a_cur[0], false);
    if (!next) return fail(next.error());
    const double* a_next = next->deg;
    const double h1 = static_cast<double>(tr.at(ks) - tr.at(ks - 1)) * 1e-6;
    const double h2 = static_cast<double>(tr.at(ks + 1) - tr.at(ks)) * 1e-6;
    Keyframe out{};  // t_us: set by the caller (plan time)
    for (int i = 0; i < 2; ++i) {
      // Derivative at the middle node of the parabola through three (non-uniform) samples.
      const double rate = (a_next[i] - a_cur[i]) * h1 / (h2 * (h1 + h2)) +
                          (a_cur[i] - a_prev[i]) * h2 / (h1 * (h1 + h2));
      const double deg = a_cur[i] + (i == 0 ? shift_deg : 0.0);
      const AxisConfig& ax = cfg.axis[i];
      out.pos_usteps[i] = round_usteps(usteps_from_deg(ax, deg)) + (i == 0 ? shift_usteps : 0);
      out.rate_usteps_s[i] = plan_quantise_rate(static_cast<float>(usteps_from_deg(ax, rate)));
      if (deg < min_deg[i]) min_deg[i] = deg;
      if (deg > max_deg[i]) max_deg[i] = deg;
      if (k == 0) {
        min_deg[i] = max_deg[i] = deg;
        first_deg[i] = deg;
        first_rate[i] = rate;
      }
      last_deg[i] = deg;
      last_rate[i] = rate;
      const double accel = k == 0 ? 0.0 : (rate - rate_prev[i]) / h1;
      rate_prev[i] = rate;
      if (std::fabs(rate) > peak_rate[i]) peak_rate[i] = std::fabs(rate);
      if (std::fabs(accel) > peak_accel[i]) peak_accel[i] = std::fabs(accel);
      const double rate_lim = s.rate_margin * ax.max_rate_deg_s;
      const double accel_lim = s.accel_margin * ax.max_accel_deg_s2;
      if (!violates && (std::fabs(rate) > rate_lim || std::fabs(accel) > accel_lim)) {
        violates = true;
        OnboardError e = make_error(OnboardErrorCode::kKeyhole);
        e.axis = static_cast<std::uint8_t>(i);
        e.at = tr.at(ks);
        e.accel = std::fabs(rate) <= rate_lim;
        e.value = e.accel ? std::fabs(accel) : std::fabs(rate);
        e.limit = e.accel ? accel_lim : rate_lim;
        violation = e;
      }
      a_prev[i] = a_cur[i];
      a_cur[i] = a_next[i];
    }
    if (emit.fn != nullptr) emit.fn(emit.ctx, k + 1, out);
  }
  return {};
}

// Lead-in/out duration (whole ms) for keyframe rates: max(min_lead_in, |rate| / (margin * accel)).
std::int64_t lead_us(const MountConfig& cfg, const Keyframe& k, const OnboardSettings& s) {
  double t_s = static_cast<double>(s.min_lead_in_us) * 1e-6;
  for (int i = 0; i < 2; ++i) {
    const double accel = usteps_per_deg(cfg.axis[i]) * cfg.axis[i].max_accel_deg_s2;
    const double need = std::fabs(static_cast<double>(k.rate_usteps_s[i])) /
                        (s.accel_margin * accel);
    if (need > t_s) t_s = need;
  }
  return static_cast<std::int64_t>(std::ceil(t_s * 1e3)) * 1000;
}

// Soft limits of an axis in microsteps (ordered), rounded as positions are.
void limits_usteps(const AxisConfig& ax, double* lo, double* hi) {
  const double a = std::nearbyint(usteps_from_deg(ax, ax.min_deg));
  const double b = std::nearbyint(usteps_from_deg(ax, ax.max_deg));
  *lo = a < b ? a : b;
  *hi = a < b ? b : a;
}

// The rest keyframe reached from/to keyframe k with constant acceleration over dt_us (negative:
// a lead-in before k): position p + r dt / 2, rate 0; or the soft limit it leaves.
Result<Keyframe, LimitKind> rest_keyframe(const MountConfig& cfg, const Keyframe& k,
                                          std::int64_t dt_us) {
  Keyframe r{};
  r.t_us = k.t_us + dt_us;
  for (int i = 0; i < 2; ++i) {
    const double p = static_cast<double>(k.pos_usteps[i]) +
                     static_cast<double>(k.rate_usteps_s[i]) * static_cast<double>(dt_us) * 0.5e-6;
    double lo = 0, hi = 0;
    limits_usteps(cfg.axis[i], &lo, &hi);
    const double q = std::nearbyint(p);
    if (q < lo) return fail(LimitKind::kBelowMin);
    if (q > hi) return fail(LimitKind::kAboveMax);
    r.pos_usteps[i] = static_cast<std::int32_t>(q);
    r.rate_usteps_s[i] = 0.0f;
  }
  return r;
}

// Emission allowed at t: target at or above the minimum elevation, outside the Sun cone.
// guard_deg widens both limits, as the host planner does (planner_emission.cpp block_at).
Result<bool, sgp4::Status> emission_ok(Sky& sky, const StationRecord& st, double guard_deg,
                                       Instant t) {
  const auto l = sky.look(t);
  if (!l) return fail(l.error());
  const Vec3 u = l->unit;
  bool allowed = l->el_deg >= st.min_elevation_deg + guard_deg;
  if (allowed && st.sun_exclusion_deg > 0.0) {
    const SunPosition sun = sun_position_at(t);
    const Vec3 s = enu_km(*sky.frame, earth_rotation_at(t, sky.dut1_s), sun_teme_km(sun));
    allowed = angle_between_rad(u, s) * kRadToDeg >= st.sun_exclusion_deg + guard_deg;
  }
  return allowed;
}

// Edge between a (state sa) and b (the other state), to within tol: first instant of b's state.
Result<Instant, sgp4::Status> emission_edge(Sky& sky, const StationRecord& st, double guard_deg,
                                            Instant a, Instant b, bool sa, std::int64_t tol_us) {
  while (b - a > tol_us) {
    const Instant mid = a + (b - a) / 2;
    const auto m = emission_ok(sky, st, guard_deg, mid);
    if (!m) return fail(m.error());
    if (*m == sa) {
      a = mid;
    } else {
      b = mid;
    }
  }
  return b;
}

// Out of line: the header (~250 B) is not in the frame that is live while SGP4 runs.
[[gnu::noinline]] Result<void, PlanFormatError> begin_onboard_plan(
    PlanEncoder* enc, const ElementSet& elements, const StationRecord& station,
    const MountConfig& mount, Instant start, std::size_t keyframe_count, const PlanSink& sink) {
  PlanHeader h{};
  h.start = start;
  h.norad_id = elements.norad_id;
  h.elements_epoch = elements.epoch;
  h.station = station.station;
  h.mount = mount;
  h.refraction = station.refraction;
  h.dut1_s = station.dut1_s;
  h.time_bias_s = 0.0;
  return enc->begin(h, keyframe_count, sink);
}

// Pass 2 of the track: where the track can start and end (a lead-in from rest / a lead-out to
// rest inside the soft limits) and the first keyframe after the start outside them.
struct EndScan {
  const MountConfig* mount;
  const OnboardSettings* settings;
  const Track* tr;
  std::size_t k0 = 0;  // 0: none yet
  std::size_t k1 = 0;
  Keyframe rest_in{};
  Keyframe rest_out{};
  bool outside = false;
  std::size_t outside_k = 0;
  std::uint8_t outside_axis = 0;
  double outside_usteps = 0;
  std::int64_t outside_t_us = 0;
  static void on_keyframe(void* ctx, std::size_t k, const Keyframe& kf) {
    auto* sc = static_cast<EndScan*>(ctx);
    Keyframe f = kf;
    f.t_us = sc->tr->at(static_cast<std::ptrdiff_t>(k) - 1) - sc->tr->aos;
    if (sc->k0 == 0) {
      const auto rest = rest_keyframe(*sc->mount, f, -lead_us(*sc->mount, f, *sc->settings));
      if (!rest) return;
      sc->rest_in = *rest;
      sc->k0 = k;
    }
    for (int i = 0; i < 2 && !sc->outside; ++i) {
      double lo = 0, hi = 0;
      limits_usteps(sc->mount->axis[i], &lo, &hi);
      const auto p = static_cast<double>(f.pos_usteps[i]);
      if (p < lo || p > hi) {
        sc->outside = true;
        sc->outside_k = k;
        sc->outside_axis = static_cast<std::uint8_t>(i);
        sc->outside_usteps = p;
        sc->outside_t_us = f.t_us;
      }
    }
    if (k > sc->k0) {
      if (const auto out = rest_keyframe(*sc->mount, f, lead_us(*sc->mount, f, *sc->settings))) {
        sc->k1 = k;
        sc->rest_out = *out;
      }
    }
  }
};

// The stored keyframes verified with the host planner's segment_extrema (plan.hpp): the
// cubic's acceleration is linear in each segment, so its extrema are at the ends; rates peak at
// the ends or the vertex. At a high cadence the rounding of positions to whole microsteps alone
// gives accelerations of order 6 * 0.5 usteps / h^2 (at 10 Hz: 300 usteps/s^2 = 17 deg/s^2 on the
// reference mount). Fails with the kStoredLimit error of the first axis over a limit.
Result<void, OnboardError> verify_segment(const MountConfig& mount, const Keyframe& a,
                                          const Keyframe& b, Instant plan_start) {
  for (int i = 0; i < 2; ++i) {
    const SegmentExtrema seg = segment_extrema(a, b, i);
    const double amax = usteps_per_deg(mount.axis[i]) * mount.axis[i].max_accel_deg_s2;
    const double worst = seg.peak_accel;
    const double rmax = seg.peak_rate;
    const double vmax = usteps_per_deg(mount.axis[i]) * mount.axis[i].max_rate_deg_s;
    if (worst > amax || rmax > vmax) {
      OnboardError e = make_error(OnboardErrorCode::kStoredLimit);
      e.axis = static_cast<std::uint8_t>(i);
      e.accel = worst > amax;
      e.at = plan_start + a.t_us;
      e.value = (e.accel ? worst : rmax) / usteps_per_deg(mount.axis[i]);
      e.limit = e.accel ? mount.axis[i].max_accel_deg_s2 : mount.axis[i].max_rate_deg_s;
      return failure<void>(e);
    }
  }
  return {};
}

// Pass 3: the stored keyframes in order -- verified, encoded, and copied to the caller's array
// when there is one.
struct PlanWriter {
  const MountConfig* mount;
  const Track* tr;
  PlanEncoder* enc;
  Keyframe* kf_out;  // optional
  Instant plan_start;
  Instant track_start;
  std::int64_t lead_in = 0;
  std::size_t k0 = 0;
  std::size_t k1 = 0;
  std::size_t index = 0;  // keyframes written
  Keyframe prev{};
  bool failed = false;
  OnboardError error{};

  void put(const Keyframe& f) {
    if (failed) return;
    if (index > 0) {
      if (const auto v = verify_segment(*mount, prev, f, plan_start); !v) {
        failed = true;
        error = v.error();
        return;
      }
    }
    const auto r = enc->add(f);
    if (!r) {
      failed = true;
      error = make_error(OnboardErrorCode::kEncode);
      error.format_error = r.error();
      return;
    }
    if (kf_out != nullptr) kf_out[index] = f;
    ++index;
    prev = f;
  }
  static void on_keyframe(void* ctx, std::size_t k, const Keyframe& kf) {
    auto* w = static_cast<PlanWriter*>(ctx);
    if (k < w->k0 || k > w->k1) return;
    Keyframe f = kf;
    f.t_us = w->lead_in + (w->tr->at(static_cast<std::ptrdiff_t>(k) - 1) - w->track_start);
    w->put(f);
  }
};

struct MemorySink {
  std::uint8_t* out;
  std::size_t cap;
  std::size_t pos = 0;
  static bool write(void* ctx, const std::uint8_t* d, std::size_t n) {
    auto* m = static_cast<MemorySink*>(ctx);
    if (m->out == nullptr || n > m->cap - m->pos) return false;
    for (std::size_t i = 0; i < n; ++i) m->out[m->pos + i] = d[i];
    m->pos += n;
    return true;
  }
};

struct PlanTarget {
  Keyframe* keyframes;  // optional copy of the stored keyframes
  std::size_t keyframe_capacity;
  bool keyframes_required;
  EmissionWindow* windows;
  std::size_t window_capacity;
  const PlanSink* sink;
  PlanPatch (*patches)[2];
};

Result<OnboardResult, OnboardError> plan_impl(const ElementSet& elements,
                                              const StationRecord& station,
                                              const MountConfig& mount, Instant now,
                                              const OnboardSettings& settings,
                                              const PlanTarget& out);

}  // namespace

Result<OnboardPass, OnboardError> onboard_next_pass(const sgp4::Propagator& sat,
                                                    const StationFrame& frame,
                                                    const StationRecord& station, Instant now,
                                                    const OnboardSettings& settings,
                                                    std::uint32_t* evaluations) {
  if (const auto ok = settings_ok(settings); !ok) return settings_failure<OnboardPass>(ok.error());
  Sky sky{&sat, &frame, station.dut1_s, station.refraction};
  auto r = next_pass(sky, station, now, settings);
  if (evaluations != nullptr) *evaluations = sky.evaluations;
  return r;
}

namespace {

// Pass 1 (ranges only) and its outcome: the solution, the k*360 shift of the primary (whole
// microsteps when the shift is a whole number of them: round(x + N) == round(x) + N).
struct Solution {
  int branch = 0;
  std::int32_t turns = 0;
  double shift_deg = 0.0;
  std::int32_t shift_n = 0;
};

// The direct (first) solution. A keyhole (rate or acceleration over the planning limits) is
// refused on every mount: the second solution has the same primary rate at the culmination,
// and the host planner's corner cut / flip transition is not on the board. Where the primary
// range fits no k*360 (a cable-wrap limit narrower than the pass), the second solution
// (primary + 180, secondary mirrored over the top) may. The shift: choose_primary_turns, the
// host planner's rule (planner.hpp).
[[gnu::noinline]] Result<Solution, OnboardError> choose_solution(const Track& tr,
                                                                 const MountModel& model,
                                                                 const MountConfig& mount,
                                                                 const OnboardSettings& settings,
                                                                 Generated* g) {
  Solution sol{};
  if (!g->generate(tr, 0, 0.0, 0, settings, KeyframeOut{})) return prop_failure<Solution>(*tr.sky);
  if (g->violates) return failure<Solution>(g->violation);
  const double park = settings.has_current_position ? settings.current_axis_deg[0]
                                                    : mount.axis[0].home_deg;
  auto turns = choose_primary_turns(mount.axis[0], g->min_deg[0], g->max_deg[0], g->first_deg[0],
                                    park);
  if (!turns && settings.allow_flip && model.second_branch_allowed()) {
    const Generated direct = *g;
    if (!g->generate(tr, 1, 0.0, 0, settings, KeyframeOut{}))
      return prop_failure<Solution>(*tr.sky);
    if (g->violates) return failure<Solution>(g->violation);
    turns = choose_primary_turns(mount.axis[0], g->min_deg[0], g->max_deg[0], g->first_deg[0],
                                 park);
    sol.branch = 1;
    if (!turns) *g = direct;
  }
  if (!turns) {
    OnboardError e = make_error(OnboardErrorCode::kNoShiftFits);
    e.value = g->min_deg[0];
    e.value2 = g->max_deg[0];
    e.limit = mount.axis[0].min_deg;
    e.limit2 = mount.axis[0].max_deg;
    return failure<Solution>(e);
  }
  sol.turns = *turns;
  if (sol.turns != 0) {
    const double shift = 360.0 * sol.turns;
    const double shift_usteps = usteps_from_deg(mount.axis[0], shift);
    if (shift_usteps == std::nearbyint(shift_usteps) && std::fabs(shift_usteps) < 1e9) {
      sol.shift_n = static_cast<std::int32_t>(shift_usteps);
    } else {
      sol.shift_deg = shift;
    }
  }
  return sol;
}

// The stored plan's time line: track keyframes k0..k1 (k = 1..n are at tr.at(k - 1)) between
// a rest keyframe before (lead-in) and after (lead-out).
struct Span {
  std::size_t k0;
  std::size_t k1;
  Instant track_start;
  Instant track_end;
  std::int64_t lead_in;
  std::int64_t lead_out;
  std::size_t m;  // track keyframes
  Instant plan_start;
  std::int64_t track_end_us;
};

// Pass 2. Where a lead-in from rest (or a lead-out to rest) would leave a soft limit -- an
// elevation axis at a 0 deg threshold -- the track starts (ends) at the first (last) keyframe
// from which it does not.
[[gnu::noinline]] Result<Span, OnboardError> scan_ends(const Track& tr, const Solution& sol,
                                                       const OnboardSettings& settings,
                                                       const OnboardPass& pass, Generated* g,
                                                       EndScan* scan) {
  const MountConfig& mount = *scan->mount;
  if (!g->generate(tr, sol.branch, sol.shift_deg, sol.shift_n, settings,
                   KeyframeOut{&EndScan::on_keyframe, scan})) {
    return prop_failure<Span>(*tr.sky);
  }
  if (scan->k0 == 0 || scan->k1 == 0) {
    OnboardError e = make_error(OnboardErrorCode::kPositionLimit);
    e.axis = 1;
    e.at = pass.tca;
    e.value = g->min_deg[1];
    e.limit = mount.axis[1].min_deg;
    e.limit2 = mount.axis[1].max_deg;
    return failure<Span>(e);
  }
  if (scan->outside && scan->outside_k <= scan->k1) {
    const std::uint8_t i = scan->outside_axis;
    OnboardError e = make_error(OnboardErrorCode::kPositionLimit);
    e.axis = i;
    e.at = pass.aos + scan->outside_t_us;
    e.value = deg_from_usteps(mount.axis[i], scan->outside_usteps);
    e.limit = mount.axis[i].min_deg;
    e.limit2 = mount.axis[i].max_deg;
    return failure<Span>(e);
  }
  Span sp{};
  sp.k0 = scan->k0;
  sp.k1 = scan->k1;
  sp.track_start = tr.at(static_cast<std::ptrdiff_t>(sp.k0) - 1);
  sp.track_end = tr.at(static_cast<std::ptrdiff_t>(sp.k1) - 1);
  sp.lead_in = (sp.track_start - pass.aos) - scan->rest_in.t_us;
  sp.lead_out = scan->rest_out.t_us - (sp.track_end - pass.aos);
  sp.m = sp.k1 - sp.k0 + 1;
  sp.plan_start = sp.track_start - sp.lead_in;
  sp.track_end_us = sp.lead_in + (sp.track_end - sp.track_start);
  return sp;
}

// Pass 3: the stored keyframes -- rest, track k0..k1, rest -- verified and encoded in order.
[[gnu::noinline]] Result<void, OnboardError> write_keyframes(const Track& tr, const Solution& sol,
                                                             const OnboardSettings& settings,
                                                             const Span& sp, const EndScan& scan,
                                                             Keyframe* kf_out, PlanEncoder* enc,
                                                             Generated* g) {
  PlanWriter w{scan.mount, &tr, enc, kf_out, sp.plan_start, sp.track_start};
  w.lead_in = sp.lead_in;
  w.k0 = sp.k0;
  w.k1 = sp.k1;
  Keyframe rest = scan.rest_in;
  rest.t_us = 0;
  w.put(rest);
  if (!g->generate(tr, sol.branch, sol.shift_deg, sol.shift_n, settings,
                   KeyframeOut{&PlanWriter::on_keyframe, &w})) {
    return prop_failure<void>(*tr.sky);
  }
  rest = scan.rest_out;
  rest.t_us = sp.track_end_us + sp.lead_out;
  w.put(rest);
  if (w.failed) return failure<void>(w.error);
  return {};
}

template <class T>
[[gnu::noinline]] Result<T, OnboardError> window_capacity_failure(std::size_t capacity) {
  OnboardError e = make_error(OnboardErrorCode::kWindowCapacity);
  e.needed = capacity;
  return failure<T>(e);
}

// Emission windows over the track keyframes, edges bisected. Guard: how far the beam can move
// within the edge tolerance (the faster axis at its full rate) -- the host planner's rule with
// its grid. Returns the number of windows.
[[gnu::noinline]] Result<std::size_t, OnboardError> emission_windows(
    Sky& sky, const StationRecord& station, const MountConfig& mount,
    const OnboardSettings& settings, const Track& tr, const Span& sp, const PlanTarget& out) {
  const double guard_deg = (mount.axis[0].max_rate_deg_s > mount.axis[1].max_rate_deg_s
                                ? mount.axis[0].max_rate_deg_s
                                : mount.axis[1].max_rate_deg_s) *
                           static_cast<double>(settings.edge_tolerance_us) * 1e-6;
  std::size_t nw = 0;
  bool open = false;
  Instant win_start{};
  bool prev_ok = false;
  Instant prev_t{};
  for (std::size_t k = 0; k < sp.m; ++k) {
    const Instant t = tr.at(static_cast<std::ptrdiff_t>(sp.k0 + k) - 1);
    const auto allowed = emission_ok(sky, station, guard_deg, t);
    if (!allowed) return prop_failure<std::size_t>(sky);
    const bool ok = *allowed;
    if (k > 0 && ok != prev_ok) {
      const auto found = emission_edge(sky, station, guard_deg, prev_t, t, prev_ok,
                                       settings.edge_tolerance_us);
      if (!found) return prop_failure<std::size_t>(sky);
      const Instant edge = *found;
      if (ok) {
        open = true;
        win_start = edge;
      } else if (open) {
        if (nw >= out.window_capacity || out.windows == nullptr) {
          return window_capacity_failure<std::size_t>(out.window_capacity);
        }
        out.windows[nw++] = EmissionWindow{win_start - sp.plan_start, edge - sp.plan_start};
        open = false;
      }
    } else if (k == 0 && ok) {
      open = true;
      win_start = t;
    }
    prev_ok = ok;
    prev_t = t;
  }
  if (open && sp.track_end > win_start) {
    if (nw >= out.window_capacity || out.windows == nullptr) {
      return window_capacity_failure<std::size_t>(out.window_capacity);
    }
    out.windows[nw++] = EmissionWindow{win_start - sp.plan_start, sp.track_end_us};
  }
  return nw;
}

template <class T>
[[gnu::noinline]] Result<T, OnboardError> encode_failure(const PlanFormatError& f) {
  OnboardError e = make_error(OnboardErrorCode::kEncode);
  e.format_error = f;
  return failure<T>(e);
}

Result<OnboardResult, OnboardError> plan_impl(const ElementSet& elements,
                                              const StationRecord& station,
                                              const MountConfig& mount, Instant now,
                                              const OnboardSettings& settings,
                                              const PlanTarget& out) {
  OnboardError e{};
  if (const auto ok = settings_ok(settings); !ok)
    return settings_failure<OnboardResult>(ok.error());
  const auto sat = sgp4::Propagator::create(elements);
  if (!sat) {
    e = make_error(OnboardErrorCode::kElements);
    e.init_error = sat.error();
    return failure<OnboardResult>(e);
  }
  const auto frame = make_station_frame(station.station);
  if (!frame) {
    e = make_error(OnboardErrorCode::kStation);
    e.station_error = frame.error();
    return failure<OnboardResult>(e);
  }
  const auto model = MountModel::create(mount, station.station.lat_deg);
  if (!model) {
    e = make_error(OnboardErrorCode::kMount);
    e.mount_error = model.error();
    return failure<OnboardResult>(e);
  }
  Sky sky{&*sat, &*frame, station.dut1_s, station.refraction};
  const auto pass = next_pass(sky, station, now, settings);
  if (!pass) return failure<OnboardResult>(pass.error());
  const std::int64_t h = settings.keyframe_step_us;
  const std::int64_t span = pass->los - pass->aos;
  Track tr{&sky,      &*model, pass->aos,
           pass->los, h,       static_cast<std::size_t>((span + h - 1) / h) + 1};
  const std::size_t needed = tr.n + 2;
  if (out.keyframes_required && (out.keyframes == nullptr || out.keyframe_capacity < needed)) {
    e = make_error(OnboardErrorCode::kKeyframeCapacity);
    e.needed = needed;
    return failure<OnboardResult>(e);
  }
  Generated g{};
  const auto sol = choose_solution(tr, *model, mount, settings, &g);
  if (!sol) return failure<OnboardResult>(sol.error());
  EndScan scan{&mount, &settings, &tr};
  const auto sp = scan_ends(tr, *sol, settings, *pass, &g, &scan);
  if (!sp) return failure<OnboardResult>(sp.error());
  PlanEncoder enc;
  if (const auto b = begin_onboard_plan(&enc, elements, station, mount, sp->plan_start, sp->m + 2,
                                        *out.sink);
      !b) {
    return encode_failure<OnboardResult>(b.error());
  }
  if (const auto w = write_keyframes(tr, *sol, settings, *sp, scan, out.keyframes, &enc, &g); !w) {
    return failure<OnboardResult>(w.error());
  }
  const auto nw = emission_windows(sky, station, mount, settings, tr, *sp, out);
  if (!nw) return failure<OnboardResult>(nw.error());
  // The end of the native plan (WIND, CRCs, trailer); the caller applies the two patches.
  const auto bytes = enc.finish(out.windows, *nw, *out.patches);
  if (!bytes) return encode_failure<OnboardResult>(bytes.error());
  OnboardResult res{};
  res.pass = *pass;
  res.start = sp->plan_start;
  res.track_start_us = sp->lead_in;
  res.track_end_us = sp->track_end_us;
  res.end_us = sp->track_end_us + sp->lead_out;
  res.keyframe_count = sp->m + 2;
  res.window_count = *nw;
  res.solution = sol->branch;
  res.turns = sol->turns;
  for (int i = 0; i < 2; ++i) {
    res.peak_rate_deg_s[i] = g.peak_rate[i];
    res.peak_accel_deg_s2[i] = g.peak_accel[i];
  }
  res.plan_bytes = *bytes;
  res.evaluations = sky.evaluations;
  return res;
}
}  // namespace

Result<OnboardResult, OnboardError> plan_onboard(const ElementSet& elements,
                                                 const StationRecord& station,
                                                 const MountConfig& mount, Instant now,
                                                 const OnboardSettings& settings,
                                                 const OnboardBuffers& buffers) {
  MemorySink mem{buffers.plan, buffers.plan == nullptr ? 0 : buffers.plan_capacity};
  PlanSink sink;
  sink.write = &MemorySink::write;
  sink.ctx = &mem;
  PlanPatch patches[2];
  const PlanTarget t{buffers.keyframes, buffers.keyframe_capacity, true,
                     buffers.windows,   buffers.window_capacity,   &sink,
                     &patches};
  auto r = plan_impl(elements, station, mount, now, settings, t);
  if (!r) return r;
  for (const PlanPatch& p : patches) {
    for (std::size_t i = 0; i < 4; ++i) buffers.plan[p.offset + i] = p.bytes[i];
  }
  return r;
}

Result<OnboardResult, OnboardError> plan_onboard_stream(const ElementSet& elements,
                                                        const StationRecord& station,
                                                        const MountConfig& mount, Instant now,
                                                        const OnboardSettings& settings,
                                                        OnboardStreamOutput* out) {
  const PlanTarget t{nullptr,      0, false, out->windows, out->window_capacity, &out->sink,
                     &out->patches};
  return plan_impl(elements, station, mount, now, settings, t);
}

const char* to_string(OnboardErrorCode c) {
  switch (c) {
    case OnboardErrorCode::kElements: return "elements: SGP4 cannot initialise";
    case OnboardErrorCode::kStation: return "station invalid";
    case OnboardErrorCode::kMount: return "mount invalid";
    case OnboardErrorCode::kSettings: return "setting out of range";
    case OnboardErrorCode::kPropagation: return "SGP4 failed";
    case OnboardErrorCode::kNoPass: return "no pass above the minimum elevation in the search span";
    case OnboardErrorCode::kKeyhole: return "keyhole: the track exceeds an axis limit";
    case OnboardErrorCode::kPositionLimit: return "axis position outside its soft limits";
    case OnboardErrorCode::kNoShiftFits: return "no k*360 shift of the primary fits its limits";
    case OnboardErrorCode::kStoredLimit: return "stored keyframes exceed an axis limit";
    case OnboardErrorCode::kKeyframeCapacity: return "keyframe buffer too small";
    case OnboardErrorCode::kWindowCapacity: return "window buffer too small";
    case OnboardErrorCode::kEncode: return "plan encoder refused";
  }
  return "?";
}

std::size_t describe(const OnboardError& e, char* out, std::size_t cap) {
  TextWriter w{out, cap};
  w.put(to_string(e.code));
  switch (e.code) {
    case OnboardErrorCode::kKeyhole:
    case OnboardErrorCode::kStoredLimit:
      w.put(": axis ").put_uint(e.axis).put(e.accel ? " needs accel " : " needs rate ");
      w.put_int(static_cast<std::int64_t>(std::nearbyint(e.value * 1000.0))).put(" mdeg/s");
      w.put(e.accel ? "^2 > " : " > ")
          .put_int(static_cast<std::int64_t>(std::nearbyint(e.limit * 1000.0)));
      w.put(" at utc_us ").put_int(e.at.utc_us);
      break;
    case OnboardErrorCode::kPositionLimit:
    case OnboardErrorCode::kNoShiftFits:
      w.put(": axis ").put_uint(e.axis).put(" mdeg ").put_int(
          static_cast<std::int64_t>(std::nearbyint(e.value * 1000.0)));
      break;
    case OnboardErrorCode::kKeyframeCapacity: w.put(": needs ").put_uint(e.needed); break;
    case OnboardErrorCode::kPropagation:
      w.put(": ").put(sgp4::to_string(e.status)).put(" at utc_us ").put_int(e.at.utc_us);
      break;
    case OnboardErrorCode::kEncode: w.put(": ").put(to_string(e.format_error.code)); break;
    default: break;
  }
  return w.size();
}

}  // namespace lazo
