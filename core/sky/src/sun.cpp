// The Sun (Meeus ch. 25 low-accuracy series) and Earth-shadow models. See sun.hpp.
#include "lazo/sky/sun.hpp"

#include <cmath>

namespace lazo {

namespace {

constexpr double kJ2000 = 2451545.0;
constexpr double kDaysPerJulianCentury = 36525.0;

inline double wrap360(double deg) {
  const double w = deg - 360.0 * std::floor(deg / 360.0);
  return w >= 360.0 ? w - 360.0 : w;
}
inline double clamp_unit(double x) { return x < -1.0 ? -1.0 : (x > 1.0 ? 1.0 : x); }

}  // namespace

SunPosition sun_position(JulianDate tt) {
  // Julian centuries of TT since J2000.0.
  const double t = ((tt.whole - kJ2000) + tt.fraction) / kDaysPerJulianCentury;
  // Geometric mean longitude and mean anomaly of the Sun, mean equinox of date (Meeus 25.2-25.3).
  const double l0_deg = wrap360(280.46646 + (36000.76983 + 0.0003032 * t) * t);
  const double m_deg = wrap360(357.52911 + (35999.05029 - 0.0001537 * t) * t);
  // Eccentricity of the Earth's orbit (25.4).
  const double ecc = 0.016708634 - (0.000042037 + 0.0000001267 * t) * t;
  // Equation of the centre.
  const double m = m_deg * kDegToRad;
  const double c_deg = (1.914602 - (0.004817 + 0.000014 * t) * t) * std::sin(m) +
                       (0.019993 - 0.000101 * t) * std::sin(2.0 * m) + 0.000289 * std::sin(3.0 * m);
  const double true_longitude_deg = l0_deg + c_deg;
  const double true_anomaly = (m_deg + c_deg) * kDegToRad;
  // Radius vector, au (25.5).
  const double r_au = 1.000001018 * (1.0 - ecc * ecc) / (1.0 + ecc * std::cos(true_anomaly));
  // Longitude of the Moon's ascending node, for the nutation and aberration approximation.
  const double omega = (125.04 - 1934.136 * t) * kDegToRad;
  const double sin_omega = std::sin(omega);
  // Apparent longitude: aberration (-0.00569 deg) and nutation in longitude (-0.00478 sin Omega).
  const double lambda_deg = true_longitude_deg - 0.00569 - 0.00478 * sin_omega;
  // Mean obliquity (Meeus 22.2, arcsec terms) and the true obliquity's nutation approximation.
  const double eps0_deg = 23.0 + 26.0 / 60.0 +
                          (21.448 - (46.8150 + (0.00059 - 0.001813 * t) * t) * t) / 3600.0;
  const double eps = (eps0_deg + 0.00256 * std::cos(omega)) * kDegToRad;
  const double lambda = lambda_deg * kDegToRad;

  // Equatorial, true equator and equinox of date (beta = 0).
  const double cl = std::cos(lambda), sl = std::sin(lambda);
  const Vec3 tod{cl, std::cos(eps) * sl, std::sin(eps) * sl};
  // TEME: rotate about z by the equation of the equinoxes, dpsi cos(eps), dpsi from the same
  // nutation approximation. x_teme = R3(eqeq) x_tod, so RA_teme = RA_tod - eqeq.
  const double eqeq = -0.00478 * sin_omega * kDegToRad * std::cos(eps);
  const double ce = std::cos(eqeq), se = std::sin(eqeq);

  SunPosition s{};
  s.teme_unit = {ce * tod.x + se * tod.y, -se * tod.x + ce * tod.y, tod.z};
  s.distance_au = r_au;
  s.distance_km = r_au * kAstronomicalUnitKm;
  s.ra_tod_deg = wrap360(std::atan2(tod.y, tod.x) * kRadToDeg);
  s.dec_deg = std::asin(clamp_unit(tod.z)) * kRadToDeg;
  s.apparent_longitude_deg = wrap360(lambda_deg);
  return s;
}

SunPosition sun_position_at(Instant t) { return sun_position(julian_date_tt(t)); }

AzEl sun_az_el(const StationFrame& station, const EarthRotation& rot, const SunPosition& sun) {
  return az_el(station, rot, sun_teme_km(sun));
}

// ---- Eclipses -------------------------------------------------------------------------------

const char* to_string(Illumination i) {
  switch (i) {
    case Illumination::kSunlit: return "sunlit";
    case Illumination::kPenumbra: return "penumbra";
    case Illumination::kUmbra: return "umbra";
  }
  return "unknown";
}

Illumination shadow_cylindrical(Vec3 r_sat_km, Vec3 sun_unit) {
  const double len = norm(sun_unit);
  const Vec3 s = (1.0 / len) * sun_unit;
  const double along = dot(r_sat_km, s);
  if (along >= 0.0) return Illumination::kSunlit;  // on the day side of the terminator plane
  const Vec3 perp = r_sat_km - along * s;
  return dot(perp, perp) < kEarthShadowRadiusKm * kEarthShadowRadiusKm ? Illumination::kUmbra
                                                                       : Illumination::kSunlit;
}

ShadowDisks shadow_disks(Vec3 r_sat_km, Vec3 r_sun_km) {
  const double r = norm(r_sat_km);
  if (!(r > kEarthShadowRadiusKm)) return {true, 0.0, 0.0, 0.0};
  const Vec3 to_sun = r_sun_km - r_sat_km;
  const double d = norm(to_sun);
  const Vec3 to_earth = (-1.0) * r_sat_km;
  return {false, std::asin(clamp_unit(kSunRadiusKm / d)), std::asin(kEarthShadowRadiusKm / r),
          angle_between_rad(to_earth, to_sun)};
}

Shadow shadow_conical(Vec3 r_sat_km, Vec3 r_sun_km) {
  const ShadowDisks disks = shadow_disks(r_sat_km, r_sun_km);
  if (disks.inside_earth) return {Illumination::kUmbra, 0.0};
  // Apparent radii of the Sun (a) and the Earth (b), and the separation of their centres (c).
  const double a = disks.sun_rad;
  const double b = disks.earth_rad;
  const double c = disks.separation_rad;

  if (c >= a + b) return {Illumination::kSunlit, 1.0};
  if (c <= b - a) return {Illumination::kUmbra, 0.0};
  if (c <= a - b) {
    // Annular: the Earth's disk lies entirely inside the Sun's.
    return {Illumination::kPenumbra, 1.0 - (b * b) / (a * a)};
  }
  // Partial overlap of two disks (planar approximation of the small solar disk's neighbourhood).
  const double x = (c * c + a * a - b * b) / (2.0 * c);
  const double y = std::sqrt(a * a - x * x > 0.0 ? a * a - x * x : 0.0);
  const double area = a * a * std::acos(clamp_unit(x / a)) +
                      b * b * std::acos(clamp_unit((c - x) / b)) - c * y;
  double fraction = 1.0 - area / (kPi * a * a);
  if (fraction < 0.0) fraction = 0.0;
  if (fraction > 1.0) fraction = 1.0;
  return {Illumination::kPenumbra, fraction};
}

}  // namespace lazo
