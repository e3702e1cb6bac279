// Station geometry and Earth rotation: geodetic station -> ECEF, TEME -> PEF -> ITRF, look
// angles (azimuth, elevation, range, range rate) and the light-time point-ahead of an uplink.
//
// Frames (docs/geometry.md has the derivations, references and error sizes):
//   TEME  True Equator, Mean Equinox: the frame SGP4 outputs (Vallado et al. 2006, AIAA
//         2006-6753, appendix C; Skyfield's sgp4lib.TEME). Treated as inertial.
//   PEF   Pseudo Earth Fixed: TEME rotated about z by GMST (IAU 1982 formula of UT1) -- with no
//         equation of the equinoxes, which is exactly how TEME is defined. z = CEP/CIP axis.
//   ITRF  PEF corrected for polar motion (xp, yp). WGS-84 coordinates are taken as ITRF
//         (they agree to centimetres); the station's latitude/longitude/height are WGS-84.
//   ENU   the station's horizon frame: east, north, up (up = ellipsoid normal, geodetic).
//         SEZ (south, east, zenith) is the same frame relabelled: sez_from_enu().
//
// Performance model: build a StationFrame once per station (all trigonometry of latitude,
// longitude and polar motion is done there), an EarthRotation once per instant (one sin/cos;
// or from a SiderealClock, which is linear in time and exact to ~1e-13 rad over a day), then
// look_angles()/az_el() per sample are straight-line arithmetic + sqrt + two atan2.
//
// Freestanding: no heap, no exceptions, no I/O; errors are values.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "lazo/base/math.hpp"
#include "lazo/base/result.hpp"
#include "lazo/sky/refraction.hpp"
#include "lazo/time/instant.hpp"

