// Station geometry, Earth rotation and look angles. See frames.hpp and docs/geometry.md.
#include "lazo/sky/frames.hpp"

#include <cmath>

#include "lazo/base/range.hpp"
#include "lazo/sky/refraction.hpp"

namespace lazo {

namespace {

// lazo_core is built with -ffreestanding (so -fno-builtin): a plain std::sqrt or std::fabs
// stays a libm call. The __builtin_ spellings compile to the instruction; same results
// (IEEE sqrt is correctly rounded, fabs and floor are exact).
inline double m_sqrt(double x) { return __builtin_sqrt(x); }
inline double m_fabs(double x) { return __builtin_fabs(x); }
inline double m_floor(double x) { return __builtin_floor(x); }

constexpr double kSecondsPerDay = 86400.0;
constexpr double kDaysPerJulianCentury = 36525.0;
constexpr double kJ2000 = 2451545.0;  // JD of 2000-01-01T12:00 (here: of UT1)

// Fractional part in [0, 1), floor-based like Python's `% 1.0` (theta_GMST1982 uses it).
inline double frac(double x) { return x - m_floor(x); }

// sin and cos of two angles: the station's latitude and longitude, the polar motion's xp and yp.
struct SinCos2 {
  double sin_a, cos_a, sin_b, cos_b;
};
SinCos2 sin_cos2(double a_rad, double b_rad) {
  return {std::sin(a_rad), std::cos(a_rad), std::sin(b_rad), std::cos(b_rad)};
}

// Two-body gravitational parameter for the point-ahead extrapolation (WGS-84 value; the
// choice of model is irrelevant at the 1e-9 level this term reaches over 10 ms).
constexpr double kMuEarthKm3S2 = 398'600.4418;

}  // namespace

const char* to_string(StationError e) {
  switch (e) {
    case StationError::kNonFinite: return "station coordinate is not a finite number";
    case StationError::kLatitudeRange: return "latitude outside -90..90 deg";
    case StationError::kLongitudeRange: return "longitude outside -360..360 deg";
    case StationError::kHeightRange: return "height outside -11000..100000 m";
    case StationError::kPolarMotionRange: return "polar motion component beyond 2 arcsec";
  }
  return "unknown station error";
}

const char* to_string(PointAheadError e) {
  switch (e) {
    case PointAheadError::kPropagation: return "the satellite position is not available";
    case PointAheadError::kNoConvergence: return "the light time does not converge";
  }
  return "unknown point-ahead error";
}

// ---- Stations -----------------------------------------------------------------------------

namespace {
Result<Geodetic, StationError> validate(const Geodetic& g) {
  if (!finite(g.lat_deg) || !finite(g.lon_deg) || !finite(g.height_m)) {
    return fail(StationError::kNonFinite);
  }
  if (g.lat_deg < -90.0 || g.lat_deg > 90.0) return fail(StationError::kLatitudeRange);
  if (g.lon_deg < -360.0 || g.lon_deg > 360.0) return fail(StationError::kLongitudeRange);
  if (g.height_m < kMinStationHeightM || g.height_m > kMaxStationHeightM) {
    return fail(StationError::kHeightRange);
  }
  return g;
}

struct LatLonTrig {
  double sin_lat, cos_lat, sin_lon, cos_lon;
};
LatLonTrig trig_of(const Geodetic& g) {
  const SinCos2 t = sin_cos2(g.lat_deg * kDegToRad, g.lon_deg * kDegToRad);
  return {t.sin_a, t.cos_a, t.sin_b, t.cos_b};
}

Vec3 ecef_of(const Geodetic& g, const LatLonTrig& t) {
  // Prime-vertical radius of curvature N = a / sqrt(1 - e^2 sin^2(lat)).
  const double n_km = kWgs84EquatorialRadiusKm /
                      m_sqrt(1.0 - kWgs84EccentricitySquared * t.sin_lat * t.sin_lat);
  const double h_km = g.height_m / 1000.0;
  const double rho = (n_km + h_km) * t.cos_lat;
  return {rho * t.cos_lon, rho * t.sin_lon,
          (n_km * (1.0 - kWgs84EccentricitySquared) + h_km) * t.sin_lat};
}
}  // namespace

Result<Vec3, StationError> geodetic_to_ecef_km(const Geodetic& g) {
  const auto ok = validate(g);
  if (!ok) return fail(ok.error());
  return ecef_of(g, trig_of(g));
}

Result<StationFrame, StationError> make_station_frame(const Geodetic& g, const PolarMotion& pm) {
  const auto ok = validate(g);
  if (!ok) return fail(ok.error());
  if (!finite(pm.xp_arcsec) || !finite(pm.yp_arcsec)) return fail(StationError::kNonFinite);
  if (m_fabs(pm.xp_arcsec) > kMaxPolarMotionArcsec ||
      m_fabs(pm.yp_arcsec) > kMaxPolarMotionArcsec) {
    return fail(StationError::kPolarMotionRange);
  }
  const LatLonTrig t = trig_of(g);
  StationFrame f{};
  f.geodetic = g;
  f.polar_motion = pm;
  f.itrf_km = ecef_of(g, t);
  // Horizon axes in ITRF, then all of it into PEF once.
  const Vec3 east{-t.sin_lon, t.cos_lon, 0.0};
  const Vec3 north{-t.sin_lat * t.cos_lon, -t.sin_lat * t.sin_lon, t.cos_lat};
  const Vec3 up{t.cos_lat * t.cos_lon, t.cos_lat * t.sin_lon, t.sin_lat};
  f.pef_km = itrf_to_pef(pm, f.itrf_km);
  f.east = itrf_to_pef(pm, east);
  f.north = itrf_to_pef(pm, north);
  f.up = itrf_to_pef(pm, up);
  return f;
}

// ---- Earth rotation -------------------------------------------------------------------------

double gmst82_rad(JulianDate ut1) {
  // Julian centuries of UT1 since J2000, from the split date (no precision lost in one sum).
  const double t = ((ut1.whole - kJ2000) + ut1.fraction) / kDaysPerJulianCentury;
  // GMST at 0h-referenced form, seconds: 67310.54841 + (876600 h + 8640184.812866) T + ...
  // The 876600 h * T part is a whole number of turns per day and is carried by the day
  // fraction instead (Skyfield's theta_GMST1982 does the same).
  const double g_s = 67310.54841 + (8640184.812866 + (0.093104 + (-6.2e-6) * t) * t) * t;
  const double turns = frac(frac(ut1.whole) + ut1.fraction + frac(g_s / kSecondsPerDay));
  return turns * kTwoPi;
}

double gmst82_rate_rad_s(JulianDate ut1) {
  const double t = ((ut1.whole - kJ2000) + ut1.fraction) / kDaysPerJulianCentury;
  const double dg = 8640184.812866 + (0.093104 * 2.0 + (-6.2e-6 * 3.0) * t) * t;
  return (1.0 + dg / (kSecondsPerDay * kDaysPerJulianCentury)) * kTwoPi / kSecondsPerDay;
}

namespace {
EarthRotation rotation_from_angle(double gmst_rad, double omega_rad_s) {
  EarthRotation r;
  r.gmst_rad = gmst_rad;
  r.cos_gmst = std::cos(gmst_rad);
  r.sin_gmst = std::sin(gmst_rad);
  r.omega_rad_s = omega_rad_s;
  return r;
}
}  // namespace

EarthRotation earth_rotation(JulianDate ut1) {
  return rotation_from_angle(gmst82_rad(ut1), gmst82_rate_rad_s(ut1));
}

EarthRotation earth_rotation_at(Instant t, double dut1_s) {
  return earth_rotation(julian_date_ut1(t, dut1_s));
}

SiderealClock sidereal_clock(Instant t0, double dut1_s) {
  const JulianDate ut1 = julian_date_ut1(t0, dut1_s);
  SiderealClock c;
  c.t0 = t0;
  c.dut1_s = dut1_s;
  c.gmst0_rad = gmst82_rad(ut1);
  c.rate_rad_s = gmst82_rate_rad_s(ut1);
  return c;
}

EarthRotation earth_rotation_offset(const SiderealClock& clock, double offset_s) {
  double a = clock.gmst0_rad + clock.rate_rad_s * offset_s;
  // Keep the reported angle in [0, 2 pi); sin/cos do not need it, users of gmst_rad might.
  if (a < 0.0 || a >= kTwoPi) a -= kTwoPi * m_floor(a / kTwoPi);
  return rotation_from_angle(a, clock.rate_rad_s);
}

EarthRotation earth_rotation(const SiderealClock& clock, Instant t) {
  return earth_rotation_offset(clock, static_cast<double>(t - clock.t0) /
                                          static_cast<double>(kMicrosPerSecond));
}

StateVector teme_to_pef(const EarthRotation& rot, const StateVector& teme) {
  StateVector pef;
  pef.r_km = teme_to_pef(rot, teme.r_km);
  const Vec3 v = teme_to_pef(rot, teme.v_km_s);
  // v_pef = R v_teme - omega x r_pef, omega = (0, 0, w): omega x r = (-w y, w x, 0).
  pef.v_km_s = {v.x + rot.omega_rad_s * pef.r_km.y, v.y - rot.omega_rad_s * pef.r_km.x, v.z};
  return pef;
}

StateVector pef_to_teme(const EarthRotation& rot, const StateVector& pef) {
  // Inertial velocity in PEF axes first: v + omega x r.
  const Vec3 v{pef.v_km_s.x - rot.omega_rad_s * pef.r_km.y,
               pef.v_km_s.y + rot.omega_rad_s * pef.r_km.x, pef.v_km_s.z};
  return {pef_to_teme(rot, pef.r_km), pef_to_teme(rot, v)};
}

namespace {
// The angles of both polar-motion rotations: a = xp, b = yp.
SinCos2 polar_trig(const PolarMotion& pm) {
  return sin_cos2(pm.xp_arcsec * kArcsecToRad, pm.yp_arcsec * kArcsecToRad);
}
}  // namespace

Vec3 pef_to_itrf(const PolarMotion& pm, Vec3 r) {
  if (pm.xp_arcsec == 0.0 && pm.yp_arcsec == 0.0) return r;
  const SinCos2 t = polar_trig(pm);
  // q = R2(-xp) r, then R1(-yp) q.
  const Vec3 q{t.cos_a * r.x + t.sin_a * r.z, r.y, -t.sin_a * r.x + t.cos_a * r.z};
  return {q.x, t.cos_b * q.y - t.sin_b * q.z, t.sin_b * q.y + t.cos_b * q.z};
}

Vec3 itrf_to_pef(const PolarMotion& pm, Vec3 r) {
  if (pm.xp_arcsec == 0.0 && pm.yp_arcsec == 0.0) return r;
  const SinCos2 t = polar_trig(pm);
  // Transpose of pef_to_itrf: q = R1(yp) r, then R2(xp) q.
  const Vec3 q{r.x, t.cos_b * r.y + t.sin_b * r.z, -t.sin_b * r.y + t.cos_b * r.z};
  return {t.cos_a * q.x - t.sin_a * q.z, q.y, t.sin_a * q.x + t.cos_a * q.z};
}

StateVector teme_to_itrf(const EarthRotation& rot, const PolarMotion& pm, const StateVector& teme) {
  const StateVector pef = teme_to_pef(rot, teme);
  return {pef_to_itrf(pm, pef.r_km), pef_to_itrf(pm, pef.v_km_s)};
}

// ---- Look angles ----------------------------------------------------------------------------

namespace detail {
double atan2_fast(double y, double x) {
  // atan(j / 8), j = 0..8, correctly rounded.
  static constexpr double kAtanEighths[9] = {
      0.0,
      0.12435499454676144,
      0.24497866312686414,
      0.35877067027057225,
      0.4636476090008061,
      0.5585993153435624,
      0.6435011087932844,
      0.7188299996216245,
      0.7853981633974483,
  };
  const double ay = m_fabs(y);
  const double ax = m_fabs(x);
  const bool steep = ay > ax;
  const double num = steep ? ax : ay;
  const double den = steep ? ay : ax;
  // Zero, infinite or NaN input: the library handles the special cases.
  // (Written so that a NaN in either argument also takes this branch.)
  if (!(den > 0.0 && den <= 1.7976931348623157e308 && num >= 0.0)) return std::atan2(y, x);
  const double t = num / den;                     // [0, 1]
  const int j = static_cast<int>(t * 8.0 + 0.5);  // nearest eighth, 0..8
  const double c = static_cast<double>(j) * 0.125;
  const double u = (t - c) / (1.0 + t * c);  // atan t = atan c + atan u, |u| <= 1/16
  const double u2 = u * u;
  const double series =
      u + u * u2 *
              (-1.0 / 3.0 +
               u2 * (1.0 / 5.0 + u2 * (-1.0 / 7.0 +
                                       u2 * (1.0 / 9.0 + u2 * (-1.0 / 11.0 + u2 * (1.0 / 13.0))))));
  double a = kAtanEighths[j] + series;
  if (steep) a = 0.5 * kPi - a;
  if (x < 0.0) a = kPi - a;
  return std::signbit(y) ? -a : a;
}
}  // namespace detail

namespace {
using detail::atan2_fast;

inline double az_deg_of(double e, double n) {
  double az = atan2_fast(e, n) * kRadToDeg + 0.0;  // + 0.0 turns -0 into +0
  if (az < 0.0) az += 360.0;
  // atan2 of a tiny negative east component can round to -0 -> 360: keep [0, 360).
  if (az >= 360.0) az -= 360.0;
  return az;
}

// Horizontal distance, slant range and geometric elevation of a topocentric vector: the one
// formula of every look angle in this file.
struct Spherical {
  double horizontal_km;
  double range_km;
  double el_deg;
};
inline Spherical spherical_of(Vec3 enu) {
  const double horiz2 = enu.x * enu.x + enu.y * enu.y;
  const double h = m_sqrt(horiz2);
  return {h, m_sqrt(horiz2 + enu.z * enu.z), atan2_fast(enu.z, h) * kRadToDeg};
}
}  // namespace

double azimuth_deg(double east, double north) { return az_deg_of(east, north); }

SkyDirection sky_direction(const StationFrame& st, const EarthRotation& rot,
                           const StateVector& teme, const RefractionSettings& refraction) {
  SkyDirection out;
  out.pef = teme_to_pef(rot, teme);
  out.enu_km = pef_to_enu(st, out.pef.r_km - st.pef_km);
  // The station is at rest in PEF, so the relative velocity is the PEF velocity.
  out.enu_rate_km_s = pef_to_enu(st, out.pef.v_km_s);
  const Spherical sp = spherical_of(out.enu_km);
  out.horizontal_km = sp.horizontal_km;
  out.range_km = sp.range_km;
  out.el_geometric_deg = sp.el_deg;
  if (refraction.model == RefractionModel::kNone) {
    out.el_deg = sp.el_deg;
    out.unit = (1.0 / sp.range_km) * out.enu_km;
    return out;
  }
  // Refraction lifts the direction in its vertical plane: the azimuth stays, the horizontal
  // components are rescaled to cos(apparent elevation). At the exact zenith there is no
  // horizontal direction to scale (and no refraction).
  out.el_deg = apparent_from_geometric_deg(sp.el_deg, refraction);
  const double el = out.el_deg * kDegToRad;
  const double c = sp.horizontal_km > 0.0 ? std::cos(el) / sp.horizontal_km : 0.0;
  out.unit = Vec3{c * out.enu_km.x, c * out.enu_km.y, std::sin(el)};
  return out;
}

Vec3 enu_km(const StationFrame& st, const EarthRotation& rot, Vec3 r_teme_km) {
  return pef_to_enu(st, teme_to_pef(rot, r_teme_km) - st.pef_km);
}

AzEl az_el(const StationFrame& st, const EarthRotation& rot, Vec3 r_teme_km) {
  const Vec3 enu = enu_km(st, rot, r_teme_km);
  const Spherical sp = spherical_of(enu);
  AzEl out;
  out.az_deg = az_deg_of(enu.x, enu.y);
  out.el_geometric_deg = sp.el_deg;
  out.range_km = sp.range_km;
  return out;
}

LookAngles look_angles(const StationFrame& st, const EarthRotation& rot, const StateVector& teme) {
  const SkyDirection dir = sky_direction(st, rot, teme);
  LookAngles out;
  out.enu_km = dir.enu_km;
  out.range_km = dir.range_km;
  out.az_deg = az_deg_of(dir.enu_km.x, dir.enu_km.y);
  out.el_geometric_deg = dir.el_geometric_deg;
  out.range_rate_km_s = dot(dir.pef.r_km - st.pef_km, dir.pef.v_km_s) / out.range_km;
  return out;
}

void az_el_uniform(const StationFrame& st, const SiderealClock& clock, std::int64_t step_us,
                   std::size_t n, const double* rx_km, const double* ry_km, const double* rz_km,
                   double* az_deg, double* el_geometric_deg, double* range_km) {
  // The GMST rotation advances by a fixed angle per step: rotate (cos, sin) by it, and
  // re-anchor on the exact clock every kBlock samples so rounding cannot accumulate.
  constexpr std::size_t kBlock = 1024;
  const double step_s = static_cast<double>(step_us) / static_cast<double>(kMicrosPerSecond);
  const double dtheta = clock.rate_rad_s * step_s;
  const double cd = std::cos(dtheta);
  const double sd = std::sin(dtheta);
  const Vec3 s = st.pef_km;
  const Vec3 e = st.east, nn = st.north, u = st.up;
  for (std::size_t start = 0; start < n; start += kBlock) {
    const EarthRotation r0 = earth_rotation_offset(clock, step_s * static_cast<double>(start));
    double c = r0.cos_gmst;
    double sn = r0.sin_gmst;
    const std::size_t end = (n - start > kBlock) ? start + kBlock : n;
    for (std::size_t k = start; k < end; ++k) {
      const double x = rx_km[k], y = ry_km[k], z = rz_km[k];
      const double dx = c * x + sn * y - s.x;
      const double dy = -sn * x + c * y - s.y;
      const double dz = z - s.z;
      const double de = e.x * dx + e.y * dy + e.z * dz;
      const double dn = nn.x * dx + nn.y * dy + nn.z * dz;
      const double du = u.x * dx + u.y * dy + u.z * dz;
      const double horiz2 = de * de + dn * dn;
      az_deg[k] = az_deg_of(de, dn);
      el_geometric_deg[k] = atan2_fast(du, m_sqrt(horiz2)) * kRadToDeg;
      if (range_km != nullptr) range_km[k] = m_sqrt(horiz2 + du * du);
      const double c_next = c * cd - sn * sd;
      sn = sn * cd + c * sd;
      c = c_next;
    }
  }
}

Vec3 enu_unit_from_az_el(double az_deg, double el_deg) {
  const double az = az_deg * kDegToRad;
  const double el = el_deg * kDegToRad;
  const double ce = std::cos(el);
  return {ce * std::sin(az), ce * std::cos(az), std::sin(el)};
}

Vec3 enu_to_pef(const StationFrame& st, Vec3 enu) {
  return enu.x * st.east + enu.y * st.north + enu.z * st.up;
}

Vec3 pef_to_enu(const StationFrame& st, Vec3 pef) {
  return {dot(st.east, pef), dot(st.north, pef), dot(st.up, pef)};
}

void az_el_of_enu(Vec3 enu, double* az_deg, double* el_deg) {
  *az_deg = az_deg_of(enu.x, enu.y);
  *el_deg = spherical_of(enu).el_deg;
}

SkyAxes sky_axes(Vec3 u) {
  const double h = std::sqrt(u.x * u.x + u.y * u.y);
  const Vec3 e_az = h > 1e-12 ? Vec3{u.y / h, -u.x / h, 0.0} : Vec3{1.0, 0.0, 0.0};
  return SkyAxes{e_az, cross(e_az, u)};
}

// ---- Point-ahead ----------------------------------------------------------------------------

namespace detail {
PointAhead finish_point_ahead(const StationFrame& st, const EarthRotation& rot, Vec3 r_now,
                              Vec3 r_arr, double light_time_s, int iterations) {
  const Vec3 s_teme = pef_to_teme(rot, st.pef_km);
  // Station velocity in TEME: omega x s (z axes of TEME and PEF coincide).
  const Vec3 v_station{-rot.omega_rad_s * s_teme.y, rot.omega_rad_s * s_teme.x, 0.0};
  const Vec3 to_arrival = r_arr - s_teme;
  const double range_arr = norm(to_arrival);
  const Vec3 u_inertial = (1.0 / range_arr) * to_arrival;
  // Emission aberration: to send light along u in the inertial frame, a station moving at v
  // points along u - v/c (first order in v/c ~ 1.5e-6; the second order is ~1e-12 rad).
  const Vec3 aim_teme = u_inertial - (1.0 / kSpeedOfLightKmS) * v_station;
  const Vec3 aim_enu = pef_to_enu(st, teme_to_pef(rot, aim_teme));
  const Vec3 los_enu = enu_km(st, rot, r_now);
  const Vec3 arrival_enu = pef_to_enu(st, teme_to_pef(rot, u_inertial));

  PointAhead out{};
  const double aim_len = norm(aim_enu);
  out.enu_unit = (1.0 / aim_len) * aim_enu;
  az_el_of_enu(out.enu_unit, &out.az_deg, &out.el_geometric_deg);
  out.light_time_s = light_time_s;
  out.range_at_arrival_km = range_arr;
  out.correction_arcsec = angle_between_rad(aim_enu, los_enu) * kRadToArcsec;
  out.aberration_arcsec = angle_between_rad(aim_enu, arrival_enu) * kRadToArcsec;
  const Spherical sp = spherical_of(los_enu);
  out.geometric.az_deg = az_deg_of(los_enu.x, los_enu.y);
  out.geometric.el_geometric_deg = sp.el_deg;
  out.geometric.range_km = sp.range_km;
  out.iterations = iterations;
  return out;
}
}  // namespace detail

Result<PointAhead, PointAheadError> point_ahead(const StationFrame& st, const EarthRotation& rot,
                                                const StateVector& teme) {
  const Vec3 r0 = teme.r_km;
  const Vec3 v0 = teme.v_km_s;
  const double rn = norm(r0);
  if (!(rn > 0.0) || !std::isfinite(rn) || !std::isfinite(norm(v0))) {
    return fail(PointAheadError::kPropagation);
  }
  const Vec3 a0 = (-kMuEarthKm3S2 / (rn * rn * rn)) * r0;
  return point_ahead(st, rot, [&](double dt_s) -> Result<Vec3, PointAheadError> {
    return r0 + dt_s * v0 + (0.5 * dt_s * dt_s) * a0;
  });
}

}  // namespace lazo
