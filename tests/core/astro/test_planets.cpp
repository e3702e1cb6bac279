// The Moon and the planets (astro/moon.hpp, astro/planets.hpp): the complete ELP/MPP02, the
// names, the errors, and the observed az/el against PyEphem (python3-ephem, run through
// scripts/astro_pyephem_oracle.py) for 6 stations x 80 dates 1990..2050 x 5 bodies, with each
// correction left out in turn to show that the comparison would catch its absence.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "lazo/astro/apparent.hpp"
#include "lazo/astro/moon.hpp"
#include "lazo/astro/planets.hpp"
#include "lazo/sky/precession.hpp"
#include "lazo/sky/sun.hpp"

using namespace lazo;
using namespace lazo::astro;

namespace {

Instant at(const char* iso) {
  const std::string s = iso;
  return *parse_iso8601(s.data(), s.size());
}

struct Station {
  const char* name;
  Geodetic g;
};
// Both hemispheres, the equator, the Arctic, sea level to 4.2 km.
const Station kStations[] = {
    {"Munich", {48.15, 11.57, 520.0}},       {"Cape Town", {-33.93, 18.42, 10.0}},
    {"Mauna Kea", {19.82, -155.47, 4200.0}}, {"Tromso", {69.65, 18.96, 100.0}},
    {"Sydney", {-33.87, 151.21, 50.0}},      {"Quito", {-0.18, -78.47, 2850.0}},
};
constexpr int kDates = 80;

// Dates spread over 1990..2050 with a fixed pseudo-random phase (an LCG), so that the hours of
// the day and the positions of the bodies vary.
Instant case_instant(int k) {
  const std::int64_t first = at("1990-01-01T00:00:00Z").utc_us;
  const std::int64_t last = at("2050-12-31T00:00:00Z").utc_us;
  std::uint64_t state = std::uint64_t{0x9E3779B97F4A7C15} * static_cast<std::uint64_t>(k + 1);
  state ^= state >> 29;
  const double jitter = static_cast<double>(state % 1000000) / 1e6;
  const double frac = (k + jitter) / kDates;
  return Instant{first + static_cast<std::int64_t>(frac * static_cast<double>(last - first))};
}

struct Case {
  Body body;
  Instant t;
  const Station* station;
  double dut1_s, az_deg, alt_deg, alt_refracted_deg;  // from the oracle
};

constexpr double kPressureHpa = 1005.0;
constexpr double kTemperatureC = -5.0;

// All cases with PyEphem's answers; empty when the oracle is not available.
const std::vector<Case>& oracle_cases() {
  static std::vector<Case> cases;
  static bool done = false;
  if (done) return cases;
  done = true;
  const std::string py = LAZO_PYTHON;
  if (py.empty() || std::system((py + " -c 'import ephem' > /dev/null 2>&1").c_str()) != 0) {
    return cases;
  }
  char path[] = "/tmp/lazo_astro_oracle_XXXXXX";
  const int fd = mkstemp(path);
  if (fd < 0) return cases;
  close(fd);
  std::vector<Case> pending;
  {
    std::ofstream in(path);
    in.precision(17);
    for (Body b : kBodies)
      for (const Station& s : kStations)
        for (int k = 0; k < kDates; ++k) {
          const Instant t = case_instant(k);
          pending.push_back({b, t, &s, 0, 0, 0, 0});
          in << to_string(b) << ' ' << t.utc_us << ' ' << tt_minus_utc_s(t) << ' ' << s.g.lat_deg
             << ' ' << s.g.lon_deg << ' ' << s.g.height_m << ' ' << kPressureHpa << ' '
             << kTemperatureC << '\n';
        }
  }
  const std::string cmd = py + ' ' + LAZO_SOURCE_DIR + "/scripts/astro_pyephem_oracle.py < " +
                          path + " 2>/dev/null";
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(cmd.c_str(), "r"), pclose);
  char line[512];
  std::size_t k = 0;
  while (pipe && std::fgets(line, sizeof line, pipe.get()) != nullptr && k < pending.size()) {
    std::istringstream row(line);
    Case& c = pending[k];
    row >> c.dut1_s >> c.az_deg >> c.alt_deg >> c.alt_refracted_deg;
    if (!row) break;
    ++k;
  }
  pipe.reset();
  std::remove(path);
  if (k == pending.size()) cases = pending;
  return cases;
}

double separation_arcsec(double az1, double el1, double az2, double el2) {
  return angle_between_rad(enu_unit_from_az_el(az1, el1), enu_unit_from_az_el(az2, el2)) *
         kRadToArcsec;
}

struct Worst {
  double arcsec = 0;
  std::string where;
};

enum class Removed { kNothing, kLightTime, kAberration, kNutation, kParallax };

