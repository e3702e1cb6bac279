// The reference design's ISS element set seen from its station (San Martin, Buenos Aires),
// geometric, UT1 = UTC: the track the planner, backlash and plot tests plan passes from.
#pragma once

#include <gtest/gtest.h>

#include <cstring>

#include "core/sgp4_status.hpp"
#include "lazo/elements/tle.hpp"
#include "lazo/plan/planner.hpp"
#include "lazo/sgp4/sgp4.hpp"
#include "lazo/sky/frames.hpp"
#include "lazo/sky/refraction.hpp"
#include "lazo/time/instant.hpp"
#include "lazo/wire/element_record.hpp"

namespace lazo::test {

inline const char* const kIss1 =
    "1 25544U 98067A   22234.80516302  .00007508  00000+0  13799-3 0  9999";
inline const char* const kIss2 =
    "2 25544  51.6443   6.5497 0005169 147.0432 333.3572 15.50290805355518";

inline Instant iso(const char* s) {
  const auto r = parse_iso8601(s, std::strlen(s));
  EXPECT_TRUE(r.has_value()) << s;
  return *r;
}

inline ElementSet iss_elements() {
  const auto e = parse_tle(kIss1, std::strlen(kIss1), kIss2, std::strlen(kIss2));
  EXPECT_TRUE(e.has_value());
  return *e;
}

// The reference station as the board stores it (25 m, dUT1 -0.0214 s, standard refraction,
// 0 deg threshold, 30 deg Sun exclusion).
inline StationRecord unsam_station() {
  StationRecord s{};
  s.station = Geodetic{-34.587353, -58.520116, 25.0};
  s.dut1_s = -0.0214;
  s.refraction = refraction_standard();
  s.min_elevation_deg = 0.0;
  s.sun_exclusion_deg = 30.0;
  return s;
}

// The ENU direction of the satellite from the station (a TrackFunction).
struct IssTrack {
  sgp4::Propagator prop;
  StationFrame station;
  Result<Vec3, TrackGap> operator()(Instant t) const {
    sgp4::StateTeme st{};
    if (sgp4::testing::propagate_into(prop, t, &st) != sgp4::Status::kOk)
      return fail(TrackGap::kUnavailable);
    return enu_km(station, earth_rotation_at(t, 0.0), vec3_from(st.r_km));
  }
};

inline IssTrack iss_track() {
  const auto p = sgp4::Propagator::create(iss_elements());
  EXPECT_TRUE(p.has_value());
  Geodetic g{};
  g.lat_deg = -34.587353;
  g.lon_deg = -58.520116;
  const auto st = make_station_frame(g);
  EXPECT_TRUE(st.has_value());
  return IssTrack{*p, *st};
}

}  // namespace lazo::test
