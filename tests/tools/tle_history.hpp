// A synthetic history of element sets for the `lazo tle-age` tests: the reference ISS element
// set (data/reference.tle) repeated every step_h hours as OMM CSV rows, the mean anomaly
// advanced by the mean motion. The sets disagree only through SGP4's secular terms (node and
// perigee drift are not carried over), so the differences grow with the age, mostly along-track.
#pragma once

#include <cmath>
#include <cstdio>
#include <string>

namespace lazo::test {

inline std::string iss_history_csv(int count, double step_h) {
  std::string c =
      "OBJECT_NAME,OBJECT_ID,EPOCH,MEAN_MOTION,ECCENTRICITY,INCLINATION,RA_OF_ASC_NODE,ARG_OF_"
      "PERICENTER,MEAN_ANOMALY,EPHEMERIS_TYPE,"
      "CLASSIFICATION_TYPE,NORAD_CAT_ID,ELEMENT_SET_NO,REV_AT_EPOCH,BSTAR,MEAN_MOTION_DOT,MEAN_"
      "MOTION_DDOT\n";
  const double n = 15.50290805;  // rev/day
  for (int k = 0; k < count; ++k) {
    const double h = k * step_h;
    const double m = std::fmod(333.3572 + 360.0 * n * h / 24.0, 360.0);
    const int hh = static_cast<int>(h);
    const int mm = static_cast<int>(std::lround((h - hh) * 60));
    char row[400];
    std::snprintf(row, sizeof row,
                  "ISS "
                  "(ZARYA),1998-067A,2022-08-%02dT%02d:%02d:00.000000,%.8f,.0005169,51.6443,6.5497,"
                  "147.0432,%.4f,0,U,25544,999,35551,.13799E-3,.7508E-4,0\n",
                  22 + hh / 24, hh % 24, mm, n, m);
    c += row;
  }
  return c;
}

}  // namespace lazo::test
