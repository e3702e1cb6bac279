// Where a star (or any fixed ICRS direction) is seen from a station: the observed azimuth and
// elevation, topocentric and refracted, at a UTC instant. The chain is the classical one
// (IERS Conventions, Astronomical Almanac sec. B), in the order ERFA's atco13 applies it:
//
//   1. space motion: the catalog place moved linearly by its proper motion and radial velocity
//      over TT Julian years since J2000.0, and the annual parallax from the Earth's barycentric
//      position (ERFA pmpx's model, with its Roemer delay of the epoch);
//   2. light deflection by the Sun (first order, 1.75" at the limb, 4 mas at 90 deg);
//   3. annual aberration from the Earth's barycentric velocity (relativistic form, ~20.5");
//   4. frame bias (ICRS -> J2000 mean, IERS 2003 values, 0.023"), IAU 1976 precession and IAU
//      1980 nutation (lazo/sky/precession.hpp): the true equator and equinox of date;
//   5. Earth rotation: Greenwich apparent sidereal time = GMST82 of UT1 + the equation of the
//      equinoxes with its 1994 terms (IAU 1982/1994), then the station's horizon frame in PEF
//      with polar motion (StationFrame of lazo/sky/frames.hpp);
//   6. diurnal aberration from the station's velocity omega x r (<= 0.32");
//   7. refraction with the station's pressure and temperature: the A tan z + B tan^3 z model
//      of SOFA / ERFA (tan_z_refraction of lazo/sky/refraction.hpp, dry air at 0.55 um).
//
// The Earth is the planets' (planets.hpp): the truncated VSOP87B Earth, heliocentric, made
// barycentric by the Sun's reflex on Jupiter and Saturn (VSOP87 too); its velocity by a central
// difference. Measured against ERFA's epv00 1990-2050 (tests/core/astro/test_apparent.cpp):
// velocity within 0.001 km/s, i.e. 0.001" of aberration; position within 0.003 au
// (Uranus and Neptune left out), i.e. < 0.002" of the largest parallax (alpha Cen, 0.74").
// Against erfa.atco13 (IAU 2006/2000A, CIO based) the unrefracted place agrees to 0.07" max,
// 0.03" rms, for 20 stars x 5 stations x 1990-2050 (measured by the test), IAU 1976/1980 and
// the Earth model included.
//
// Steps 5-7 are the one route from a geocentric apparent place to the observed az/el for every
// target of this module: the Moon and the planets (planets.hpp) take it too, with their
// geocentric position in km so that the station's offset gives their parallax.
//
// Refraction is lazo's (Saemundsson, pressure/temperature scaled), not ERFA's A tan z + B tan^3 z:
// Saemundsson gives 3-8" more than ERFA's refco between 15 and 45 deg (a 0.1' formula), < 1"
// above 75 deg, and they part by arcminutes near the horizon.
//
// Freestanding: no heap, no exceptions, no I/O; errors are values.
#pragma once

#include <cstdint>

#include "lazo/astro/stars.hpp"
#include "lazo/base/math.hpp"
#include "lazo/base/result.hpp"
#include "lazo/sky/frames.hpp"
#include "lazo/sky/refraction.hpp"
#include "lazo/time/instant.hpp"

