// Visible intervals and magnitudes: the magnitude formula against hand
// computations, and `lazo passes` visible start/end against an independent oracle
// (tests/tools/visible_oracle.py: Skyfield's SGP4 and is_sunlit, ERFA's Sun).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "lazo/host/app/pass_select.hpp"
#include "tools/cli_runner.hpp"

using lazo::test::run_lazo;

namespace {
constexpr double kPi = 3.14159265358979323846;
}

TEST(Magnitude, DiffuseSphereByHand) {
  // At the standard conditions (1000 km, phase 90 deg) the magnitude is the standard one:
  // sin(90) + (pi - pi/2) cos(90) = 1, 5 log10(1000) - 15 = 0.
  EXPECT_NEAR(lazo::app::satellite_magnitude(-1.8, 1000.0, kPi / 2), -1.8, 1e-12);
  // Twice the range: + 5 log10(2) = +1.50515.
  EXPECT_NEAR(lazo::app::satellite_magnitude(-1.8, 2000.0, kPi / 2), -1.8 + 1.505150, 1e-6);
  // Full phase (phi = 0): the phase function is pi, -2.5 log10(pi) = -1.242874.
  EXPECT_NEAR(lazo::app::satellite_magnitude(0.0, 1000.0, 0.0), -1.242874, 1e-6);
  // ISS-like: std -1.8 at 500 km, phase 60 deg: sin 60 + (2 pi / 3) cos 60 = 0.866025 + 1.047198
  // = 1.913223; m = -1.8 - 15 + 5 * 2.698970 - 2.5 * 0.281766 = -3.305150 - 0.704415 = -4.009565.
  EXPECT_NEAR(lazo::app::satellite_magnitude(-1.8, 500.0, kPi / 3), -4.009565, 1e-5);
  // Phase 180 deg: the unlit side, no magnitude.
  EXPECT_TRUE(std::isnan(lazo::app::satellite_magnitude(-1.8, 1000.0, kPi)));
}

TEST(Magnitude, FromTheConfigTableAtVisibleMax) {
  const std::string toml = lazo::test::write_temp(
      "mag.toml",
      "[station.unsam]\nlatitude = -34.587353\nlongitude = -58.520116\nheight_m = 25\n"
      "[magnitude]\n25544 = -1.8\n");
  const std::string base = "passes --elements " + std::string(LAZO_SOURCE_DIR) +
                           "/data/reference.tle --sat iss --station unsam --from "
                           "2022-08-22T19:19:26Z --hours 24 --format json --config ";
  const auto r = run_lazo(base + toml);
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  int with_mag = 0;
  for (const auto& p : j) {
    if (p["visible"].is_null()) {
      EXPECT_TRUE(p["magnitude"].is_null());
      continue;
    }
    ASSERT_TRUE(p["magnitude"].is_number()) << p.dump();
    const double m = p["magnitude"].get<double>();
    const double range = p["visible"]["max"]["range_km"].get<double>();
    // The phase function lies in (0, pi]: m - (std - 15 + 5 log10 range) in [-1.243, +inf).
    EXPECT_GE(m - (-1.8 - 15 + 5 * std::log10(range)), -1.2429) << p.dump();
    EXPECT_LT(m, 6.0);
    ++with_mag;
  }
  EXPECT_GE(with_mag, 1);
  // Without the table: no magnitude anywhere.
  const auto n = run_lazo(base + std::string(LAZO_SOURCE_DIR) + "/data/lazo.toml");
  ASSERT_EQ(n.rc, 0) << n.err;
  for (const auto& p : nlohmann::json::parse(n.out)) EXPECT_TRUE(p["magnitude"].is_null());
  // A bad key or value is refused with the config file and key named.
  const std::string bad = lazo::test::write_temp("badmag.toml", "[magnitude]\niss = -1.8\n");
  const auto b = run_lazo(base + bad);
  EXPECT_EQ(b.rc, 2);
  EXPECT_NE(b.err.find("magnitude.iss"), std::string::npos) << b.err;
}

namespace {
struct OracleInterval {
  double start, end;
  std::string start_kind, end_kind;
  double sun_rate_start, sun_rate_end;
};

bool run_capture(const std::string& cmd, std::string* out) {
  FILE* f = popen(cmd.c_str(), "r");
  if (f == nullptr) return false;
  char buf[4096];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, f)) > 0) out->append(buf, n);
  return pclose(f) == 0;
}

double unix_of(const std::string& iso) {
  std::tm tm{};
  int ms = 0;
  std::sscanf(iso.c_str(), "%d-%d-%dT%d:%d:%d.%dZ", &tm.tm_year, &tm.tm_mon, &tm.tm_mday,
              &tm.tm_hour, &tm.tm_min, &tm.tm_sec, &ms);
  tm.tm_year -= 1900;
  tm.tm_mon -= 1;
  return static_cast<double>(timegm(&tm)) + ms * 1e-3;
}

