// Venus, Mars, Jupiter and Saturn from a truncated VSOP87, and the one call that turns any of
// them, or the Moon, into the azimuth and elevation a station observes.
//
// Planets: VSOP87B (Bretagnon & Francou 1988), heliocentric ecliptic L, B, R of the Earth and the
// planet, dynamical ecliptic and equinox J2000, truncated by scripts/gen_astro_tables.py (its
// generated table states the thresholds and the truncation error it measured, < 1.1" geocentric
// 1990..2050). The apparent place:
//   1. light time: the planet at t - tau, the Earth at t, tau = |planet - Earth| / c, iterated;
//   2. annual aberration: the Earth's barycentric velocity, the Earth of apparent.hpp (this
//      VSOP87 Earth, with the Sun's reflex on Jupiter and Saturn), relativistic, as for the stars;
//   3. VSOP87 ecliptic -> FK5 J2000 equator (the rotation given with VSOP87) -> ICRS axes (the
//      frame bias undone).
// Not applied: the gravitational deflection by the Sun (< 0.01" more than 10 deg from the Sun,
// 0.4" at 1 deg).
//
// The Moon: moon.hpp (a truncated ELP/MPP02, 1.1" of truncation error), at t - tau (its light
// time, 1.3 s), taken as FK5 J2000 and brought to ICRS axes the same way.
//
// Observed az/el: the geocentric apparent position in km takes the stars' route (apparent.hpp,
// astro_detail::observe_apparent): frame bias, IAU 1976 precession, IAU 1980 nutation, apparent
// sidereal time of UT1, the station (frames.hpp, polar motion) minus whose position gives the
// topocentric parallax (~1 deg for the Moon, up to 32" for Venus), the diurnal aberration
// (<= 0.32") and refraction.hpp.
// Against PyEphem (python3-ephem; full VSOP87, Chapront's theory for Jupiter and Saturn, a Moon
// within 1.1" of ELP/MPP02), airless, 6 stations x 80 dates 1990..2050: within 0.6" for the Moon
// and 1.2" for the planets without the diurnal aberration, which PyEphem does not apply; with it
// (lazo's output) 0.8" and 1.4" (tests/core/astro/test_planets.cpp).
//
// Time: t is UTC; TT through the leap-second table, TDB = TT (< 2 ms); UT1 = UTC + dut1_s.
// Freestanding: no heap, no exceptions, no I/O; errors are values.
#pragma once

#include <cstdint>
#include <string_view>

#include "lazo/astro/apparent.hpp"
#include "lazo/base/math.hpp"
#include "lazo/base/result.hpp"
#include "lazo/sky/frames.hpp"
#include "lazo/sky/refraction.hpp"
#include "lazo/time/instant.hpp"

namespace lazo::astro {

enum class Body : std::uint8_t { kMoon, kVenus, kMars, kJupiter, kSaturn };
inline constexpr Body kBodies[] = {Body::kMoon, Body::kVenus, Body::kMars, Body::kJupiter,
                                   Body::kSaturn};
// "moon", "venus", "mars", "jupiter", "saturn".
const char* to_string(Body b);

// Case-insensitive: "Mars", "MOON", ...
Result<Body, AstroError> body_from_name(std::string_view name);

// Which corrections make the apparent place (all on for pointing; each flag exists so that the
// tests can show what leaving it out costs).
struct ApparentCorrections {
  bool light_time = true;          // all bodies
  bool aberration = true;          // the planets (the Moon has none, moon.hpp)
  bool nutation = true;            // all bodies
  bool diurnal_aberration = true;  // all bodies
};

// The apparent geocentric position, ICRS axes (GCRS), km: direction and geometric distance.
Result<Vec3, AstroError> apparent_gcrs_km(Body b, Instant t, const ApparentCorrections& c = {});

// The stars' result (apparent.hpp): az, observed and unrefracted elevation, the ENU direction and
// the range from the station.
using ObservedAzEl = lazo::ObservedAzEl;
// Where the station sees the body at t: the function the align tool calls for each body.
Result<ObservedAzEl, AstroError> observed_az_el(Body b, Instant t, double dut1_s,
                                                const StationFrame& station,
                                                const RefractionSettings& refraction = {},
                                                const ApparentCorrections& c = {});

}  // namespace lazo::astro
