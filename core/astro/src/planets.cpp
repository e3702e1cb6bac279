// Planets from the truncated VSOP87B, and the observed az/el of every body. See planets.hpp.
#include "lazo/astro/planets.hpp"

#include <cmath>

#include "lazo/astro/apparent.hpp"
#include "lazo/astro/moon.hpp"
#include "lazo/base/text.hpp"
#include "lazo/sky/precession.hpp"
#include "lazo/sky/sun.hpp"
#include "power_series.hpp"
#include "vsop87_table.hpp"

namespace lazo::astro {

namespace {

constexpr double kJulianDaysPerMillennium = 365250.0;
constexpr double kJulianDaysPerCentury = 36525.0;
// c in au per day.
constexpr double kLightAuPerDay = kSpeedOfLightKmS * 86400.0 / kAstronomicalUnitKm;
// Half-step of the central difference that gives the Earth's velocity: 0.5 day. Its error,
// (omega h)^2 / 6 of the velocity with omega = 2 pi / year, is 1e-5 of the 20.5" aberration.
constexpr double kVelocityHalfStepDays = 0.5;
constexpr int kLightTimeIterations = 3;

double series(const detail::VsopSeries (&by_power)[6], double tm) {
  return detail::sum_by_power(by_power, tm, [tm](const detail::VsopTerm& k) {
    return k.a * std::cos(k.b + k.c * tm);
  });
}

// Heliocentric rectangular position, VSOP87 ecliptic and equinox J2000, au.
Vec3 heliocentric_au(const detail::VsopBody& body, double tm) {
  const double l = series(body.series[0], tm);
  const double b = series(body.series[1], tm);
  const double r = series(body.series[2], tm);
  const double cb = std::cos(b);
  return r * Vec3{cb * std::cos(l), cb * std::sin(l), std::sin(b)};
}

// VSOP87 dynamical ecliptic J2000 -> FK5 equator J2000 (the matrix published with VSOP87,
// Bretagnon & Francou's VSOP87.doc).
Vec3 vsop_to_fk5(Vec3 e) {
  return {e.x + 0.000000440360 * e.y - 0.000000190919 * e.z,
          -0.000000479966 * e.x + 0.917482137087 * e.y - 0.397776982902 * e.z,
          0.397776982902 * e.y + 0.917482137087 * e.z};
}

const detail::VsopBody& vsop_body(Body b) {
  switch (b) {
    case Body::kVenus: return detail::kVsopVenus;
    case Body::kMars: return detail::kVsopMars;
    case Body::kJupiter: return detail::kVsopJupiter;
    case Body::kSaturn: return detail::kVsopSaturn;
    case Body::kMoon: break;
  }
  return detail::kVsopEarth;
}

Vec3 heliocentric_fk5_au(const detail::VsopBody& body, double tm) {
  return vsop_to_fk5(heliocentric_au(body, tm));
}

// The Sun's offset from the solar-system barycentre, FK5 J2000 equator, au: the reflex of Jupiter
// and Saturn (mass ratios of the IAU 2009 system). Uranus and Neptune, left out, move the Sun by
// 2e-3 au and 0.6 m/s at most.
Vec3 sun_barycentric_fk5_au(double tm) {
  constexpr double kJupiterMassRatio = 1.0 / 1047.348644;
  constexpr double kSaturnMassRatio = 1.0 / 3497.9018;
  const Vec3 reflex = kJupiterMassRatio * heliocentric_fk5_au(detail::kVsopJupiter, tm) +
                      kSaturnMassRatio * heliocentric_fk5_au(detail::kVsopSaturn, tm);
  return (-1.0 / (1.0 + kJupiterMassRatio + kSaturnMassRatio)) * reflex;
}

// The apparent geocentric planet, FK5 J2000 equator, au: the light time, then the annual
// aberration of the Earth's barycentric velocity (apparent.hpp's aberration, the stars' own).
Vec3 planet_apparent_fk5_au(Body b, double tm, const ApparentCorrections& c) {
  const detail::VsopBody& planet = vsop_body(b);
  const EarthBarycentric earth = earth_barycentric(tm * 1000.0);
  Vec3 geo = heliocentric_fk5_au(planet, tm) - earth.heliocentric_au;
  if (c.light_time) {
    // The light leaves the planet at t - tau and reaches the Earth at t.
    for (int k = 0; k < kLightTimeIterations; ++k) {
      const double tau_days = norm(geo) / kLightAuPerDay;
      geo = heliocentric_fk5_au(planet, tm - tau_days / kJulianDaysPerMillennium) -
            earth.heliocentric_au;
    }
  }
  if (!c.aberration) return geo;
  const double dist = norm(geo);
  return dist *
         astro_detail::aberrate((1.0 / dist) * geo, (1.0 / kLightAuPerDay) * earth.velocity_au_d);
}

// The geocentric Moon where the light now arriving left it (the annual aberration does not apply
// to it, moon.hpp), J2000 equator, km.
Vec3 moon_apparent_fk5_km(double tc, const ApparentCorrections& c) {
  Vec3 r = moon_equatorial_j2000_km(tc);
  if (c.light_time) {
    for (int k = 0; k < kLightTimeIterations; ++k) {
      const double tau_s = norm(r) / kSpeedOfLightKmS;
      r = moon_equatorial_j2000_km(tc - tau_s / (86400.0 * kJulianDaysPerCentury));
    }
  }
  return r;
}

}  // namespace

const char* to_string(Body b) {
  switch (b) {
    case Body::kMoon: return "moon";
    case Body::kVenus: return "venus";
    case Body::kMars: return "mars";
    case Body::kJupiter: return "jupiter";
    case Body::kSaturn: return "saturn";
  }
  return "unknown";
}

Result<Body, AstroError> body_from_name(std::string_view name) {
  for (Body b : kBodies) {
    if (iequals(name, to_string(b))) return b;
  }
  return fail(AstroError::kUnknownBody);
}

Result<Vec3, AstroError> apparent_gcrs_km(Body b, Instant t, const ApparentCorrections& c) {
  if (t < kAstroFirstInstant || t > kAstroLastInstant) return fail(AstroError::kDateRange);
  const double tc = tt_centuries_j2000(t);
  const Vec3 fk5_km = b == Body::kMoon
                          ? moon_apparent_fk5_km(tc, c)
                          : kAstronomicalUnitKm * planet_apparent_fk5_au(b, tc / 10.0, c);
  // FK5 J2000 -> ICRS axes: the frame bias undone (0.023"), so that the stars' route applies it.
  return mul_transposed(lazo::astro_detail::frame_bias(), fk5_km);
}

Result<ObservedAzEl, AstroError> observed_az_el(Body b, Instant t, double dut1_s,
                                                const StationFrame& station,
                                                const RefractionSettings& refraction,
                                                const ApparentCorrections& c) {
  lazo::astro_detail::Steps steps;
  steps.nutation = c.nutation;
  steps.diurnal_aberration = c.diurnal_aberration;
  const auto epoch = lazo::astro_detail::astro_epoch_steps(t, dut1_s, steps);
  if (!epoch) return fail(epoch.error());
  const auto r = apparent_gcrs_km(b, t, c);
  if (!r) return fail(r.error());
  return lazo::astro_detail::observe_apparent(*r, true, *epoch, station, refraction);
}

}  // namespace lazo::astro

namespace lazo {

EarthBarycentric earth_barycentric(double tt_years_j2000) {
  using astro::heliocentric_fk5_au;
  using astro::kJulianDaysPerMillennium;
  using astro::kVelocityHalfStepDays;
  using astro::sun_barycentric_fk5_au;
  const double tm = tt_years_j2000 / 1000.0;
  const auto barycentric = [](double t) {
    return heliocentric_fk5_au(astro::detail::kVsopEarth, t) + sun_barycentric_fk5_au(t);
  };
  const double h = kVelocityHalfStepDays / kJulianDaysPerMillennium;
  EarthBarycentric out{};
  out.heliocentric_au = heliocentric_fk5_au(astro::detail::kVsopEarth, tm);
  out.position_au = out.heliocentric_au + sun_barycentric_fk5_au(tm);
  out.velocity_au_d = (1.0 / (2.0 * kVelocityHalfStepDays)) *
                      (barycentric(tm + h) - barycentric(tm - h));
  return out;
}

}  // namespace lazo