// Tolerance for one end, by what bounds it (docs/passes.md "Visible interval"):
//   elevation  the AOS/LOS agreement with Skyfield (test_passes: a few ms), 0.05 s;
//   shadow     lazo's Sun (Meeus) is within 0.0095 deg = 1.7e-4 rad of ERFA's; the shadow
//              margin moves at the satellite's angular rate (~1.1e-3 rad/s for the ISS):
//              <= 0.15 s, 0.2 s;
//   dark       the same 0.0095 deg (0.012 with aberration rounding) over the Sun's altitude
//              rate at that instant (0.002-0.004 deg/s: seconds), + 0.05 s.
double tolerance_s(const std::string& kind, double sun_rate) {
  if (kind == "shadow") return 0.2;
  if (kind == "dark") return 0.012 / sun_rate + 0.05;
  return 0.05;
}
}  // namespace

TEST(Visible, MatchesSkyfieldAndErfa) {
  const std::string py = LAZO_PYTHON;
  if (py.empty()) GTEST_SKIP() << "no system python (/usr/bin/python3)";
  if (std::system((py + " -c 'import skyfield, erfa, numpy' 2>/dev/null").c_str()) != 0)
    GTEST_SKIP()
        << "python3-skyfield / python3-erfa not installed (scripts/bootstrap installs them)";
  const std::string l1 = "1 25544U 98067A   22234.80516302  .00007508  00000+0  13799-3 0  9999";
  const std::string l2 = "2 25544  51.6443   6.5497 0005169 147.0432 333.3572 15.50290805355518";
  const std::string tle = lazo::test::write_temp("vis_iss.tle",
                                                 "ISS (ZARYA)\n" + l1 + "\n" + l2 + "\n");
  struct Case {
    const char* station;  // LAT,LON,H
    double hours, min_el, twilight;
  };
  // Buenos Aires (winter evenings: shadow-bounded), London (summer: a twilight-bounded end),
  // Madrid at 5 deg with a -9 deg limit (passes that leave the shadow).
  const Case cases[] = {{"-34.587353,-58.520116,25", 48, 0, -6},
                        {"51.48,0.0,20", 36, 0, -6},
                        {"40.4,-3.7,650", 36, 5, -9}};
  const double from_unix = 1661196000;  // 2022-08-22T19:20:00Z
  std::size_t compared = 0;
  double worst[3] = {0, 0, 0};  // elevation, shadow, dark: max |lazo - oracle| s
  int kinds_seen[3] = {0, 0, 0};
  for (const Case& c : cases) {
    std::string st = c.station;
    for (char& ch : st)
      if (ch == ',') ch = ' ';
    char args[512];
    std::snprintf(args, sizeof args, " %s %.0f %g %g %g", st.c_str(), from_unix, c.hours, c.min_el,
                  c.twilight);
    std::string out;
    ASSERT_TRUE(run_capture(py + " " + LAZO_SOURCE_DIR + "/tests/tools/visible_oracle.py '" + l1 +
                                "' '" + l2 + "'" + args,
                            &out))
        << out;
    std::istringstream in(out);
    std::string word;
    double dut1 = 0;
    in >> word >> dut1;
    ASSERT_EQ(word, "dut1");
    std::vector<OracleInterval> oracle;
    OracleInterval o;
    while (in >> o.start >> o.end >> o.start_kind >> o.end_kind >> o.sun_rate_start >>
           o.sun_rate_end)
      oracle.push_back(o);
    char cmd[512];
    std::snprintf(cmd, sizeof cmd,
                  "passes --elements %s --sat 25544 --station %s --from 2022-08-22T19:20:00Z "
                  "--hours %g --min-el %g --twilight %g --dut1 %.6f --visible --format json",
                  tle.c_str(), c.station, c.hours, c.min_el, c.twilight, dut1);
    const auto r = run_lazo(cmd);
    ASSERT_EQ(r.rc, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    ASSERT_EQ(j.size(), oracle.size()) << c.station << "\n" << out << "\n" << r.out;
    for (std::size_t k = 0; k < oracle.size(); ++k) {
      const auto& v = j[k]["visible"];
      ASSERT_TRUE(v.is_object());
      EXPECT_EQ(v["intervals"], 1);
      const double ds = unix_of(v["start"]["utc"].get<std::string>()) - oracle[k].start;
      const double de = unix_of(v["end"]["utc"].get<std::string>()) - oracle[k].end;
      const auto check = [&](double d, const std::string& kind, double rate, const char* which) {
        const int ki = kind == "shadow" ? 1 : kind == "dark" ? 2 : 0;
        ++kinds_seen[ki];
        worst[ki] = std::max(worst[ki], std::fabs(d));
        EXPECT_LE(std::fabs(d), tolerance_s(kind, rate))
            << c.station << " interval " << k << " " << which << " (" << kind << "): " << d << " s";
      };
      check(ds, oracle[k].start_kind, oracle[k].sun_rate_start, "start");
      check(de, oracle[k].end_kind, oracle[k].sun_rate_end, "end");
      ++compared;
    }
  }
  EXPECT_GE(compared, 5u);
  EXPECT_GT(kinds_seen[0], 0);
  EXPECT_GT(kinds_seen[1], 0);
  EXPECT_GT(kinds_seen[2], 0);  // at least one twilight-bounded end
  std::printf(
      "[ oracle ] %zu visible intervals: max |d| elevation-bounded %.4f s (%d ends), "
      "shadow-bounded %.4f s (%d), "
      "twilight-bounded %.4f s (%d)\n",
      compared, worst[0], kinds_seen[0], worst[1], kinds_seen[1], worst[2], kinds_seen[2]);
}
