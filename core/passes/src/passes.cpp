// Pass finder and generic search. See passes.hpp and docs/passes.md (the bounds used below are
// derived there, section 3).
#include "lazo/passes/passes.hpp"

#include <cmath>

#include "lazo/base/text.hpp"

namespace lazo {

// ---- Names ----------------------------------------------------------------------------------

namespace search {
const char* to_string(SearchError e) {
  switch (e) {
    case SearchError::kInvalidArgument: return "invalid search argument";
    case SearchError::kEvaluation: return "the function could not be evaluated";
    case SearchError::kNotBracketed: return "no sign change between the two samples";
    case SearchError::kNoConvergence: return "the refinement did not converge";
  }
  return "unknown search error";
}
const char* to_string(EvaluationError e) {
  switch (e) {
    case EvaluationError::kFailed: return "the function failed";
    case EvaluationError::kNonFinite: return "the function's value is not finite";
  }
  return "unknown evaluation error";
}
std::size_t describe(const SearchFailure& e, char* out, std::size_t cap) {
  TextWriter w(out, cap);
  w.put(to_string(e.code)).put(" at ");
  put_iso8601(w, e.at, 3);
  return w.size();
}
const char* to_string(EventKind k) {
  switch (k) {
    case EventKind::kWindowStart: return "window start";
    case EventKind::kRising: return "rising";
    case EventKind::kFalling: return "falling";
    case EventKind::kMaximum: return "maximum";
    case EventKind::kMinimum: return "minimum";
    case EventKind::kWindowEnd: return "window end";
  }
  return "unknown event";
}
}  // namespace search

const char* to_string(WindowKind k) {
  switch (k) {
    case WindowKind::kNeverAbove: return "never above";
    case WindowKind::kPasses: return "passes";
    case WindowKind::kAlwaysAbove: return "always above";
  }
  return "unknown";
}

const char* to_string(PassErrorCode c) {
  switch (c) {
    case PassErrorCode::kInvalidWindow: return "the window is empty (to <= from)";
    case PassErrorCode::kInvalidSettings: return "pass settings out of range";
    case PassErrorCode::kPropagation: return "SGP4 failed inside the window";
    case PassErrorCode::kBufferFull: return "more passes than the buffer holds";
    case PassErrorCode::kCancelled: return "cancelled by the progress callback";
    case PassErrorCode::kSearch: return "the numerical search failed";
    case PassErrorCode::kNoSatellites: return "no satellites given";
  }
  return "unknown pass error";
}

std::size_t describe(const PassError& e, char* out, std::size_t cap) {
  TextWriter w(out, cap);
  w.put(to_string(e.code));
  switch (e.code) {
    case PassErrorCode::kPropagation:
      w.put(": ").put(sgp4::to_string(e.status)).put(" at ");
      put_iso8601(w, e.at, 3);
      break;
    case PassErrorCode::kBufferFull:
      w.put(": ").put_uint(e.passes_written).put(" written, resume at ");
      put_iso8601(w, e.resume_at, 3);
      break;
    case PassErrorCode::kSearch:
      w.put(" at ");
      put_iso8601(w, e.at, 3);
      break;
    case PassErrorCode::kInvalidWindow:
    case PassErrorCode::kInvalidSettings:
    case PassErrorCode::kCancelled:
    case PassErrorCode::kNoSatellites: break;
  }
  return w.size();
}

namespace {

constexpr double kSecondsPerDay = 86400.0;
// Upper bound of the Earth's rotation rate (d GMST82/dt = 7.2921158553e-5 rad/s, + margin).
constexpr double kEarthRateMaxRadS = 7.2922e-5;
constexpr double kRefractionSlopeStepDeg = 1e-3;
// Elevation samples per "fast period" 2 pi / (largest angular rate) inside the visibility cone.
constexpr double kStepsPerFastPeriod = 12.0;

inline double clamp(double x, double lo, double hi) { return x < lo ? lo : (x > hi ? hi : x); }
inline double fmax2(double a, double b) { return a > b ? a : b; }
inline double fmin2(double a, double b) { return a < b ? a : b; }

// Every scan in this file runs through these type-erased references: one instantiation of the
// search templates instead of one per functor (it halves the code size on Cortex-M3).
template <class T>
search::FunctionRef function_ref(T& f) {
  return search::FunctionRef{[](void* ctx, Instant t) { return (*static_cast<T*>(ctx))(t); }, &f};
}
struct EventRef {
  bool (*fn)(void* ctx, const search::Event& e);
  void* ctx;
  bool operator()(const search::Event& e) const { return fn(ctx, e); }
};
template <class T>
EventRef event_ref(T& on) {
  return EventRef{[](void* ctx, const search::Event& e) { return (*static_cast<T*>(ctx))(e); },
                  &on};
}
struct PolicyRef {
  search::StepAdvice (*fn)(void* ctx, const search::Point& p);
  void* ctx;
  search::StepAdvice operator()(const search::Point& p) const { return fn(ctx, p); }
};
template <class T>
PolicyRef policy_ref(T& policy) {
  return PolicyRef{[](void* ctx, const search::Point& p) { return (*static_cast<T*>(ctx))(p); },
                   &policy};
}
Result<std::size_t, search::SearchFailure> run_scan(search::FunctionRef f, Instant from, Instant to,
                                                    PolicyRef policy,
                                                    const search::ScanOptions& opt,
                                                    EventRef on_event) {
  return search::scan(f, from, to, policy, opt, on_event);
}

// Everything one sample of the elevation function computes.
struct Look {
  double el_geometric_deg;
  double el_rate_deg_s;        // d(el_geometric)/dt
  double el_curvature_deg_s2;  // d2(el_geometric)/dt2 from the two-body acceleration
  double east_km;              // topocentric east and north: the azimuth, computed for events only
  double north_km;
  double range_km;
  double cos_psi;    // geocentric angle station -> satellite (visibility cone test)
  double sin_beta;   // station's angular distance from the osculating orbit plane
  double phase_rad;  // satellite's angle along its orbit from the station's projection, (-pi, pi]
  Vec3 r_teme_km;
  Vec3 v_teme_km_s;
};

Look look_of(const StationFrame& st, const Vec3& s_unit_pef, const EarthRotation& rot,
             double mu_km3_s2, const sgp4::StateTeme& state) {
  const StateVector teme{vec3_from(state.r_km), vec3_from(state.v_km_s)};
  const SkyDirection dir = sky_direction(st, rot, teme);
  const StateVector& pef = dir.pef;
  const double e = dir.enu_km.x, n = dir.enu_km.y, u = dir.enu_km.z;
  const double ed = dir.enu_rate_km_s.x, nd = dir.enu_rate_km_s.y, ud = dir.enu_rate_km_s.z;
  const double h = dir.horizontal_km;
  const double d2 = e * e + n * n + u * u;
  Look lk{};
  lk.el_geometric_deg = dir.el_geometric_deg;
  if (h > 0.0) {
    // el = atan2(u, h): el' = N / D with N = h u' - u h', D = h^2 + u^2, h' = (e e' + n n') / h;
    // el'' = (N' D - N D') / D^2 with N' = h u'' - u h'', D' = 2 (h h' + u u').
    const double hd = (e * ed + n * nd) / h;
    const double num = h * ud - u * hd;
    lk.el_rate_deg_s = num / d2 * kRadToDeg;
    // Acceleration in PEF: two-body in TEME, rotated, minus Coriolis and centrifugal terms.
    const double r2 = dot(teme.r_km, teme.r_km);
    const double r3 = r2 * std::sqrt(r2);
    const Vec3 acc_pef = teme_to_pef(rot, (-mu_km3_s2 / r3) * teme.r_km);
    const double w = rot.omega_rad_s;
    const Vec3 a_rot{acc_pef.x + 2.0 * w * pef.v_km_s.y + w * w * pef.r_km.x,
                     acc_pef.y - 2.0 * w * pef.v_km_s.x + w * w * pef.r_km.y, acc_pef.z};
    const double edd = dot(st.east, a_rot), ndd = dot(st.north, a_rot), udd = dot(st.up, a_rot);
    const double hdd = (ed * ed + nd * nd + e * edd + n * ndd - hd * hd) / h;
    const double num_d = h * udd - u * hdd;
    const double d2_d = 2.0 * (h * hd + u * ud);
    lk.el_curvature_deg_s2 = (num_d * d2 - num * d2_d) / (d2 * d2) * kRadToDeg;
  } else {
    lk.el_rate_deg_s = 0.0;
    lk.el_curvature_deg_s2 = 0.0;
  }
  lk.east_km = e;
  lk.north_km = n;
  lk.range_km = dir.range_km;
  const double r = norm(pef.r_km);
  lk.cos_psi = dot(s_unit_pef, pef.r_km) / r;
  const Vec3 hvec = cross(teme.r_km, teme.v_km_s);
  const Vec3 h_pef = teme_to_pef(rot, (1.0 / norm(hvec)) * hvec);
  lk.sin_beta = dot(s_unit_pef, h_pef);
  const Vec3 proj = s_unit_pef - lk.sin_beta * h_pef;  // the station projected on the plane
  lk.phase_rad = std::atan2(dot(h_pef, cross(proj, pef.r_km)), dot(proj, pef.r_km));
  lk.r_teme_km = teme.r_km;
  lk.v_teme_km_s = teme.v_km_s;
  return lk;
}

// f(t) = elevation - threshold, and its rate, from a Look.
search::Sample value_of(const Look& lk, const RefractionSettings& refr, double threshold_deg) {
  search::Sample s;
  if (refr.model == RefractionModel::kNone) {
    s.value = lk.el_geometric_deg - threshold_deg;
    s.rate_per_s = lk.el_rate_deg_s;
    s.curvature_per_s2 = lk.el_curvature_deg_s2;
  } else {
    const double el = lk.el_geometric_deg;
    s.value = apparent_from_geometric_deg(el, refr) - threshold_deg;
    // d(el + R(el))/d(el) = 1 + R'(el) > 0 (R is decreasing, |R'| < 1): a central difference.
    const double h = kRefractionSlopeStepDeg;
    const double slope = 1.0 + (refraction_from_geometric_deg(el + h, refr) -
                                refraction_from_geometric_deg(el - h, refr)) /
                                   (2.0 * h);
    s.rate_per_s = lk.el_rate_deg_s * slope;
    s.curvature_per_s2 = lk.el_curvature_deg_s2 * slope;  // drops el'^2 R'': approximate
  }
  return s;
}

Vec3 station_unit_pef(const StationFrame& st) { return (1.0 / norm(st.pef_km)) * st.pef_km; }

// ---- The sampler the pass finder scans ----------------------------------------------------------
// Propagates, rotates with a sidereal clock re-anchored every day (anchors at window.from + k
// days, so a value depends only on t and the window, never on the order of evaluation), and
// keeps the last few looks so that events, the step policy and the shadow search reuse them.
class PassSampler {
 public:
  PassSampler(const sgp4::Propagator& sat, const StationFrame& st, const PassSettings& s,
              Instant anchor)
      : sat_(sat),
        st_(st),
        s_unit_(station_unit_pef(st)),
        settings_(s),
        anchor_(anchor),
        mu_km3_s2_(sgp4::gravity_model(sat.gravity()).mu_km3_s2) {}