namespace lazo {

struct StateVector {
  Vec3 r_km;
  Vec3 v_km_s;
};

// ---- Constants (kPi, kDegToRad, ... are in lazo/base/math.hpp) ----------------------------
inline constexpr double kSpeedOfLightKmS = 299'792.458;  // exact (SI)

// WGS-84 ellipsoid (NIMA TR8350.2).
inline constexpr double kWgs84EquatorialRadiusKm = 6378.137;
inline constexpr double kWgs84InverseFlattening = 298.257223563;
inline constexpr double kWgs84Flattening = 1.0 / kWgs84InverseFlattening;
inline constexpr double kWgs84EccentricitySquared = kWgs84Flattening * (2.0 - kWgs84Flattening);

// ---- Stations -------------------------------------------------------------------------------
struct Geodetic {
  double lat_deg = 0;   // geodetic latitude, -90..90 (north positive)
  double lon_deg = 0;   // longitude, east positive; -360..360 accepted (any turn is the same)
  double height_m = 0;  // above the WGS-84 ellipsoid (not above sea level), -11 km..+100 km
};

// Polar motion: the ITRF pole relative to the CEP, arcseconds (IERS Bulletin A/B xp, yp).
// |xp|, |yp| stay under ~0.6 arcsec; 0 means "ignore polar motion": that moves the station by
// up to ~20 m relative to PEF, i.e. up to ~8 arcsec in the direction of a LEO at 500 km range.
struct PolarMotion {
  double xp_arcsec = 0;
  double yp_arcsec = 0;
};

enum class StationError : std::uint8_t {
  kNonFinite,         // a NaN or infinite input
  kLatitudeRange,     // |lat| > 90 deg
  kLongitudeRange,    // |lon| > 360 deg
  kHeightRange,       // height outside -11,000 m .. +100,000 m
  kPolarMotionRange,  // |xp| or |yp| > 2 arcsec (physically ~0.6 arcsec at most)
};
const char* to_string(StationError e);

inline constexpr double kMinStationHeightM = -11'000.0;
inline constexpr double kMaxStationHeightM = 100'000.0;
inline constexpr double kMaxPolarMotionArcsec = 2.0;

// Geodetic (WGS-84) -> ECEF/ITRF, km.
Result<Vec3, StationError> geodetic_to_ecef_km(const Geodetic& g);

// Everything about a station that does not change with time, precomputed once.
// The position and the horizon axes are expressed in PEF: with polar motion they are the ITRF
// ones rotated by W^T, so the per-sample work is only the GMST rotation.
struct StationFrame {
  Geodetic geodetic;
  PolarMotion polar_motion;
  Vec3 itrf_km;  // station position, ITRF (= ECEF of geodetic)
  Vec3 pef_km;   // station position, PEF
  Vec3 east;     // unit axes of the horizon frame, in PEF
  Vec3 north;
  Vec3 up;  // ellipsoid normal
};
Result<StationFrame, StationError> make_station_frame(const Geodetic& g,
                                                      const PolarMotion& pm = {});

// ---- Earth rotation: TEME -> PEF --------------------------------------------------------------
// GMST of the IAU 1982 model (Aoki et al. 1982; Vallado 2006 eq. 3-45; Skyfield
// sgp4lib.theta_GMST1982), radians in [0, 2 pi), of UT1 given as a split Julian date.
double gmst82_rad(JulianDate ut1);
// d(GMST82)/dt in rad per UT1 second (the polynomial's derivative, ~7.292115855e-5). This is
// the Earth-rotation rate lazo uses for the TEME->PEF velocity term, as Skyfield's
// TEME_to_ITRF does. (Vallado's teme2ecef uses 7.29211514670698e-5 rad/s; the difference,
// 7e-13 rad/s, changes a LEO velocity by < 1e-8 km/s.)
double gmst82_rate_rad_s(JulianDate ut1);

// The rotation TEME -> PEF at one instant: r_pef = R3(gmst) r_teme.
struct EarthRotation {
  double gmst_rad = 0;
  double cos_gmst = 1;
  double sin_gmst = 0;
  double omega_rad_s = 7.292115855e-5;  // Earth rotation rate for the velocity term
};
EarthRotation earth_rotation(JulianDate ut1);
// At a UTC instant, with UT1 - UTC = dut1_s seconds. 0 when unknown, but |dUT1| reaches 0.9 s
// = 13.5 arcsec of Earth rotation = 0.42 km of station displacement at the equator, i.e. up to
// ~3 arcmin in the direction of a LEO at 500 km: pass the IERS value for optical pointing.
EarthRotation earth_rotation_at(Instant t, double dut1_s);

// GMST as t0-anchored linear function of time, for many samples of one pass: gmst(t) =
// gmst(t0) + rate * (t - t0). The IAU 1982 polynomial's curvature contributes < 1e-14 rad over
// a day, so this matches earth_rotation_at() to rounding (~1e-13 rad) within +-1 day of t0.
struct SiderealClock {
  Instant t0;
  double dut1_s = 0;
  double gmst0_rad = 0;
  double rate_rad_s = 0;
};
SiderealClock sidereal_clock(Instant t0, double dut1_s);
EarthRotation earth_rotation(const SiderealClock& clock, Instant t);
// Same at t0 + offset_s seconds (fractional seconds allowed).
EarthRotation earth_rotation_offset(const SiderealClock& clock, double offset_s);

inline Vec3 teme_to_pef(const EarthRotation& rot, Vec3 r_teme_km) {
  return {rot.cos_gmst * r_teme_km.x + rot.sin_gmst * r_teme_km.y,
          -rot.sin_gmst * r_teme_km.x + rot.cos_gmst * r_teme_km.y, r_teme_km.z};
}
inline Vec3 pef_to_teme(const EarthRotation& rot, Vec3 r_pef_km) {
  return {rot.cos_gmst * r_pef_km.x - rot.sin_gmst * r_pef_km.y,
          rot.sin_gmst * r_pef_km.x + rot.cos_gmst * r_pef_km.y, r_pef_km.z};
}
// State: v_pef = R3(gmst) v_teme - omega x r_pef (the Earth-rotation cross term).
StateVector teme_to_pef(const EarthRotation& rot, const StateVector& teme);
StateVector pef_to_teme(const EarthRotation& rot, const StateVector& pef);
// PEF <-> ITRF: r_itrf = W r_pef, W = R1(-yp) R2(-xp) (IERS TN36 eq. 5.3 without s').
Vec3 pef_to_itrf(const PolarMotion& pm, Vec3 r_pef);
Vec3 itrf_to_pef(const PolarMotion& pm, Vec3 r_itrf);
StateVector teme_to_itrf(const EarthRotation& rot, const PolarMotion& pm, const StateVector& teme);

// ---- Look angles ----------------------------------------------------------------------------
// Geometric look angles: no refraction (see refraction.hpp), no light time (see
// point_ahead below), no aberration.
struct AzEl {
  double az_deg;            // from north through east, [0, 360)
  double el_geometric_deg;  // above the geodetic horizon plane, -90..90
  double range_km;
};
struct LookAngles {
  double az_deg;            // from north through east, [0, 360)
  double el_geometric_deg;  // -90..90
  double range_km;
  double range_rate_km_s;  // d(range)/dt, positive when receding
  Vec3 enu_km;             // topocentric vector: x east, y north, z up
};

// The station->satellite direction: the one place where a TEME state becomes what the station
// sees, for the pass search, the look tables, the planners' tracks (host and board) and the
// simulator. Earth rotation by `rot`, the geodetic station of `station`, refraction optional.
struct SkyDirection {
  StateVector pef;          // the satellite's state in PEF (TEME rotated by GMST)
  Vec3 enu_km;              // topocentric vector, geometric: x east, y north, z up
  Vec3 enu_rate_km_s;       // its time derivative (the station is at rest in PEF)
  double horizontal_km;     // |(east, north)|
  double range_km;          // |enu_km|
  double el_geometric_deg;  // above the geodetic horizon plane, -90..90
  double el_deg;            // apparent with the refraction settings (= geometric for kNone)
  Vec3 unit;                // unit ENU vector towards el_deg at the geometric azimuth
};
SkyDirection sky_direction(const StationFrame& station, const EarthRotation& rot,
                           const StateVector& teme, const RefractionSettings& refraction = {});

// Azimuth from north through east, [0, 360), of a topocentric (east, north) pair.
double azimuth_deg(double east, double north);

// Position only: the fast path for pointing tracks.
AzEl az_el(const StationFrame& station, const EarthRotation& rot, Vec3 r_teme_km);
// With the range rate, from a TEME state.
LookAngles look_angles(const StationFrame& station, const EarthRotation& rot,
                       const StateVector& teme);
// Topocentric vector only (ENU, km).
Vec3 enu_km(const StationFrame& station, const EarthRotation& rot, Vec3 r_teme_km);

// Many samples of one pass, structure-of-arrays (the layout of sgp4::StateSoA): sample k is at
// clock.t0 + k * step_us. Output arrays must hold n entries; range_km may be null.
void az_el_uniform(const StationFrame& station, const SiderealClock& clock, std::int64_t step_us,
                   std::size_t n, const double* rx_km, const double* ry_km, const double* rz_km,
                   double* az_deg, double* el_geometric_deg, double* range_km);

// ENU -> SEZ relabelling (south = -north, east, zenith = up), and back.
constexpr Vec3 sez_from_enu(Vec3 enu) { return {-enu.y, enu.x, enu.z}; }
constexpr Vec3 enu_from_sez(Vec3 sez) { return {sez.y, -sez.x, sez.z}; }

// Inverse: the unit pointing vector (ENU) of an azimuth/elevation, and its PEF/TEME forms.
Vec3 enu_unit_from_az_el(double az_deg, double el_deg);
Vec3 enu_to_pef(const StationFrame& station, Vec3 enu);
Vec3 pef_to_enu(const StationFrame& station, Vec3 pef);
// Azimuth/elevation (degrees) of any non-zero ENU direction.
void az_el_of_enu(Vec3 enu, double* az_deg, double* el_deg);

// The unit vectors across a unit ENU direction u, along increasing azimuth (horizontal) and
// increasing elevation (e_el = e_az x u): the axes of a pointing error on the sky. At the
// zenith, where azimuth is undefined, e_az is east.
struct SkyAxes {
  Vec3 e_az;
  Vec3 e_el;
};
SkyAxes sky_axes(Vec3 u);

// ---- Light time and point-ahead for an uplink beam --------------------------------------------
// A beam emitted at instant t reaches the satellite at t + tau, where tau is the light time
// from the station's position at t to the satellite's position at t + tau, solved by fixed-point
// iteration in TEME (treated as inertial; the station moves with it at omega x r). The beam must
// be aimed at that future position; in the station's own (moving) frame the aim is further
// offset by the aberration of the station velocity, -v_station/c (<= 0.32 arcsec). For LEO the
// total correction is ~ v_transverse / c: a few arcsec up to ~10 arcsec.
struct PointAhead {
  double az_deg;  // where to aim the beam, geometric (no refraction)
  double el_geometric_deg;
  Vec3 enu_unit;               // the same as a unit vector
  double light_time_s;         // tau
  double range_at_arrival_km;  // |r_sat(t + tau) - r_station(t)|
  double correction_arcsec;    // angle between the aim and the instantaneous line of sight
  double aberration_arcsec;    // the part of it due to the station velocity
  AzEl geometric;              // instantaneous geometric line of sight at t
  int iterations;
};
enum class PointAheadError : std::uint8_t {
  kPropagation,    // the position functor reported failure
  kNoConvergence,  // the light time did not settle (non-physical input, e.g. NaN)
};
const char* to_string(PointAheadError e);

namespace detail {
// atan2 for the look-angle hot path: reduction to [0, 1], then atan(j/8) + atan(u) with
// |u| <= 1/16 by a degree-13 odd series (truncation < 1e-19). Within ~2 ulp (4e-16 rad) of
// std::atan2 (tests/core/sky/test_frames.cpp measures it) at a fraction of its cost; zeros,
// infinities and NaN go to std::atan2.
double atan2_fast(double y, double x);
// Everything after the light-time iteration: shared by the template and the state overload.
PointAhead finish_point_ahead(const StationFrame& station, const EarthRotation& rot,
                              Vec3 r_sat_now_teme_km, Vec3 r_sat_arrival_teme_km,
                              double light_time_s, int iterations);
inline constexpr int kMaxLightTimeIterations = 6;
inline constexpr double kLightTimeTolS = 1e-12;
}  // namespace detail

// position_teme_at(double dt_s) -> Result<Vec3, PointAheadError>: the satellite's TEME
// position (km) dt_s seconds after the emission instant (dt_s >= 0, a few ms for LEO, ~0.12 s
// for GEO), or kPropagation when it cannot be propagated (the error is passed on). `rot` is the
// Earth rotation at the emission instant.
// (clang-format 14 would join the requires-clause and the declaration into one line.)
// clang-format off
template <class PositionFn>
  requires std::is_invocable_r_v<Result<Vec3, PointAheadError>, PositionFn&, double>
Result<PointAhead, PointAheadError> point_ahead(const StationFrame& station,
                                                const EarthRotation& rot,
                                                PositionFn&& position_teme_at) {
  // clang-format on
  const Result<Vec3, PointAheadError> r_now = position_teme_at(0.0);
  if (!r_now) return fail(r_now.error());
  const Vec3 s_teme = pef_to_teme(rot, station.pef_km);
  double tau = norm(*r_now - s_teme) / kSpeedOfLightKmS;
  for (int k = 1; k <= detail::kMaxLightTimeIterations; ++k) {
    const Result<Vec3, PointAheadError> r_arr = position_teme_at(tau);
    if (!r_arr) return fail(r_arr.error());
    const double next = norm(*r_arr - s_teme) / kSpeedOfLightKmS;
    const double change = std::fabs(next - tau);
    tau = next;
    if (change <= detail::kLightTimeTolS) {
      return detail::finish_point_ahead(station, rot, *r_now, *r_arr, tau, k);
    }
  }
  return fail(PointAheadError::kNoConvergence);
}

// From one precomputed TEME state at the emission instant: the future position is
// r + v tau + a tau^2 / 2 with the two-body acceleration a = -mu r / |r|^3 (the neglected
// J2/drag part of the acceleration moves a LEO < 1 um over 10 ms).
Result<PointAhead, PointAheadError> point_ahead(const StationFrame& station,
                                                const EarthRotation& rot, const StateVector& teme);

}  // namespace lazo
