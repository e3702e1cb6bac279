// The apparent place of a star at a station (apparent.hpp has the chain and its error sizes).
#include "lazo/astro/apparent.hpp"

#include <cmath>

#include "lazo/sky/precession.hpp"
#include "lazo/sky/sun.hpp"

namespace lazo {

const char* to_string(AstroError e) {
  switch (e) {
    case AstroError::kNonFinite: return "non-finite input";
    case AstroError::kDut1Range: return "|UT1-UTC| above 200 s";
    case AstroError::kDecRange: return "declination outside -90..90 deg";
    case AstroError::kParallaxRange: return "parallax outside 0..1000 mas";
    case AstroError::kElevationRange: return "elevation outside -90..90 deg";
    case AstroError::kDateRange: return "date outside 1900..2100";
    case AstroError::kUnknownBody: return "unknown body (moon, venus, mars, jupiter, saturn)";
  }
  return "unknown astro error";
}

namespace {

constexpr double kDaysPerJulianYear = 365.25;
constexpr double kDaysPerJulianCentury = 36525.0;
constexpr double kJ2000Jd = 2451545.0;
constexpr double kSecondsPerDay = 86400.0;
// Light time for 1 au, days (IAU 2012 au, SI c).
constexpr double kAuLightTimeDays = kAstronomicalUnitKm / kSpeedOfLightKmS / kSecondsPerDay;
// Schwarzschild radius of the Sun in au: 2 GM_sun / c^2 (ERFA's SRS).
constexpr double kSunSchwarzschildAu = 1.97412574336e-8;
Vec3 unit_of(Vec3 v) { return (1.0 / norm(v)) * v; }

Vec3 unit_from_ra_dec(double ra_rad, double dec_rad) {
  const double cd = std::cos(dec_rad);
  return {cd * std::cos(ra_rad), cd * std::sin(ra_rad), std::sin(dec_rad)};
}

}  // namespace

namespace astro_detail {

Mat3 frame_bias() {
  // ICRS -> J2000 mean (IERS Conventions 2003, eq. 5.21): xi0, eta0, d-alpha0.
  return mat_mul(rot1(0.0068192 * kArcsecToRad),
                 mat_mul(rot2(-0.0166170 * kArcsecToRad), rot3(-0.01460 * kArcsecToRad)));
}

Result<AstroEpoch, AstroError> astro_epoch_steps(Instant utc, double dut1_s, const Steps& steps) {
  if (!std::isfinite(dut1_s)) return fail(AstroError::kNonFinite);
  if (std::fabs(dut1_s) > kMaxDut1S) return fail(AstroError::kDut1Range);
  if (utc < kAstroFirstInstant || utc > kAstroLastInstant) return fail(AstroError::kDateRange);
  AstroEpoch ep;
  ep.utc = utc;
  ep.dut1_s = dut1_s;
  const JulianDate tt = julian_date_tt(utc);
  ep.tt_years_j2000 = ((tt.whole - kJ2000Jd) + tt.fraction) / kDaysPerJulianYear;
  const EarthBarycentric earth = earth_barycentric(ep.tt_years_j2000);
  ep.earth_bary_au = earth.position_au;
  ep.earth_bary_v_c = (kAuLightTimeDays)*earth.velocity_au_d;
  ep.sun_distance_au = norm(earth.heliocentric_au);
  ep.sun_from_earth_unit = (-1.0 / ep.sun_distance_au) * earth.heliocentric_au;

  const double tc = tt_centuries_j2000(utc);
  const Mat3 bias = steps.frame_bias ? frame_bias() : rot3(0.0);
  Nutation80 nut = nutation80(tc);
  if (!steps.nutation) nut.dpsi_rad = nut.deps_rad = 0.0;
  const Mat3 npb = mat_mul(nutation_matrix(nut), mat_mul(precession76(tc), bias));
  // Equation of the equinoxes, IAU 1994: dpsi cos(eps) + 0.00264" sin(Om) + 0.000063" sin(2 Om),
  // Om the mean longitude of the Moon's ascending node (Meeus eq. 22.2 to first order).
  const double node = (125.04452 - 1934.136261 * tc) * kDegToRad;
  const double eqeq = nut.dpsi_rad * std::cos(nut.eps_mean_rad) +
                      (0.00264 * std::sin(node) + 0.000063 * std::sin(2.0 * node)) * kArcsecToRad;
  const JulianDate ut1 = julian_date_ut1(utc, dut1_s);
  ep.gast_rad = gmst82_rad(ut1) + eqeq;
  ep.omega_rad_s = steps.diurnal_aberration ? gmst82_rate_rad_s(ut1) : 0.0;
  ep.icrs_to_pef = mat_mul(rot3(ep.gast_rad), npb);
  return ep;
}

Vec3 space_motion(const CatalogStar& star, const AstroEpoch& epoch) {
  const double ra = star.ra_deg * kDegToRad, dec = star.dec_deg * kDegToRad;
  const Vec3 p = unit_from_ra_dec(ra, dec);
  const double sr = std::sin(ra), cr = std::cos(ra), sd = std::sin(dec), cd = std::cos(dec);
  const double mu_a = star.pm_ra_cosdec_mas_yr * 1e-3 * kArcsecToRad;  // rad/yr, on the sky
  const double mu_d = star.pm_dec_mas_yr * 1e-3 * kArcsecToRad;
  const double px_rad = star.parallax_mas * 1e-3 * kArcsecToRad;
  // Radial velocity in au/yr times the parallax (1/distance in au): the relative change of the
  // distance per year, which scales the tangential motion's share after normalisation.
  const double rv_rel = star.radial_velocity_km_s * kSecondsPerDay * kDaysPerJulianYear /
                        kAstronomicalUnitKm * px_rad;
  const Vec3 pm{-mu_a * sr - mu_d * sd * cr + rv_rel * p.x,
                mu_a * cr - mu_d * sd * sr + rv_rel * p.y, mu_d * cd + rv_rel * p.z};
  // Time of the light's departure: the epoch, less the light time across the Earth's offset
  // from the barycentre along the star (Roemer delay; ERFA pmpx's dt, < 500 s).
  const double dt_yr = epoch.tt_years_j2000 +
                       dot(p, epoch.earth_bary_au) * kAuLightTimeDays / kDaysPerJulianYear;
  return unit_of(p + dt_yr * pm - px_rad * epoch.earth_bary_au);
}

Vec3 deflect(Vec3 p, const AstroEpoch& epoch) {
  // Deflection by the Sun for a source at infinity: p += (2GM/c^2 r) (e - (p.e) p) / (1 + p.e),
  // e the unit vector Sun -> Earth; the 1 + p.e floor keeps it finite behind the Sun.
  const Vec3 e = -1.0 * epoch.sun_from_earth_unit;
  const double pe = dot(p, e);
  const double w = kSunSchwarzschildAu / epoch.sun_distance_au / std::fmax(1.0 + pe, 1e-6);
  return unit_of(p + w * (e - pe * p));
}

Vec3 aberrate(Vec3 q, Vec3 v) {
  // Special-relativistic: p' ~ bm1 q + (1 + q.v / (1 + bm1)) v, bm1 = sqrt(1 - v^2).
  const double bm1 = std::sqrt(1.0 - dot(v, v));
  const double qv = dot(q, v);
  return unit_of(bm1 * q + (1.0 + qv / (1.0 + bm1)) * v);
}

Vec3 deflect_and_aberrate(Vec3 p, const AstroEpoch& epoch) {
  return aberrate(deflect(p, epoch), epoch.earth_bary_v_c);
}

Vec3 diurnal_aberration(Vec3 p_pef, const AstroEpoch& epoch, const StationFrame& station) {
  const Vec3 v_c = (epoch.omega_rad_s / kSpeedOfLightKmS) *
                   Vec3{-station.pef_km.y, station.pef_km.x, 0.0};
  return unit_of(p_pef + v_c);
}

namespace {

Result<void, AstroError> check_place(double ra_deg, double dec_deg) {
  if (!std::isfinite(ra_deg) || !std::isfinite(dec_deg)) return fail(AstroError::kNonFinite);
  if (std::fabs(dec_deg) > 90.0) return fail(AstroError::kDecRange);
  return {};
}

}  // namespace

ObservedAzEl observe_apparent(Vec3 r_gcrs, bool finite_distance, const AstroEpoch& epoch,
                              const StationFrame& station, const RefractionSettings& refraction) {
  ObservedAzEl out{};
  Vec3 p_pef = mul(epoch.icrs_to_pef, r_gcrs);
  if (finite_distance) {
    // The station's offset from the geocentre: the topocentric parallax.
    p_pef = p_pef - station.pef_km;
    out.range_km = norm(p_pef);
  }
  p_pef = diurnal_aberration(unit_of(p_pef), epoch, station);
  out.enu_unit = pef_to_enu(station, p_pef);
  az_el_of_enu(out.enu_unit, &out.az_deg, &out.el_unrefracted_deg);
  out.el_deg = out.el_unrefracted_deg + tan_z_refraction_from_geometric_deg(
                                            out.el_unrefracted_deg, tan_z_refraction(refraction));
  return out;
}

Result<ObservedAzEl, AstroError> observe_star_steps(const CatalogStar& star,
                                                    const AstroEpoch& epoch,
                                                    const StationFrame& station,
                                                    const RefractionSettings& refraction,
                                                    const Steps& steps) {
  if (auto ok = check_place(star.ra_deg, star.dec_deg); !ok) return fail(ok.error());
  if (!std::isfinite(star.pm_ra_cosdec_mas_yr) || !std::isfinite(star.pm_dec_mas_yr) ||
      !std::isfinite(star.parallax_mas) || !std::isfinite(star.radial_velocity_km_s))
    return fail(AstroError::kNonFinite);
  if (star.parallax_mas < 0.0 || star.parallax_mas > 1000.0)
    return fail(AstroError::kParallaxRange);
  CatalogStar s = star;
  if (!steps.parallax) s.parallax_mas = 0.0;
  Vec3 p = space_motion(s, epoch);
  if (steps.annual_aberration || steps.deflection) {
    AstroEpoch e = epoch;
    if (!steps.annual_aberration) e.earth_bary_v_c = {};
    if (!steps.deflection) e.sun_distance_au = 1e300;
    p = deflect_and_aberrate(p, e);
  }
  return observe_apparent(p, false, epoch, station, refraction);
}

}  // namespace astro_detail

Result<AstroEpoch, AstroError> astro_epoch(Instant utc, double dut1_s) {
  return astro_detail::astro_epoch_steps(utc, dut1_s, {});
}

Result<ObservedAzEl, AstroError> observe_star(const CatalogStar& star, const AstroEpoch& epoch,
                                              const StationFrame& station,
                                              const RefractionSettings& refraction) {
  return astro_detail::observe_star_steps(star, epoch, station, refraction, {});
}

Result<ObservedAzEl, AstroError> observe_icrs(double ra_deg, double dec_deg,
                                              const AstroEpoch& epoch, const StationFrame& station,
                                              const RefractionSettings& refraction) {
  if (auto ok = astro_detail::check_place(ra_deg, dec_deg); !ok) return fail(ok.error());
  const Vec3 p = unit_from_ra_dec(ra_deg * kDegToRad, dec_deg * kDegToRad);
  return astro_detail::observe_apparent(astro_detail::deflect_and_aberrate(p, epoch), false, epoch,
                                        station, refraction);
}

Result<IcrsDirection, AstroError> icrs_from_observed(double az_deg, double el_deg,
                                                     const AstroEpoch& epoch,
                                                     const StationFrame& station,
                                                     const RefractionSettings& refraction) {
  if (!std::isfinite(az_deg) || !std::isfinite(el_deg)) return fail(AstroError::kNonFinite);
  if (std::fabs(el_deg) > 90.0) return fail(AstroError::kElevationRange);
  // Refraction: solve h + R(h) = el (R of the geometric elevation, as the forward direction
  // applies it); |dR/dh| < 0.25 makes the fixed point contract.
  const TanZRefraction tz = tan_z_refraction(refraction);
  double h = el_deg;
  for (int k = 0; k < 60; ++k) {
    const double next = el_deg - tan_z_refraction_from_geometric_deg(h, tz);
    const double change = std::fabs(next - h);
    h = next;
    if (change < 1e-13) break;
  }
  const Vec3 observed_pef = enu_to_pef(station, enu_unit_from_az_el(az_deg, h));
  // Each forward step f is p + (small), so p <- p + (target - f(p)) converges geometrically with
  // the ratio |df - 1| ~ 1e-4.
  Vec3 p_pef = observed_pef;
  for (int k = 0; k < 4; ++k)
    p_pef = unit_of(p_pef +
                    (observed_pef - astro_detail::diurnal_aberration(p_pef, epoch, station)));
  const Vec3 apparent = mul_transposed(epoch.icrs_to_pef, p_pef);
  Vec3 p = apparent;
  for (int k = 0; k < 5; ++k)
    p = unit_of(p + (apparent - astro_detail::deflect_and_aberrate(p, epoch)));
  IcrsDirection out{};
  out.ra_deg = std::atan2(p.y, p.x) * kRadToDeg;
  if (out.ra_deg < 0.0) out.ra_deg += 360.0;
  out.dec_deg = std::atan2(p.z, std::hypot(p.x, p.y)) * kRadToDeg;
  return out;
}

}  // namespace lazo
