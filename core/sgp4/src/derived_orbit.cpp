// Derived orbit quantities of an element set, with SGP4's own un-Kozai and WGS-72 constants,
// so that the numbers agree with what the propagator uses (Vallado's sgp4init: a, alta, altp).
#include <cmath>
#include <limits>

#include "lazo/sgp4/sgp4.hpp"

namespace lazo {

DerivedOrbit derive_orbit(const ElementSet& e) {
  constexpr double kTwoPi = 2.0 * 3.14159265358979323846;
  const sgp4::GravityModel g = sgp4::gravity_model(sgp4::Gravity::kWgs72);
  const sgp4::UnKozai uk = sgp4::un_kozai(sgp4::mean_motion_rad_min(e.mean_motion_rev_day),
                                          e.eccentricity, sgp4::deg_to_rad(e.inclination_deg),
                                          sgp4::Gravity::kWgs72);
  if (!(uk.n0_rad_min > 0.0) || !std::isfinite(uk.a0_er)) {
    // No error channel here: invalid elements (n0 <= 0, e0 outside [0, 1)) give NaNs.
    const double nan = std::numeric_limits<double>::quiet_NaN();
    return DerivedOrbit{nan, nan, nan, nan};
  }
  // a0'' in earth radii; perigee/apogee altitudes above the WGS-72 equatorial radius.
  const double a_er = uk.a0_er;
  DerivedOrbit d{};
  d.period_min = kTwoPi / uk.n0_rad_min;
  d.semi_major_axis_km = a_er * g.radius_km;
  d.perigee_alt_km = (a_er * (1.0 - e.eccentricity) - 1.0) * g.radius_km;
  d.apogee_alt_km = (a_er * (1.0 + e.eccentricity) - 1.0) * g.radius_km;
  return d;
}

}  // namespace lazo