  Result<search::Sample, search::EvaluationError> operator()(Instant t) {
    const Look* lk = look(t);
    if (lk == nullptr) return fail(search::EvaluationError::kFailed);
    return value_of(*lk, settings_.refraction, settings_.min_elevation_deg);
  }

  // The look at t, from the cache or computed; nullptr when SGP4 fails (status()).
  const Look* look(Instant t) {
    if (frontier_.valid && frontier_.t == t) return &frontier_.look;
    for (std::size_t k = 0; k < kCache; ++k) {
      if (cache_[k].valid && cache_[k].t == t) return &cache_[k].look;
    }
    const auto state = sat_.propagate_at(t, &resonance_);
    ++evaluations_;
    if (!state) {
      status_ = state.error().code;
      failed_at_ = t;
      return nullptr;
    }
    Entry& e = cache_[next_];
    next_ = (next_ + 1) % kCache;
    e.valid = true;
    e.t = t;
    e.look = look_of(st_, s_unit_, rotation(t), mu_km3_s2_, *state);
    // The scan samples ahead, then refines behind: the latest sample is the one the step policy
    // asks for after the refinements, so it is kept out of the ring.
    if (!frontier_.valid || t > frontier_.t) frontier_ = e;
    return &e.look;
  }

  EarthRotation rotation(Instant t) {
    const std::int64_t rel = t - anchor_;
    std::int64_t k = (rel >= 0 ? rel + kMicrosPerDay / 2 : rel - kMicrosPerDay / 2) / kMicrosPerDay;
    if (!clock_valid_ || k != clock_day_) {
      clock_ = sidereal_clock(anchor_ + k * kMicrosPerDay, settings_.dut1_s);
      clock_day_ = k;
      clock_valid_ = true;
    }
    return earth_rotation(clock_, t);
  }