namespace lazo {

// The errors of the whole module (stars, the Moon, the planets).
enum class AstroError : std::uint8_t {
  kNonFinite,       // a NaN or infinite input
  kDut1Range,       // |UT1 - UTC| > kMaxDut1S
  kDecRange,        // |dec| > 90 deg
  kParallaxRange,   // parallax negative or > 1000 mas (no star is nearer than 1.3 pc)
  kElevationRange,  // inverse: |el| > 90 deg
  kDateRange,       // outside kAstroFirstInstant..kAstroLastInstant
  kUnknownBody,     // a name that is none of planets.hpp's bodies
};
const char* to_string(AstroError e);

// The span every target of the module is computed in: the truncated VSOP87 series (the Earth
// of every apparent place, the planets) and ELP (the Moon) were checked 1990..2050 and their
// truncation chosen for 1900..2100; outside it an instant is refused.
inline constexpr Instant kAstroFirstInstant = Instant::from_unix_s(-2208988800);  // 1900-01-01
inline constexpr Instant kAstroLastInstant = Instant::from_unix_s(4102444800);    // 2100-01-01
// |UT1 - UTC| allowed: wider than the +-0.9 s of today's UTC, because UTC will stop following
// UT1 (leap seconds end by 2035) and dates decades ahead need a UT1 - UTC of tens of seconds.
inline constexpr double kMaxDut1S = 200.0;

// Everything of the apparent place that depends only on the instant (not on the star or the
// station): build it once per instant and use it for every star.
struct AstroEpoch {
  Instant utc;
  double dut1_s = 0;
  double tt_years_j2000 = 0;  // TT Julian years since J2000.0 (TDB - TT < 2 ms is ignored)
  Vec3 earth_bary_au;         // Earth's barycentric position, ICRS axes, au
  Vec3 earth_bary_v_c;        // its barycentric velocity in units of c
  Vec3 sun_from_earth_unit;   // unit vector Earth -> Sun, ICRS axes
  double sun_distance_au = 1;
  Mat3 icrs_to_pef;        // R3(GAST) N P B: an ICRS direction -> the Earth-fixed PEF frame
  double gast_rad = 0;     // Greenwich apparent sidereal time
  double omega_rad_s = 0;  // Earth rotation rate for the diurnal aberration
};
Result<AstroEpoch, AstroError> astro_epoch(Instant utc, double dut1_s);

// The Earth of the comment above (planets.hpp's VSOP87 Earth), at TT Julian years since J2000.0.
// Axes: the FK5 J2000 equator, which is ICRS to 0.023" (irrelevant for these vectors).
struct EarthBarycentric {
  Vec3 position_au;      // barycentric
  Vec3 velocity_au_d;    // barycentric, au per day
  Vec3 heliocentric_au;  // heliocentric position (the Sun's direction for the deflection)
};
EarthBarycentric earth_barycentric(double tt_years_j2000);

struct ObservedAzEl {
  double az_deg;              // from north through east, [0, 360)
  double el_deg;              // observed: with refraction (= el_unrefracted_deg for kNone)
  double el_unrefracted_deg;  // topocentric, all of steps 1-6, no refraction
  Vec3 enu_unit;              // the unrefracted direction, ENU (east, north, up)
  double range_km = 0;        // station to target for a target at a finite distance, else 0
};

// A catalog star (steps 1-7).
Result<ObservedAzEl, AstroError> observe_star(const CatalogStar& star, const AstroEpoch& epoch,
                                              const StationFrame& station,
                                              const RefractionSettings& refraction);
// A bare ICRS/J2000 direction, e.g. a plate-solved field centre: no proper motion, no parallax
// (steps 2-7).
Result<ObservedAzEl, AstroError> observe_icrs(double ra_deg, double dec_deg,
                                              const AstroEpoch& epoch, const StationFrame& station,
                                              const RefractionSettings& refraction);

// The inverse of observe_icrs: the ICRS direction whose observed place is (az, el) -- where a
// mount's pointing is on the sky, to compare with a plate solve. el_deg is observed (refracted
// with `refraction`); the refraction is inverted exactly (the same A tan z + B tan^3 z model,
// solved by iteration), the aberrations and deflection by fixed-point iteration: the round trip
// closes to < 1e-6".
struct IcrsDirection {
  double ra_deg;  // [0, 360)
  double dec_deg;
};
Result<IcrsDirection, AstroError> icrs_from_observed(double az_deg, double el_deg,
                                                     const AstroEpoch& epoch,
                                                     const StationFrame& station,
                                                     const RefractionSettings& refraction);

// The steps one by one, for tests that remove one and for callers that need a part.
namespace astro_detail {
// Step 1: the catalog direction (unit, ICRS) moved to the epoch and seen from the Earth.
Vec3 space_motion(const CatalogStar& star, const AstroEpoch& epoch);
// Steps 2-3: light deflection and annual aberration of a geocentric ICRS unit direction.
Vec3 deflect(Vec3 p, const AstroEpoch& epoch);
// Aberration of the unit direction q for an observer moving at v (in units of c), relativistic.
Vec3 aberrate(Vec3 q, Vec3 v_c);
Vec3 deflect_and_aberrate(Vec3 p, const AstroEpoch& epoch);
// Step 6: diurnal aberration of a unit direction in PEF, station velocity omega x r.
Vec3 diurnal_aberration(Vec3 p_pef, const AstroEpoch& epoch, const StationFrame& station);
// The frame bias B, ICRS -> J2000 mean equator: r_j2000 = B r_icrs.
Mat3 frame_bias();
// Steps 5-7, the shared route: r_gcrs is the geocentric apparent place in ICRS axes, a unit
// direction (finite_distance false: a star, the parallax already applied) or a position in km
// (finite_distance true: the Moon, a planet; the station is subtracted, range_km is set).
ObservedAzEl observe_apparent(Vec3 r_gcrs, bool finite_distance, const AstroEpoch& epoch,
                              const StationFrame& station, const RefractionSettings& refraction);
// Which steps run (all by default): a test turns one off and checks that ERFA then disagrees.
struct Steps {
  bool parallax = true;
  bool deflection = true;
  bool annual_aberration = true;
  bool frame_bias = true;
  bool nutation = true;
  bool diurnal_aberration = true;
};
// The epoch with the steps of `steps` (diurnal_aberration acts through epoch.omega_rad_s).
Result<AstroEpoch, AstroError> astro_epoch_steps(Instant utc, double dut1_s, const Steps& steps);
Result<ObservedAzEl, AstroError> observe_star_steps(const CatalogStar& star,
                                                    const AstroEpoch& epoch,
                                                    const StationFrame& station,
                                                    const RefractionSettings& refraction,
                                                    const Steps& steps);
}  // namespace astro_detail

}  // namespace lazo
