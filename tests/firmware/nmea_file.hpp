// NMEA a receiver would send, for the GPS tests (test_gps, test_board_gps): one second of
// RMC + GGA + GSV per line group, checksums computed here.
#pragma once

#include <cstdio>
#include <string>
#include <vector>

#include "lazo/time/instant.hpp"

namespace lazo::test {

inline const Instant kGps0 = *parse_iso8601("2022-08-22T19:30:00Z", 20);

inline std::string nmea_sentence(const std::string& body) {
  unsigned x = 0;
  for (char c : body) x ^= static_cast<unsigned char>(c);
  char hex[4];
  std::snprintf(hex, sizeof hex, "%02X", x);
  return "$" + body + "*" + hex;
}

// San Martin, Buenos Aires: 34 deg 35.24118' S, 58 deg 31.20696' W, 11.0 m MSL, N = +14.0 m
// (ellipsoidal height 25.0 m). `nofix`: first seconds without a fix (status V, quality 0), as
// a receiver starts.
inline std::vector<std::string> nmea_file(int seconds, int nofix, Instant t0 = kGps0) {
  std::vector<std::string> lines;
  for (int k = 0; k < seconds; ++k) {
    const CivilTime c = to_civil(t0 + static_cast<std::int64_t>(k) * kMicrosPerSecond);
    char hms[16], dmy[16];
    std::snprintf(hms, sizeof hms, "%02d%02d%02d.00", c.hour, c.minute, c.second);
    std::snprintf(dmy, sizeof dmy, "%02d%02d%02d", c.day, c.month, c.year % 100);
    const bool fix = k >= nofix;
    lines.push_back(nmea_sentence(std::string("GNRMC,") + hms +
                                  (fix ? ",A,3435.24118,S,05831.20696,W,0.011,," : ",V,,,,,,,") +
                                  dmy + ",,," + (fix ? "A" : "N") + ",V"));
    lines.push_back(nmea_sentence(
        std::string("GNGGA,") + hms +
        (fix ? ",3435.24118,S,05831.20696,W,1,09,0.92,11.0,M,14.0,M,," : ",,,,,0,00,99.99,,,,,,")));
    lines.push_back(nmea_sentence("GPGSV,1,1,03,05,40,120,38,12,65,210,42,25,22,310,30"));
  }
  return lines;
}

}  // namespace lazo::test