  [[nodiscard]] sgp4::Status status() const { return status_; }
  [[nodiscard]] Instant failed_at() const { return failed_at_; }
  [[nodiscard]] std::uint32_t evaluations() const { return evaluations_; }
  [[nodiscard]] const StationFrame& station() const { return st_; }
  [[nodiscard]] const PassSettings& settings() const { return settings_; }
  [[nodiscard]] const sgp4::Propagator& satellite() const { return sat_; }

 private:
  static constexpr std::size_t kCache = 16;
  struct Entry {
    bool valid = false;
    Instant t{};
    Look look{};
  };
  const sgp4::Propagator& sat_;
  const StationFrame& st_;
  Vec3 s_unit_;
  const PassSettings& settings_;
  Instant anchor_;
  double mu_km3_s2_;
  sgp4::ResonanceState resonance_{};
  SiderealClock clock_{};
  std::int64_t clock_day_ = 0;
  bool clock_valid_ = false;
  Entry cache_[kCache]{};
  Entry frontier_{};
  std::size_t next_ = 0;
  std::uint32_t evaluations_ = 0;
  sgp4::Status status_ = sgp4::Status::kOk;
  Instant failed_at_{};
};

// ---- Bounds from the orbit (docs/passes.md section 3)
// --------------------------------------------
struct Bounds {
  double psi_vis_rad;      // outside this geocentric angle the satellite is below the threshold
  double psi_rate_rad_s;   // |d psi / dt| <= this
  double beta_rate_rad_s;  // |d beta / dt| <= this (beta: station's distance from orbit plane)
  double w_min_rad_s;      // the satellite's angular rate in its plane, bounds
  double w_max_rad_s;
  double plane_rate_rad_s;  // the osculating plane's turning rate, bound
  std::int64_t step_us;     // step inside the cone: at most one extremum of elevation per step
  std::int64_t shadow_step_us;
  bool excluded;  // no pass is geometrically possible from this station
};

Bounds orbit_bounds(const sgp4::Propagator& sat, const StationFrame& st, const PassSettings& s,
                    const PassWindow& w) {
  const sgp4::detail::EpochElements& el = sat.epoch_elements();
  const sgp4::GravityModel g = sgp4::gravity_model(sat.gravity());
  const bool deep = sat.regime() == sgp4::Regime::kDeepSpace;
  const double d_from = std::fabs(static_cast<double>(w.from - sat.epoch()));
  const double d_to = std::fabs(static_cast<double>(w.to - sat.epoch()));
  const double days = fmax2(d_from, d_to) / static_cast<double>(kMicrosPerDay);
  // Margins for what the mean elements do not say about the osculating orbit over the window:
  // short-period terms (~1e-3), drag (mean motion grows), lunar-solar drift of e and i.
  const double growth = 0.01 + 2e-4 * days;
  const double e_hi = fmin2(el.e0 + 0.01 + (deep ? 5e-4 : 1e-4) * days, 0.98);
  const double n = el.n0_rad_min / 60.0;
  const double n_hi = n * (1.0 + growth);
  const double n_lo = n / (1.0 + growth);
  const double a_km = el.a0_er * g.radius_km;
  const double a_hi = a_km * (1.0 + growth);
  const double a_lo = a_km / (1.0 + growth);
  const double r_max = a_hi * (1.0 + e_hi) + 50.0;
  const double r_p = fmax2(a_lo * (1.0 - e_hi), g.radius_km);
  // Angular rate of the satellite's direction: h / r^2, largest at perigee, smallest at apogee.
  const double w_max = 1.02 * n_hi *
                       std::sqrt((1.0 + e_hi) / ((1.0 - e_hi) * (1.0 - e_hi) * (1.0 - e_hi)));
  const double w_min = n_lo * std::sqrt(1.0 - e_hi * e_hi) / ((1.0 + e_hi) * (1.0 + e_hi)) / 1.02;
  const double di = (0.3 + (deep ? 0.02 : 0.005) * days) * kDegToRad;
  const double i_lo = fmax2(el.i0_rad - di, 0.0);
  const double i_hi = fmin2(el.i0_rad + di, kPi);
  // The osculating plane turns under J2 at up to ~1.5 J2 (R/r)^2 * (angular rate); 3x that.
  const double plane_rate =
      3.0 * std::fabs(g.j2) * (g.radius_km / r_p) * (g.radius_km / r_p) * w_max + 1e-8;
  const double we = kEarthRateMaxRadS;
  auto rel = [&](double wsat) {
    return std::sqrt(fmax2(wsat * wsat + we * we - 2.0 * wsat * we * std::cos(i_hi), 0.0));
  };
  Bounds b{};
  b.psi_rate_rad_s = fmax2(rel(w_min), rel(w_max)) + plane_rate;
  const double sin_i_max = (i_lo <= 0.5 * kPi && i_hi >= 0.5 * kPi)
                               ? 1.0
                               : fmax2(std::sin(i_lo), std::sin(i_hi));
  b.beta_rate_rad_s = we * sin_i_max + plane_rate;
  b.w_min_rad_s = w_min;
  b.w_max_rad_s = w_max;
  b.plane_rate_rad_s = plane_rate;

  // The visibility cone: el_geodetic >= thr implies el_geocentric >= thr - delta (delta: angle
  // between the ellipsoid normal and the geocentric direction), and apparent >= thr implies
  // geometric >= thr - R_max. Then psi <= acos(rho cos(e) / r_max) - e.
  double thr_geo = s.min_elevation_deg;
  if (s.refraction.model != RefractionModel::kNone) {
    thr_geo -= refraction_from_geometric_deg(-90.0, s.refraction);  // the largest refraction
  }
  const double delta = angle_between_rad(st.up, st.pef_km);
  const double rho = norm(st.pef_km);
  const double e_lo = fmax2(thr_geo * kDegToRad - delta - 0.1 * kDegToRad, -89.9 * kDegToRad);
  b.psi_vis_rad = std::acos(clamp(rho * std::cos(e_lo) / r_max, -1.0, 1.0)) - e_lo;
  // Latitude: |lat_sat| <= min(i, 180 - i) and psi >= |lat_station| - |lat_sat|.
  const double lat_st = std::asin(clamp(st.pef_km.z / rho, -1.0, 1.0));
  const double i_eff = i_hi <= 0.5 * kPi ? i_hi : (i_lo >= 0.5 * kPi ? kPi - i_lo : 0.5 * kPi);
  b.excluded = b.psi_vis_rad <= 0.0 || std::fabs(lat_st) - i_eff > b.psi_vis_rad;
  // At most one extremum of elevation per step: 1/12 of the shortest "period" the fastest
  // angular rate implies (for a near-circular orbit the extrema of elevation are half an orbit
  // apart; Skyfield's find_events samples 1/20 of the mean period but needs three samples to
  // see a maximum, lazo uses the rate's sign); 1/16 for the shadow margins.
  const double fast_period_s = kTwoPi / w_max;
  b.step_us = static_cast<std::int64_t>(clamp(fast_period_s / kStepsPerFastPeriod, 10.0, 3600.0) *
                                        1e6);
  b.shadow_step_us = static_cast<std::int64_t>(clamp(fast_period_s / 16.0, 10.0, 3600.0) * 1e6);
  return b;
}

// ---- Shadow margins (the conical model of sun.hpp, as signed smooth functions) ----------------
// With a = apparent solar radius, b = apparent Earth radius, c = their separation, all seen from
// the satellite (shadow_conical's quantities): fully sunlit iff c - (a + b) >= 0; umbra iff
// c - (b - a) <= 0. Rates from the satellite velocity (the Sun's own motion, 2e-7 rad/s against
// >= 7e-5 rad/s, is neglected in the rate only; values are exact).
// The Sun's geocentric vector (TEME, km) interpolated linearly between nodes kSunNodeUs apart,
// anchored at the start of a pass. The chord of the Sun's apparent path (~2e-7 rad/s) departs
// from it by at most (2e-7 * 1800)^2 / 8 = 1.6e-8 rad, i.e. a shadow boundary moves by ~15 us
// for a LEO (the Meeus series itself is good to 1.7e-4 rad); two Sun evaluations per LEO pass
// instead of one per shadow sample.
class SunTrack {
 public:
  explicit SunTrack(Instant t0) : t0_(t0) {}
  Vec3 at(Instant t) {
    const std::int64_t rel = t - t0_;
    const std::int64_t k = rel >= 0 ? rel / kSunNodeUs : -((-rel + kSunNodeUs - 1) / kSunNodeUs);
    if (!valid_ || k != k_) {
      if (valid_ && k == k_ + 1) {
        s0_ = s1_;
      } else {
        s0_ = sun_teme_km(sun_position_at(t0_ + k * kSunNodeUs));
      }
      s1_ = sun_teme_km(sun_position_at(t0_ + (k + 1) * kSunNodeUs));
      k_ = k;
      valid_ = true;
    }
    const double f = static_cast<double>(rel - k * kSunNodeUs) / static_cast<double>(kSunNodeUs);
    return s0_ + f * (s1_ - s0_);
  }

