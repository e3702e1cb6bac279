// Pointing error budget (budget.hpp; docs/error-budget.md).
#include "lazo/executor/budget.hpp"

#include <cmath>
#include <limits>

#include "lazo/base/range.hpp"

namespace lazo::budget {
namespace {

constexpr double kInvSqrt3 = 0.57735026918962576451;
constexpr double kInvSqrt12 = 0.28867513459481288225;

double hypot2(double a, double b) { return std::sqrt(a * a + b * b); }

Vec3 unit(Vec3 v) {
  const double n = norm(v);
  return n > 0 ? (1.0 / n) * v : v;
}

}  // namespace

const char* to_string(BudgetError e) {
  switch (e) {
    case BudgetError::kNonFinite: return "a setting or the geometry is not finite";
    case BudgetError::kNegative: return "a size that must be >= 0 is negative";
    case BudgetError::kAltitudeOutsideTable:
      return "apogee outside the 200..1000 km table: give dP";
    case BudgetError::kBadRange: return "range is not positive";
    case BudgetError::kBadWindow: return "window end before start, or step <= 0";
    case BudgetError::kBufferTooSmall: return "more samples than the buffer holds";
    case BudgetError::kPropagation: return "SGP4 failed inside the window";
    case BudgetError::kMarginRange: return "margin factor outside 1..100";
  }
  return "unknown budget error";
}

const char* to_string(Verdict v) {
  switch (v) {
    case Verdict::kNegligible: return "negligible";
    case Verdict::kSmall: return "small";
    case Verdict::kComparable: return "comparable";
    case Verdict::kDominant: return "dominant";
  }
  return "unknown";
}

const char* explain(Verdict v) {
  switch (v) {
    case Verdict::kNegligible:
      return "theta_mec << dtheta: the mechanical resolution is negligible against the prediction "
             "error";
    case Verdict::kSmall:
      return "theta_mec < dtheta: the mechanics add a little to the prediction error";
    case Verdict::kComparable:
      return "theta_mec ~ dtheta: the mechanics add as much as the prediction error; finer steps "
             "would help";
    case Verdict::kDominant:
      return "theta_mec > dtheta: the steps are coarser than the prediction error; the mechanics "
             "limit the pointing";
  }
  return "unknown";
}

Verdict verdict_for(double ratio) {
  if (ratio <= 0.1) return Verdict::kNegligible;
  if (ratio <= 0.3) return Verdict::kSmall;
  if (ratio <= 1.0) return Verdict::kComparable;
  return Verdict::kDominant;
}

Result<double, BudgetError> dp_for_apogee_km(double apogee_alt_km) {
  if (!finite(apogee_alt_km)) return fail(BudgetError::kNonFinite);
  for (std::size_t i = 0; i < kAltitudeBandCount; ++i) {
    const AltitudeBand& b = kAltitudeBands[i];
    const bool last = i + 1 == kAltitudeBandCount;
    if (apogee_alt_km >= b.from_km &&
        (apogee_alt_km < b.to_km || (last && apogee_alt_km <= b.to_km)))
      return b.dp_km;
  }
  return fail(BudgetError::kAltitudeOutsideTable);
}

double clock_error_s(const ClockError& c) {
  return std::fabs(c.drift_ppm) * 1e-6 * c.since_sync_h * 3600.0 + std::fabs(c.sync_ms) * 1e-3;
}

Result<void, BudgetError> validate(const BudgetSettings& s) {
  const double v[] = {s.position.dp_km,
                      s.position.radial_km,
                      s.position.along_km,
                      s.position.cross_km,
                      s.clock.drift_ppm,
                      s.clock.since_sync_h,
                      s.clock.sync_ms,
                      s.refraction_residual_fraction,
                      s.step_az_deg,
                      s.step_el_deg,
                      s.interpolation_bound_deg,
                      s.hold_interval_s,
                      s.model_residual_deg,
                      s.margin};
  for (double x : v)
    if (!finite(x)) return fail(BudgetError::kNonFinite);
  const double nonneg[] = {
      s.position.dp_km,    s.position.radial_km, s.position.along_km,
      s.position.cross_km, s.clock.since_sync_h, s.refraction_residual_fraction,
      s.step_az_deg,       s.step_el_deg,        s.interpolation_bound_deg,
      s.hold_interval_s,   s.model_residual_deg};
  for (double x : nonneg)
    if (x < 0) return fail(BudgetError::kNegative);
  if (s.margin < 1.0 || s.margin > 100.0) return fail(BudgetError::kMarginRange);
  return {};
}

Geometry geometry(const StationFrame& station, const EarthRotation& rot, const StateVector& teme) {
  const StateVector pef = teme_to_pef(rot, teme);
  Geometry g{};
  g.los_km = pef_to_enu(station, pef.r_km - station.pef_km);
  g.vel_km_s = pef_to_enu(station, pef.v_km_s);
  const Vec3 r = unit(teme.r_km);
  const Vec3 c = unit(cross(teme.r_km, teme.v_km_s));
  const Vec3 a = cross(c, r);
  g.radial = pef_to_enu(station, teme_to_pef(rot, r));
  g.along = pef_to_enu(station, teme_to_pef(rot, a));
  g.cross = pef_to_enu(station, teme_to_pef(rot, c));
  g.speed_km_s = norm(teme.v_km_s);
  return g;
}

SkyError isotropic_rms(double dp_km, double range_km) {
  const double a = dp_km * kInvSqrt3 / range_km * kRadToDeg;
  return SkyError{a, a};
}

double worst_angle_deg(double dp_km, double range_km) {
  const double q = dp_km / range_km;
  return (q >= 1.0 ? kPi / 2 : std::asin(q)) * kRadToDeg;
}

ReferenceFormula reference_formula(double dp_km, double range_km, double h_km) {
  const double x2 = (range_km - h_km) * (range_km + h_km);
  const double x = x2 > 0 ? std::sqrt(x2) : 0.0;
  ReferenceFormula f{};
  f.el_deg = std::atan(dp_km / range_km) * kRadToDeg;
  f.az_deg = x > 0 ? std::atan(dp_km / x) * kRadToDeg : 90.0;
  return f;
}

Result<Sample, BudgetError> evaluate(Instant t, const Geometry& g, const BudgetSettings& s) {
  const auto ok = validate(s);
  if (!ok) return fail(ok.error());
  const double gv[] = {g.los_km.x, g.los_km.y, g.los_km.z, g.vel_km_s.x, g.vel_km_s.y, g.vel_km_s.z,
                       g.radial.x, g.radial.y, g.radial.z, g.along.x,    g.along.y,    g.along.z,
                       g.cross.x,  g.cross.y,  g.cross.z,  g.speed_km_s};
  for (double x : gv)
    if (!finite(x)) return fail(BudgetError::kNonFinite);
  const double d = norm(g.los_km);
  if (!(d > 0)) return fail(BudgetError::kBadRange);

  Sample out{};
  out.t = t;
  out.range_km = d;
  az_el_of_enu(g.los_km, &out.az_deg, &out.el_deg);
  const Vec3 u = (1.0 / d) * g.los_km;
  const auto [e_az, e_el] = sky_axes(u);
  const double cos_el = hypot2(u.x, u.y);
  const double to_deg = kRadToDeg / d;  // km across the line of sight -> deg

  // Angular rate of the line of sight (the transverse part of the Earth-fixed velocity).
  const double va = dot(g.vel_km_s, e_az), ve = dot(g.vel_km_s, e_el);
  out.rate_deg_s = hypot2(va, ve) * to_deg;

  // Position.
  const PositionError& p = s.position;
  double dp_total = 0;
  if (p.model == PositionModel::kIsotropic) {
    dp_total = p.dp_km;
    out.position = isotropic_rms(p.dp_km, d);
    out.position_worst_deg = worst_angle_deg(p.dp_km, d);
  } else {
    const Vec3 e[3] = {g.radial, g.along, g.cross};
    const double sg[3] = {p.radial_km, p.along_km, p.cross_km};
    double az2 = 0, el2 = 0;
    double a[3], b[3];
    for (int k = 0; k < 3; ++k) {
      a[k] = sg[k] * dot(e[k], e_az);
      b[k] = sg[k] * dot(e[k], e_el);
      az2 += a[k] * a[k];
      el2 += b[k] * b[k];
    }
    out.position = SkyError{std::sqrt(az2) * to_deg, std::sqrt(el2) * to_deg};
    // Worst corner of the +-sigma box, across the line of sight.
    double m = 0;
    for (int s1 = -1; s1 <= 1; s1 += 2) {
      for (int s2 = -1; s2 <= 1; s2 += 2) {
        const double x = a[0] + s1 * a[1] + s2 * a[2];
        const double y = b[0] + s1 * b[1] + s2 * b[2];
        const double h = hypot2(x, y);
        if (h > m) m = h;
      }
    }
    out.position_worst_deg = worst_angle_deg(m, d);
    dp_total = std::sqrt(sg[0] * sg[0] + sg[1] * sg[1] + sg[2] * sg[2]);
  }
  out.reference = reference_formula(dp_total, d, g.los_km.z);

  // Clock: the mount points where the satellite was dt ago.
  out.clock_dt_s = clock_error_s(s.clock);
  out.clock_along_km = g.speed_km_s * out.clock_dt_s;
  out.clock = SkyError{std::fabs(va) * out.clock_dt_s * to_deg,
                       std::fabs(ve) * out.clock_dt_s * to_deg};
  out.clock_deg = hypot2(out.clock.az_sky_deg, out.clock.el_deg);

  // Refraction residual (elevation only).
  out.refraction_deg = s.refraction_residual_fraction *
                       refraction_from_geometric_deg(out.el_deg, s.refraction);

  // Mechanics.
  out.mech_rms = SkyError{s.step_az_deg * kInvSqrt12 * cos_el, s.step_el_deg * kInvSqrt12};
  out.mech_worst_deg = hypot2(0.5 * s.step_az_deg * cos_el, 0.5 * s.step_el_deg);

  // Sampling / interpolation.
  out.sampling_deg = s.interpolation_bound_deg + out.rate_deg_s * s.hold_interval_s;
  out.model_deg = s.model_residual_deg;

  const double pos2 = out.position.az_sky_deg * out.position.az_sky_deg +
                      out.position.el_deg * out.position.el_deg;
  const double clk2 = out.clock_deg * out.clock_deg;
  out.prediction_rss_deg = std::sqrt(pos2 + clk2);
  out.rss_deg = std::sqrt(pos2 + clk2 + out.refraction_deg * out.refraction_deg +
                          out.mech_rms.az_sky_deg * out.mech_rms.az_sky_deg +
                          out.mech_rms.el_deg * out.mech_rms.el_deg +
                          out.sampling_deg * out.sampling_deg + out.model_deg * out.model_deg);
  out.worst_deg = out.position_worst_deg + out.clock_deg + out.refraction_deg + out.mech_worst_deg +
                  out.sampling_deg + kModelWorstFactor * out.model_deg;
  out.beam_full_angle_deg = 2.0 * s.margin * out.rss_deg;
  out.spot_diameter_km = d * out.beam_full_angle_deg * kDegToRad;
  return out;
}

std::size_t sample_count(Instant from, Instant to, std::int64_t step_us) {
  if (step_us <= 0 || to < from) return 0;
  return static_cast<std::size_t>((to - from) / step_us) + 1;
}

namespace {
Result<Sample, BudgetError> sample_at(const sgp4::Propagator& sat, const StationFrame& station,
                                      double dut1_s, Instant t, const BudgetSettings& s) {
  const auto st = sat.propagate_at(t);
  if (!st) return fail(BudgetError::kPropagation);
  const StateVector sv{vec3_from(st->r_km), vec3_from(st->v_km_s)};
  return evaluate(t, geometry(station, earth_rotation_at(t, dut1_s), sv), s);
}
}  // namespace

Result<Summary, BudgetError> evaluate_pass(const sgp4::Propagator& sat, const StationFrame& station,
                                           double dut1_s, Instant from, Instant to,
                                           std::int64_t step_us, Instant tca,
                                           const BudgetSettings& s, Sample* out,
                                           std::size_t capacity) {
  const auto ok = validate(s);
  if (!ok) return fail(ok.error());
  if (!finite(dut1_s)) return fail(BudgetError::kNonFinite);
  if (step_us <= 0 || to < from) return fail(BudgetError::kBadWindow);
  const std::size_t n = sample_count(from, to, step_us);
  if (n > capacity || out == nullptr) return fail(BudgetError::kBufferTooSmall);

  Summary sum{};
  sum.theta_mec_deg = s.step_az_deg > s.step_el_deg ? s.step_az_deg : s.step_el_deg;
  double min_pred = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < n; ++i) {
    const Instant t = from + static_cast<std::int64_t>(i) * step_us;
    const auto r = sample_at(sat, station, dut1_s, t, s);
    if (!r) return fail(r.error());
    out[i] = *r;
    const Sample& x = out[i];
    if (i == 0 || x.rss_deg > sum.max_rss_deg) {
      sum.max_rss_deg = x.rss_deg;
      sum.max_rss_index = i;
    }
    if (i == 0 || x.worst_deg > sum.max_worst_deg) {
      sum.max_worst_deg = x.worst_deg;
      sum.max_worst_index = i;
    }
    if (x.prediction_rss_deg < min_pred) {
      min_pred = x.prediction_rss_deg;
      sum.min_prediction_index = i;
    }
    if (x.reference.az_deg > sum.max_reference_az_deg)
      sum.max_reference_az_deg = x.reference.az_deg;
    if (x.beam_full_angle_deg > sum.max_beam_full_angle_deg)
      sum.max_beam_full_angle_deg = x.beam_full_angle_deg;
    if (x.spot_diameter_km > sum.max_spot_diameter_km)
      sum.max_spot_diameter_km = x.spot_diameter_km;
  }
  sum.count = n;
  const auto c = sample_at(sat, station, dut1_s, tca, s);
  if (!c) return fail(c.error());
  sum.at_tca = *c;
  if (sum.theta_mec_deg <= 0) {
    sum.mec_ratio = 0;
  } else {
    sum.mec_ratio = min_pred > 0 ? sum.theta_mec_deg / min_pred
                                 : std::numeric_limits<double>::infinity();
  }
  sum.verdict = verdict_for(sum.mec_ratio);
  return sum;
}

}  // namespace lazo::budget
