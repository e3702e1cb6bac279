// The Sun for a satellite tracker: its apparent direction and distance in TEME (the frame of the
// SGP4 states), its azimuth/elevation at a station, and whether a satellite is in Earth's
// shadow.
//
// Sun series: Meeus, "Astronomical Algorithms" (2nd ed., 1998), ch. 25, "low accuracy" method
// (geometric mean longitude, mean anomaly, equation of the centre, eccentricity as polynomials
// in T; aberration -20.5" and nutation in longitude -17.2" sin(Omega) folded in; true obliquity
// eps0 + 0.00256 cos(Omega)). It yields the apparent right ascension and declination referred to
// the true equator and equinox of date; lazo rotates that by the same approximate equation of
// the equinoxes (dpsi cos eps) into TEME (true equator, *mean* equinox). Measured against ERFA
// (epv00 + aberration + IAU 2006/2000A precession-nutation) 1950..2050: max 0.0095 deg
// (34 arcsec), typically 0.003 deg; distance within 8e-5 au (docs/geometry.md).
// The time argument is TT (Meeus's JDE; TDB-TT < 2 ms is ignored).
//
// Shadow: spherical Earth of radius 6378.137 km, Sun radius 696,000 km, no atmosphere (the
// refracted/absorbing atmosphere widens the real shadow by a few tens of km) and no oblateness
// (up to 21 km at the poles). Cylindrical model: shadow = the half-cylinder of Earth radius
// behind the Earth (umbra or sunlit only). Conical model: apparent disks of the Sun and the
// Earth seen from the satellite (Montenbruck & Gill, "Satellite Orbits", 2000, sec. 3.4.2),
// giving umbra, penumbra (including the annular case beyond the umbra's apex ~1.38 million km)
// and the visible fraction of a uniform solar disk.
#pragma once

#include <cstdint>

#include "lazo/sky/frames.hpp"
#include "lazo/time/instant.hpp"

namespace lazo {

inline constexpr double kAstronomicalUnitKm = 149'597'870.7;  // IAU 2012, exact
inline constexpr double kSunRadiusKm = 696'000.0;
inline constexpr double kEarthShadowRadiusKm = 6378.137;  // WGS-84 equatorial radius

struct SunPosition {
  Vec3 teme_unit;      // unit vector from the geocentre to the apparent Sun, TEME
  double distance_km;  // geocentric distance
  double distance_au;
  double ra_tod_deg;  // apparent right ascension, true equator and equinox of date, [0, 360)
  double dec_deg;     // apparent declination (same in TEME and true of date)
  double apparent_longitude_deg;  // ecliptic longitude, true equinox of date, [0, 360)
};
// Geocentric vector in km: teme_unit * distance_km.
inline Vec3 sun_teme_km(const SunPosition& s) { return s.distance_km * s.teme_unit; }

SunPosition sun_position(JulianDate tt);
SunPosition sun_position_at(Instant t);  // t in UTC; TT through the leap-second table

// Sun azimuth and geometric elevation at a station (topocentric: includes the 8.8" parallax).
// For the apparent (refracted) elevation use refraction.hpp on el_geometric_deg.
AzEl sun_az_el(const StationFrame& station, const EarthRotation& rot, const SunPosition& sun);

// ---- Eclipses -------------------------------------------------------------------------------
enum class Illumination : std::uint8_t {
  kSunlit,    // the whole solar disk is visible
  kPenumbra,  // part of it (partial or annular eclipse)
  kUmbra,     // none of it: eclipsed
};
const char* to_string(Illumination i);

// Cylindrical shadow: kUmbra or kSunlit. r_sat_km geocentric, sun_unit the Sun's direction,
// same frame (e.g. TEME).
Illumination shadow_cylindrical(Vec3 r_sat_km, Vec3 sun_unit);

struct Shadow {
  Illumination state;
  double sunlit_fraction;  // 1 sunlit .. 0 umbra: visible fraction of a uniform solar disk
};
// Conical umbra/penumbra. r_sat_km and r_sun_km geocentric, km, same frame. A satellite inside
// the Earth (|r| <= radius) reports kUmbra.
Shadow shadow_conical(Vec3 r_sat_km, Vec3 r_sun_km);

// The conical model's three angles, all seen from the satellite (rad): the apparent radius of
// the Sun's disk, that of the Earth's (kEarthShadowRadiusKm) and the separation of their
// centres. Fully sunlit iff separation >= sun + earth; umbra iff separation <= earth - sun.
// shadow_conical and the pass search's shadow margins (passes.cpp) both start from these.
struct ShadowDisks {
  bool inside_earth;  // |r_sat| <= kEarthShadowRadiusKm: the angles are not computed (0)
  double sun_rad;
  double earth_rad;
  double separation_rad;
};
ShadowDisks shadow_disks(Vec3 r_sat_km, Vec3 r_sun_km);

}  // namespace lazo