// The largest separation from PyEphem per body, airless, with one correction removed (or none).
void worst_errors(Removed removed, Worst (&worst)[5]) {
  for (const Case& c : oracle_cases()) {
    const StationFrame frame = *make_station_frame(c.station->g);
    ApparentCorrections corr;
    corr.light_time = removed != Removed::kLightTime;
    corr.aberration = removed != Removed::kAberration;
    corr.nutation = removed != Removed::kNutation;
    // PyEphem has no diurnal aberration: compared like for like (DiurnalAberrationApplies checks
    // the step, which is the stars' one, measured against ERFA in test_apparent.cpp).
    corr.diurnal_aberration = false;
    double az = 0, el = 0;
    if (removed == Removed::kParallax) {
      // The geocentric direction: the same route with the target at infinity.
      const Vec3 r = *apparent_gcrs_km(c.body, c.t, corr);
      const AstroEpoch ep = *lazo::astro_detail::astro_epoch_steps(c.t, c.dut1_s, {});
      const lazo::ObservedAzEl look = lazo::astro_detail::observe_apparent(
          (1.0 / norm(r)) * r, false, ep, frame, refraction_none());
      az = look.az_deg;
      el = look.el_unrefracted_deg;
    } else {
      const auto look = observed_az_el(c.body, c.t, c.dut1_s, frame, refraction_none(), corr);
      ASSERT_TRUE(look);
      az = look->az_deg;
      el = look->el_deg;
      EXPECT_EQ(look->el_deg, look->el_unrefracted_deg);
    }
    const double sep = separation_arcsec(az, el, c.az_deg, c.alt_deg);
    Worst& w = worst[static_cast<int>(c.body)];
    if (sep > w.arcsec) {
      char iso[kIsoBufferSize];
      format_iso8601(c.t, 0, iso, sizeof iso);
      w.arcsec = sep;
      w.where = std::string(iso) + " " + c.station->name;
    }
  }
}

// The limit of this test: the required 30" (Moon) and 10" (planets) narrowed to about 3 times
// the measured worst case (0.5" Moon, 1.1" planets), so that leaving out a correction of a few
// arcsec fails it.
double limit_arcsec(Body) { return 3.0; }

}  // namespace

TEST(astro, MoonMatchesTheCompleteElpMpp02) {
  // The complete ELP/MPP02 (DE405 fit, all 35,901 terms) at four dates, J2000 ecliptic, km, as
  // scripts/gen_astro_tables.py evaluates it; the truncated series is within its measured
  // truncation error (1.1", 6.6 km).
  struct Ref {
    double jd_tdb;
    Vec3 km;
  };
  const Ref refs[] = {
      {2447892.5, {318120.549, -209084.421, 5817.877}},
      {2451545.0, {-291608.323, -274979.807, 36271.176}},
      {2460000.5, {299660.351, 236798.701, 1637.185}},
      {2469807.5, {359580.578, 116575.429, 22387.233}},
  };
  for (const Ref& r : refs) {
    const Vec3 v = moon_ecliptic_j2000_km((r.jd_tdb - 2451545.0) / 36525.0);
    EXPECT_LT(angle_between_rad(v, r.km) * kRadToArcsec, 1.2) << r.jd_tdb;
    EXPECT_NEAR(norm(v), norm(r.km), 7.0) << r.jd_tdb;
  }
}

TEST(astro, BodyNames) {
  for (Body b : kBodies) {
    EXPECT_EQ(*body_from_name(to_string(b)), b);
  }
  EXPECT_EQ(*body_from_name("MOON"), Body::kMoon);
  EXPECT_EQ(*body_from_name("Jupiter"), Body::kJupiter);
  EXPECT_EQ(*body_from_name("sAtUrN"), Body::kSaturn);
  for (const char* bad : {"", "sun", "mars ", "venu", "earth", "moons"}) {
    const auto r = body_from_name(bad);
    ASSERT_FALSE(r) << bad;
    EXPECT_EQ(r.error(), lazo::AstroError::kUnknownBody);
  }
}

TEST(astro, ErrorsAreValues) {
  const StationFrame frame = *make_station_frame({48.15, 11.57, 520.0});
  const auto early = observed_az_el(Body::kMars, at("1899-12-31T23:59:59Z"), 0.0, frame);
  ASSERT_FALSE(early);
  EXPECT_EQ(early.error(), lazo::AstroError::kDateRange);
  EXPECT_FALSE(apparent_gcrs_km(Body::kMoon, at("2100-01-01T00:00:01Z")));
  EXPECT_TRUE(apparent_gcrs_km(Body::kMoon, at("2100-01-01T00:00:00Z")));
  const double bad_dut1[] = {NAN, INFINITY, 200.5, -201.0};
  for (double dut1 : bad_dut1) {
    const auto r = observed_az_el(Body::kVenus, at("2026-01-01T00:00:00Z"), dut1, frame);
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error(),
              std::isfinite(dut1) ? lazo::AstroError::kDut1Range : lazo::AstroError::kNonFinite);
  }
  EXPECT_TRUE(observed_az_el(Body::kVenus, at("2026-01-01T00:00:00Z"), -40.0, frame));
}