 private:
  static constexpr std::int64_t kSunNodeUs = 1800 * kMicrosPerSecond;
  Instant t0_;
  std::int64_t k_ = 0;
  bool valid_ = false;
  Vec3 s0_{}, s1_{};
};

class ShadowMargin {
 public:
  ShadowMargin(PassSampler& sampler, SunTrack& sun, bool umbra)
      : sampler_(sampler), sun_(sun), umbra_(umbra) {}
  Result<search::Sample, search::EvaluationError> operator()(Instant t) {
    const Look* lk = sampler_.look(t);
    if (lk == nullptr) return fail(search::EvaluationError::kFailed);
    const Vec3 sun = sun_.at(t);
    const Vec3 r = lk->r_teme_km;
    const Vec3 v = lk->v_teme_km_s;
    const ShadowDisks disks = shadow_disks(r, sun);
    search::Sample out{};
    if (disks.inside_earth) {
      out.value = -1.0;
      out.rate_per_s = 0.0;
      return out;
    }
    const double a = disks.sun_rad;
    const double b = disks.earth_rad;
    const double c = disks.separation_rad;
    out.value = umbra_ ? c - (b - a) : c - (a + b);
    // Rates: x = -r (to the Earth's centre), y = sun - r (to the Sun's).
    const double rn = norm(r);
    const Vec3 y = sun - r;
    const double yn = norm(y);
    const Vec3 x = (-1.0) * r;
    const double rdot = dot(r, v) / rn;
    const double bdot = -kEarthShadowRadiusKm * rdot /
                        (rn * std::sqrt(rn * rn - kEarthShadowRadiusKm * kEarthShadowRadiusKm));
    const Vec3 ydot = (-1.0) * v;
    const double yndot = dot(y, ydot) / yn;
    const double adot = -kSunRadiusKm * yndot /
                        (yn * std::sqrt(yn * yn - kSunRadiusKm * kSunRadiusKm));
    const Vec3 u = (1.0 / rn) * x;
    const Vec3 wv = (1.0 / yn) * y;
    const Vec3 xdot = (-1.0) * v;
    const Vec3 udot = (1.0 / rn) * (xdot - dot(u, xdot) * u);
    const Vec3 wdot = (1.0 / yn) * (ydot - dot(wv, ydot) * wv);
    const double sin_c = std::sin(c);
    double cdot = search::kUnknownRate;
    if (sin_c > 1e-9) cdot = -(dot(udot, wv) + dot(u, wdot)) / sin_c;
    out.rate_per_s = umbra_ ? cdot - (bdot - adot) : cdot - (adot + bdot);
    return out;
  }

