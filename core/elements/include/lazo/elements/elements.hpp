// The mean orbital element record shared by TLE and OMM (CCSDS 502.0-B, SGP4 theory).
// Units are the ones of the formats themselves, named in each field; the propagator converts.
#pragma once

#include <cstddef>
#include <cstdint>

#include "lazo/time/instant.hpp"

namespace lazo {

inline constexpr std::size_t kNameCapacity = 64;        // OBJECT_NAME incl. NUL
inline constexpr std::size_t kDesignatorCapacity = 16;  // "1998-067A" / "98067A" incl. NUL

struct ElementSet {
  std::uint32_t norad_id = 0;                      // 1..999,999,999 (TLE: <= 339,999 via Alpha-5)
  char name[kNameCapacity] = {};                   // object name; empty when the source had none
  char intl_designator[kDesignatorCapacity] = {};  // as written in the source
  char classification = 'U';                       // U, C or S
  Instant epoch;                                   // UTC
  double mean_motion_rev_day = 0;                  // n0 (Kozai mean motion, rev/day)
  double eccentricity = 0;                         // e0
  double inclination_deg = 0;                      // i0
  double raan_deg = 0;                             // right ascension of the ascending node
  double arg_perigee_deg = 0;                      // omega0
  double mean_anomaly_deg = 0;                     // M0
  double mean_motion_dot_rev_day2 = 0;   // ndot/2 as in TLE line 1 (rev/day^2); not used by SGP4
  double mean_motion_ddot_rev_day3 = 0;  // nddot/6 as in TLE line 1 (rev/day^3); not used by SGP4
  double bstar_per_earth_radii = 0;      // B* drag term (1/earth radii)
  std::uint8_t ephemeris_type = 0;       // 0 (SGP4) as distributed
  std::uint32_t element_set_no = 0;      // 0..9999 in TLEs
  std::uint32_t rev_at_epoch = 0;        // revolution number at epoch
};

}  // namespace lazo