TEST(astro, GeocentricDistancesArePhysical) {
  // Geocentric distances in their physical ranges over 1990..2050.
  const double min_km[] = {356000, 0.26 * kAstronomicalUnitKm, 0.37 * kAstronomicalUnitKm,
                           3.9 * kAstronomicalUnitKm, 7.9 * kAstronomicalUnitKm};
  const double max_km[] = {407000, 1.74 * kAstronomicalUnitKm, 2.68 * kAstronomicalUnitKm,
                           6.5 * kAstronomicalUnitKm, 11.1 * kAstronomicalUnitKm};
  for (int k = 0; k < kDates; ++k) {
    for (Body b : kBodies) {
      const double d = norm(*apparent_gcrs_km(b, case_instant(k)));
      EXPECT_GT(d, min_km[static_cast<int>(b)]) << to_string(b);
      EXPECT_LT(d, max_km[static_cast<int>(b)]) << to_string(b);
    }
  }
}

TEST(astro, ObservedAzElAgreesWithPyEphem) {
  if (oracle_cases().empty()) GTEST_SKIP() << "python3-ephem not available";
  Worst worst[5];
  worst_errors(Removed::kNothing, worst);
  for (Body b : kBodies) {
    const Worst& w = worst[static_cast<int>(b)];
    std::printf("  %-8s max %.2f arcsec from PyEphem (%s)\n", to_string(b), w.arcsec,
                w.where.c_str());
    EXPECT_LE(w.arcsec, limit_arcsec(b)) << to_string(b) << " at " << w.where;
  }
}

TEST(astro, EachCorrectionIsNeeded) {
  // Leaving out a correction takes the worst error past the limit: the comparison above sees
  // every one of them.
  if (oracle_cases().empty()) GTEST_SKIP() << "python3-ephem not available";
  struct Check {
    Removed removed;
    const char* name;
    std::vector<Body> bodies;
  };
  const Check checks[] = {
      {Removed::kLightTime,
       "light time",
       {Body::kVenus, Body::kMars, Body::kJupiter, Body::kSaturn}},
      {Removed::kAberration,
       "aberration",
       {Body::kVenus, Body::kMars, Body::kJupiter, Body::kSaturn}},
      {Removed::kNutation,
       "nutation",
       {Body::kMoon, Body::kVenus, Body::kMars, Body::kJupiter, Body::kSaturn}},
      {Removed::kParallax, "parallax", {Body::kMoon, Body::kVenus, Body::kMars}},
  };
  for (const Check& c : checks) {
    Worst worst[5];
    worst_errors(c.removed, worst);
    for (Body b : c.bodies) {
      const Worst& w = worst[static_cast<int>(b)];
      std::printf("  without %-10s %-8s max %.1f arcsec\n", c.name, to_string(b), w.arcsec);
      EXPECT_GT(w.arcsec, limit_arcsec(b)) << c.name << ' ' << to_string(b);
    }
  }
}

TEST(astro, DiurnalAberrationApplies) {
  // The planets and the Moon take the stars' route, diurnal aberration included: the station's
  // velocity omega x r (0.46 km/s at the equator, 0.32") moves every body by up to 0.32" cos(lat)
  // towards the east point.
  double worst = 0;
  for (const Station& s : kStations) {
    const StationFrame frame = *make_station_frame(s.g);
    const double bound = 0.3205 * std::cos(s.g.lat_deg * kDegToRad) + 1e-3;
    for (int k = 0; k < kDates; k += 4) {
      for (Body b : kBodies) {
        ApparentCorrections off;
        off.diurnal_aberration = false;
        const auto with = *observed_az_el(b, case_instant(k), 0.0, frame);
        const auto without = *observed_az_el(b, case_instant(k), 0.0, frame, {}, off);
        const double d = separation_arcsec(with.az_deg, with.el_deg, without.az_deg,
                                           without.el_deg);
        EXPECT_LE(d, bound) << to_string(b) << ' ' << s.name;
        worst = std::fmax(worst, d);
      }
    }
  }
  std::printf("  diurnal aberration of the bodies: max %.3f arcsec\n", worst);
  EXPECT_GT(worst, 0.25);
}

TEST(astro, RefractionAgreesWithPyEphem) {
  // The station's pressure and temperature reach the elevation through refraction.hpp. Its
  // Saemundsson formula gives 3.5..4.5 % more refraction than libastro's above 10 deg (11" at
  // 10 deg, 5" at 27 deg for 1005 hPa, -5 C); both scale with P / (273 + T).
  if (oracle_cases().empty()) GTEST_SKIP() << "python3-ephem not available";
  const RefractionSettings air = *refraction_custom(kPressureHpa, kTemperatureC);
  double worst = 0;
  int n = 0;
  for (const Case& c : oracle_cases()) {
    if (c.alt_deg < 10.0) continue;
    const StationFrame frame = *make_station_frame(c.station->g);
    const auto look = *observed_az_el(c.body, c.t, c.dut1_s, frame, air);
    const double ours = (look.el_deg - look.el_unrefracted_deg) * 3600.0;
    const double theirs = (c.alt_refracted_deg - c.alt_deg) * 3600.0;
    EXPECT_GT(ours, 0.0);
    worst = std::fmax(worst, std::fabs(ours - theirs) / theirs);
    ++n;
  }
  std::printf("  refraction above 10 deg: %d cases, max %.2f %% from PyEphem\n", n, 100 * worst);
  EXPECT_GT(n, 400);
  EXPECT_LT(worst, 0.06);
}