 private:
  PassSampler& sampler_;
  SunTrack& sun_;
  bool umbra_;
};

struct ShadowSet {
  std::uint8_t count = 0;
  bool truncated = false;
  ShadowInterval iv[kMaxShadowIntervals]{};
};

Result<ShadowSet, search::SearchFailure> shadow_intervals(PassSampler& sampler, const Bounds& b,
                                                          Instant aos, Instant los,
                                                          std::int64_t tol_us) {
  ShadowSet res;
  if (!(aos < los)) return res;
  search::ScanOptions opt;
  opt.tolerance_us = tol_us;
  opt.report_maxima = false;
  opt.report_minima = false;
  SunTrack sun(aos);
  ShadowMargin penumbra(sampler, sun, false);
  bool open = false;
  ShadowInterval cur{};
  auto on_pen = [&](const search::Event& e) -> bool {
    switch (e.kind) {
      case search::EventKind::kWindowStart:
        if (e.at.s.value < 0.0) {
          open = true;
          cur = ShadowInterval{};
          cur.enter = e.at.t;
          cur.starts_at_aos = true;
        }
        break;
      case search::EventKind::kFalling:
        open = true;
        cur = ShadowInterval{};
        cur.enter = e.at.t;
        break;
      case search::EventKind::kRising:
      case search::EventKind::kWindowEnd:
        if (open) {
          cur.exit = e.at.t;
          cur.ends_at_los = e.kind == search::EventKind::kWindowEnd;
          if (res.count < kMaxShadowIntervals) {
            res.iv[res.count++] = cur;
          } else {
            res.truncated = true;
          }
          open = false;
        }
        break;
      default: break;
    }
    return true;
  };
  search::FixedStep step{b.shadow_step_us};
  const auto sr = run_scan(function_ref(penumbra), aos, los, policy_ref(step), opt,
                           event_ref(on_pen));
  if (!sr) return fail(sr.error());
  // The umbra inside each interval.
  ShadowMargin umbra(sampler, sun, true);
  for (std::uint8_t k = 0; k < res.count; ++k) {
    ShadowInterval& iv = res.iv[k];
    if (!(iv.enter < iv.exit)) continue;
    bool in_umbra = false;
    auto on_umb = [&](const search::Event& e) -> bool {
      switch (e.kind) {
        case search::EventKind::kWindowStart:
          if (e.at.s.value < 0.0) {
            in_umbra = true;
            iv.has_umbra = true;
            iv.umbra_enter = e.at.t;
          }
          break;
        case search::EventKind::kFalling:
          if (!iv.has_umbra) iv.umbra_enter = e.at.t;
          iv.has_umbra = true;
          in_umbra = true;
          break;
        case search::EventKind::kRising:
        case search::EventKind::kWindowEnd:
          if (in_umbra) {
            iv.umbra_exit = e.at.t;
            in_umbra = false;
          }
          break;
        default: break;
      }
      return true;
    };
    const auto ur = run_scan(function_ref(umbra), iv.enter, iv.exit, policy_ref(step), opt,
                             event_ref(on_umb));
    if (!ur) return fail(ur.error());
  }
  return res;
}

// ---- Validation ---------------------------------------------------------------------------------
bool settings_valid(const PassSettings& s) {
  if (!std::isfinite(s.min_elevation_deg) || s.min_elevation_deg < -89.0 ||
      s.min_elevation_deg > 89.9) {
    return false;
  }
  if (s.tolerance_us < 1 || s.tolerance_us > 100'000) return false;
  if (!std::isfinite(s.dut1_s) || std::fabs(s.dut1_s) > 1.0) return false;
  if (!std::isfinite(s.max_sun_elevation_deg) || s.max_sun_elevation_deg < -90.0 ||
      s.max_sun_elevation_deg > 90.0) {
    return false;
  }
  if (s.refraction.model == RefractionModel::kCustom) {
    if (!refraction_custom(s.refraction.pressure_hpa, s.refraction.temperature_c).has_value()) {
      return false;
    }
  } else if (s.refraction.model != RefractionModel::kNone &&
             s.refraction.model != RefractionModel::kStandard) {
    return false;
  }
  switch (s.lighting) {
    case LightingFilter::kAny:
    case LightingFilter::kSunlit:
    case LightingFilter::kEclipsed: break;
    default: return false;
  }
  return true;
}

PassEvent event_of(const Look& lk, Instant t, const RefractionSettings& refr) {
  PassEvent e{};
  e.t = t;
  e.az_deg = azimuth_deg(lk.east_km, lk.north_km);
  e.el_geometric_deg = lk.el_geometric_deg;
  e.el_apparent_deg = refr.model == RefractionModel::kNone
                          ? lk.el_geometric_deg
                          : apparent_from_geometric_deg(lk.el_geometric_deg, refr);
  e.range_km = lk.range_km;
  return e;
}

// ---- The pass state machine over the scan's events -------------------------------------------
struct PassBuilder {
  PassSampler& sampler;
  const Bounds& bounds;
  const PassSettings& settings;
  PassSink sink;
  PassSummary& summary;

  bool in_pass = false;
  bool start_flag = false;
  search::Point aos{};
  search::Point best{};
  Look aos_look{};
  Look best_look{};
  bool best_is_edge = false;
  std::size_t found = 0;
  bool first_always_above = false;
  // Failure inside an event handler (the scan is stopped, the error reported afterwards).
  bool failed = false;
  PassError error{};

  // The look at t, or kPropagation (also recorded in failed / error for after the scan).
  Result<Look, PassErrorCode> look_at(Instant t) {
    const Look* lk = sampler.look(t);
    if (lk == nullptr) {
      failed = true;
      error = PassError{PassErrorCode::kPropagation, sampler.status(), sampler.failed_at(), 0, {}};
      return fail(PassErrorCode::kPropagation);
    }
    return *lk;
  }

  bool begin(const search::Point& p, bool at_window_start) {
    in_pass = true;
    start_flag = at_window_start;
    aos = p;
    best = p;
    best_is_edge = at_window_start;
    const auto l = look_at(p.t);
    if (!l) return false;
    aos_look = *l;
    best_look = aos_look;
    return true;
  }

  bool new_best(const search::Point& p, bool edge) {
    best = p;
    best_is_edge = edge;
    const auto l = look_at(p.t);
    if (!l) return false;
    best_look = *l;
    return true;
  }

  // Completes the pass ending at `end`; returns false to stop the scan.
  bool finish(const search::Point& end, bool at_window_end) {
    in_pass = false;
    ++found;
    Pass p{};
    p.starts_before_window = start_flag;
    p.ends_after_window = at_window_end;
    p.culmination_at_window_edge = best_is_edge;
    if (found == 1) first_always_above = start_flag && at_window_end;
    const auto l = look_at(end.t);
    if (!l) return false;
    const Look& end_look = *l;
    p.aos = event_of(aos_look, aos.t, settings.refraction);
    p.tca = event_of(best_look, best.t, settings.refraction);
    p.los = event_of(end_look, end.t, settings.refraction);
    p.duration_s = search::detail::to_s(end.t - aos.t);
    p.sun_elevation_at_tca_deg = std::numeric_limits<double>::quiet_NaN();
    p.illumination_at_tca = Illumination::kSunlit;
    p.sunlit_fraction_at_tca = std::numeric_limits<double>::quiet_NaN();
    const bool darkness = settings.max_sun_elevation_deg < 90.0;
    const bool lighting = settings.lighting != LightingFilter::kAny;
    if (settings.compute_lighting || darkness || lighting) {
      const SunPosition sun = sun_position_at(best.t);
      const EarthRotation rot = sampler.rotation(best.t);
      p.sun_elevation_at_tca_deg = sun_az_el(sampler.station(), rot, sun).el_geometric_deg;
      const Shadow sh = shadow_conical(best_look.r_teme_km, sun_teme_km(sun));
      p.illumination_at_tca = sh.state;
      p.sunlit_fraction_at_tca = sh.sunlit_fraction;
      if (settings.compute_lighting || lighting) {
        const auto sr = shadow_intervals(sampler, bounds, aos.t, end.t, settings.tolerance_us);
        if (!sr) {
          failed = true;
          error = PassError{sampler.status() != sgp4::Status::kOk ? PassErrorCode::kPropagation
                                                                  : PassErrorCode::kSearch,
                            sampler.status(),
                            sr.error().at,
                            0,
                            {}};
          return false;
        }
        p.shadow_count = sr->count;
        p.shadow_truncated = sr->truncated;
        for (std::uint8_t k = 0; k < sr->count; ++k) p.shadow[k] = sr->iv[k];
      }
    }
    // Filters.
    bool keep = true;
    if (darkness && !(p.sun_elevation_at_tca_deg <= settings.max_sun_elevation_deg)) keep = false;
    if (settings.lighting == LightingFilter::kSunlit) {
      // Not sunlit at any time only if one shadow interval covers the whole pass.
      const bool all_dark = p.shadow_count == 1 && p.shadow[0].starts_at_aos &&
                            p.shadow[0].ends_at_los;
      if (all_dark) keep = false;
    } else if (settings.lighting == LightingFilter::kEclipsed) {
      bool umbra = false;
      for (std::uint8_t k = 0; k < p.shadow_count; ++k) umbra = umbra || p.shadow[k].has_umbra;
      if (!umbra) keep = false;
    }
    if (keep && settings.accept.fn != nullptr &&
        !settings.accept.fn(settings.accept.ctx, sampler.satellite(), p))
      keep = false;
    if (!keep) {
      ++summary.filtered_out;
      return true;
    }
    ++summary.count;
    if (sink.fn != nullptr && !sink.fn(sink.ctx, p)) {
      summary.stopped = true;
      return false;
    }
    return true;
  }

  bool on_event(const search::Event& e) {
    switch (e.kind) {
      case search::EventKind::kWindowStart:
        if (e.at.s.value >= 0.0) return begin(e.at, true);
        return true;
      case search::EventKind::kRising:
        if (!in_pass) return begin(e.at, false);
        return true;
      case search::EventKind::kMaximum:
        if (in_pass && e.at.s.value > best.s.value) return new_best(e.at, false);
        return true;
      case search::EventKind::kFalling:
        if (in_pass) return finish(e.at, false);
        return true;
      case search::EventKind::kWindowEnd:
        if (in_pass) {
          if (e.at.s.value > best.s.value && !new_best(e.at, true)) return false;
          return finish(e.at, true);
        }
        return true;
      case search::EventKind::kMinimum: return true;
    }
    return true;
  }
};

struct PassPolicy {
  PassSampler& sampler;
  const Bounds& b;
  const PassBuilder& builder;
  Instant latest_aos;

  search::StepAdvice operator()(const search::Point& p) {
    if (!builder.in_pass && p.t > latest_aos) return search::StepAdvice{1, false, true};
    const Look* lk = sampler.look(p.t);  // a cache hit: p was just sampled
    if (lk == nullptr) return search::StepAdvice{b.step_us, false, false};
    const double psi = std::acos(clamp(lk->cos_psi, -1.0, 1.0));
    const double beta = std::asin(clamp(std::fabs(lk->sin_beta), 0.0, 1.0));
    double skip_s = fmax2((psi - b.psi_vis_rad) / b.psi_rate_rad_s,
                          (beta - b.psi_vis_rad) / b.beta_rate_rad_s);
    // Along the orbit: visible needs |phase| <= psi_vis (cos psi = cos beta cos phase). When the
    // phase surely keeps increasing, the satellite must first cover the phase gap.
    const double phi = lk->phase_rad;
    if (std::fabs(phi) > b.psi_vis_rad) {
      const double horizon_s = kTwoPi / b.w_max_rad_s;  // no phase skip is longer than this
      const double beta_max = beta + b.beta_rate_rad_s * horizon_s;
      if (beta_max < 1.3) {  // ~75 deg: the station's projection on the plane is well defined
        const double proj_rate = (kEarthRateMaxRadS + 2.0 * b.plane_rate_rad_s) /
                                     std::cos(beta_max) +
                                 2.0 * b.plane_rate_rad_s;
        if (b.w_min_rad_s - proj_rate > 0.0) {
          const double gap = phi > 0.0 ? kTwoPi - b.psi_vis_rad - phi : -b.psi_vis_rad - phi;
          skip_s = fmax2(skip_s, gap / (b.w_max_rad_s + proj_rate));
        }
      }
    }
    const double skip_us = skip_s * 1e6;
    if (skip_us >= static_cast<double>(b.step_us)) {
      // Certified: the satellite cannot enter the visibility cone within skip_s.
      const double capped = fmin2(skip_us, 9.0e15);
      return search::StepAdvice{static_cast<std::int64_t>(capped), true, false};
    }
    return search::StepAdvice{b.step_us, false, false};
  }
};

}  // namespace

// ---- ElevationFunction ------------------------------------------------------------------------

Result<search::Sample, search::EvaluationError> ElevationFunction::operator()(Instant t) const {
  const auto state = sat_->propagate_at(t);
  if (!state) return fail(search::EvaluationError::kFailed);
  const Look lk = look_of(*station_, station_unit_pef(*station_), earth_rotation_at(t, dut1_s_),
                          sgp4::gravity_model(sat_->gravity()).mu_km3_s2, *state);
  return value_of(lk, refraction_, threshold_deg_);
}

// ---- find_passes ------------------------------------------------------------------------------

namespace detail {

Result<PassSummary, PassError> find_passes_impl(const sgp4::Propagator& sat,
                                                const StationFrame& station,
                                                const PassWindow& window,
                                                const PassSettings& settings, PassSink sink,
                                                Instant latest_aos) {
  if (!(window.from < window.to)) {
    return fail(PassError{PassErrorCode::kInvalidWindow, sgp4::Status::kOk, window.from, 0, {}});
  }
  if (!settings_valid(settings)) {
    return fail(PassError{PassErrorCode::kInvalidSettings, sgp4::Status::kOk, window.from, 0, {}});
  }
  if (sat.regime() == sgp4::Regime::kUninitialized) {
    return fail(
        PassError{PassErrorCode::kPropagation, sgp4::Status::kUninitialized, window.from, 0, {}});
  }
  PassSummary summary;
  const Bounds bounds = orbit_bounds(sat, station, settings, window);
  if (bounds.excluded) {
    summary.excluded_by_geometry = true;
    summary.kind = WindowKind::kNeverAbove;
    return summary;
  }
  PassSampler sampler(sat, station, settings, window.from);
  PassBuilder builder{sampler, bounds, settings, sink, summary};
  PassPolicy policy{sampler, bounds, builder, latest_aos};
  search::ScanOptions opt;
  opt.tolerance_us = settings.tolerance_us;
  opt.report_maxima = true;
  opt.report_minima = false;
  auto on_event = [&](const search::Event& e) -> bool { return builder.on_event(e); };
  const auto r = run_scan(function_ref(sampler), window.from, window.to, policy_ref(policy), opt,
                          event_ref(on_event));
  summary.evaluations = sampler.evaluations();
  if (builder.failed) {
    PassError e = builder.error;
    e.passes_written = summary.count;
    return fail(e);
  }
  if (!r) {
    const bool prop = sampler.status() != sgp4::Status::kOk;
    return fail(PassError{prop ? PassErrorCode::kPropagation : PassErrorCode::kSearch,
                          sampler.status(),
                          prop ? sampler.failed_at() : r.error().at,
                          summary.count,
                          {}});
  }
  if (builder.found == 0) {
    summary.kind = WindowKind::kNeverAbove;
  } else if (builder.found == 1 && builder.first_always_above) {
    summary.kind = WindowKind::kAlwaysAbove;
  } else {
    summary.kind = WindowKind::kPasses;
  }
  return summary;
}

}  // namespace detail

namespace {
struct BufferSink {
  Pass* out;
  std::size_t capacity;
  std::size_t written = 0;
  bool overflow = false;
  Instant resume_at{};
  Instant window_from{};
};
bool buffer_sink(void* ctx, const Pass& p) {
  auto* b = static_cast<BufferSink*>(ctx);
  if (b->written < b->capacity) {
    b->out[b->written++] = p;
    return true;
  }
  b->overflow = true;
  if (b->written == 0) {
    b->resume_at = b->window_from;
  } else {
    const Instant last_los = b->out[b->written - 1].los.t;
    b->resume_at = last_los + (p.aos.t - last_los) / 2;
  }
  return false;
}
}  // namespace

Result<PassSummary, PassError> find_passes(const sgp4::Propagator& sat, const StationFrame& station,
                                           const PassWindow& window, const PassSettings& settings,
                                           Pass* out, std::size_t capacity) {
  if (out == nullptr) capacity = 0;
  BufferSink buf{out, capacity};
  buf.window_from = window.from;
  const auto r = detail::find_passes_impl(sat, station, window, settings,
                                          PassSink{&buffer_sink, &buf}, window.to);
  if (!r) {
    PassError e = r.error();
    e.passes_written = buf.written;
    return fail(e);
  }
  if (buf.overflow) {
    PassError e{PassErrorCode::kBufferFull, sgp4::Status::kOk, buf.resume_at, buf.written,
                buf.resume_at};
    return fail(e);
  }
  PassSummary s = *r;
  s.count = buf.written;
  return s;
}

// ---- The soonest pass -------------------------------------------------------------------------

namespace {
struct SoonestSink {
  Instant best_aos;
  bool include_in_progress;
  bool found = false;
  Pass pass{};
};
bool soonest_sink(void* ctx, const Pass& p) {
  auto* s = static_cast<SoonestSink*>(ctx);
  if (!s->include_in_progress && p.starts_before_window) return true;  // look further
  if (p.aos.t < s->best_aos) {
    s->found = true;
    s->pass = p;
    s->best_aos = p.aos.t;
  }
  return false;  // later passes of this satellite cannot be sooner
}
}  // namespace

Result<SoonestPass, PassError> find_soonest_pass(const sgp4::Propagator* sats, std::size_t n,
                                                 const StationFrame& station,
                                                 const PassWindow& window,
                                                 const PassSettings& settings,
                                                 const SoonestOptions& options) {
  if (sats == nullptr || n == 0) {
    return fail(PassError{PassErrorCode::kNoSatellites, sgp4::Status::kOk, window.from, 0, {}});
  }
  if (!(window.from < window.to)) {
    return fail(PassError{PassErrorCode::kInvalidWindow, sgp4::Status::kOk, window.from, 0, {}});
  }
  if (!settings_valid(settings)) {
    return fail(PassError{PassErrorCode::kInvalidSettings, sgp4::Status::kOk, window.from, 0, {}});
  }
  SoonestPass best;
  // Passes must rise no later than the best so far; a rise exactly at window.to cannot beat
  // "not found", so start one microsecond beyond.
  Instant best_aos = window.to + 1;
  for (std::size_t i = 0; i < n; ++i) {
    SoonestSink sink{best_aos, options.include_in_progress};
    const Instant latest = best_aos < window.to ? best_aos : window.to;
    const auto r = detail::find_passes_impl(sats[i], station, window, settings,
                                            PassSink{&soonest_sink, &sink}, latest);
    if (!r) {
      if (r.error().code == PassErrorCode::kPropagation) {
        if (best.satellites_failed == 0) best.first_failed_index = i;
        ++best.satellites_failed;
      } else {
        return fail(r.error());
      }
    } else if (sink.found && sink.pass.aos.t < best_aos) {
      best.found = true;
      best.satellite_index = i;
      best.pass = sink.pass;
      best_aos = sink.pass.aos.t;
    }
    if (options.progress != nullptr && !options.progress(options.progress_ctx, i + 1, n)) {
      return fail(PassError{PassErrorCode::kCancelled, sgp4::Status::kOk, window.from, 0, {}});
    }
  }
  return best;
}

}  // namespace lazo
