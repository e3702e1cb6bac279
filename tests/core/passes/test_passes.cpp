// Pass finder and generic search: against Skyfield 1.45's find_events (vectors made by
// scripts/gen_pass_vectors.py, see the headers of tests/data/passes/*.csv), against a
// brute-force scan with lazo's own elevation function, and synthetic edge cases.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "core/sgp4_status.hpp"
#include "core/vector_csv.hpp"
#include "lazo/elements/tle.hpp"
#include "lazo/passes/passes.hpp"

namespace {

using namespace lazo;

// ---- Helpers --------------------------------------------------------------------------------

using test::Csv;
using test::wrap180;
Csv read_csv(const std::string& name) { return test::read_vector_csv("passes", name); }

double num(const std::string& s) { return std::strtod(s.c_str(), nullptr); }
std::int64_t int64(const std::string& s) { return std::strtoll(s.c_str(), nullptr, 10); }

sgp4::Propagator propagator(const std::string& l1, const std::string& l2) {
  const auto e = parse_tle(l1.c_str(), l1.size(), l2.c_str(), l2.size());
  EXPECT_TRUE(e.has_value()) << l1;
  const auto p = sgp4::Propagator::create(*e);
  EXPECT_TRUE(p.has_value());
  return *p;
}

StationFrame station(double lat, double lon, double h) {
  const auto s = make_station_frame(Geodetic{lat, lon, h});
  EXPECT_TRUE(s.has_value());
  return *s;
}

// The element sets of data/reference.tle (docs/reference.md) and a few from
// tests/data/passes/cases.csv.
const char* kIss1 = "1 25544U 98067A   22234.80516302  .00007508  00000+0  13799-3 0  9999";
const char* kIss2 = "2 25544  51.6443   6.5497 0005169 147.0432 333.3572 15.50290805355518";
const char* kArsat1 = "1 40941U 15054B   22204.47618715 -.00000223  00000+0  00000+0 0  9998";
const char* kArsat2 = "2 40941   0.0517 278.8333 0001518 198.7676 273.9990  1.00271733 25039";

struct CaseRow {
  std::string id, set, l1, l2, station;
  double lat, lon, h, dut1, min_el, el_start, el_end;
  Instant from, to;
  std::size_t passes;
};

std::vector<CaseRow> read_cases() {
  const Csv c = read_csv("cases.csv");
  std::vector<CaseRow> out;
  for (const auto& r : c.rows) {
    CaseRow k;
    k.id = r[c.col("case")];
    k.set = r[c.col("set")];
    k.l1 = r[c.col("line1")];
    k.l2 = r[c.col("line2")];
    k.station = r[c.col("station")];
    k.lat = num(r[c.col("lat_deg")]);
    k.lon = num(r[c.col("lon_deg")]);
    k.h = num(r[c.col("height_m")]);
    k.from = Instant{int64(r[c.col("from_unix_us")])};
    k.to = Instant{int64(r[c.col("to_unix_us")])};
    k.dut1 = num(r[c.col("dut1_s")]);
    k.min_el = num(r[c.col("min_el_deg")]);
    k.passes = static_cast<std::size_t>(int64(r[c.col("passes")]));
    k.el_start = num(r[c.col("el_start_deg")]);
    k.el_end = num(r[c.col("el_end_deg")]);
    out.push_back(k);
  }
  return out;
}

struct PassRow {
  bool starts_before, ends_after;
  Instant aos, tca, los;
  double aos_az, tca_az, los_az, max_el;
};

std::map<std::string, std::vector<PassRow>> read_passes() {
  const Csv c = read_csv("passes.csv");
  std::map<std::string, std::vector<PassRow>> out;
  for (const auto& r : c.rows) {
    PassRow p;
    p.starts_before = r[c.col("starts_before")] == "1";
    p.ends_after = r[c.col("ends_after")] == "1";
    p.aos = Instant{int64(r[c.col("aos_unix_us")])};
    p.tca = Instant{int64(r[c.col("tca_unix_us")])};
    p.los = Instant{int64(r[c.col("los_unix_us")])};
    p.aos_az = num(r[c.col("aos_az_deg")]);
    p.tca_az = num(r[c.col("tca_az_deg")]);
    p.los_az = num(r[c.col("los_az_deg")]);
    p.max_el = num(r[c.col("max_el_deg")]);
    out[r[c.col("case")]].push_back(p);
  }
  return out;
}

std::vector<Pass> all_passes(const sgp4::Propagator& sat, const StationFrame& st,
                             const PassWindow& w, const PassSettings& s,
                             PassSummary* summary = nullptr) {
  std::vector<Pass> out;
  const auto r = for_each_pass(sat, st, w, s, [&](const Pass& p) {
    out.push_back(p);
    return true;
  });
  EXPECT_TRUE(r.has_value()) << (r ? "" : to_string(r.error().code));
  if (r && summary != nullptr) *summary = *r;
  return out;
}

double seconds_between(Instant a, Instant b) { return static_cast<double>(a - b) * 1e-6; }

// ---- Against Skyfield ----------------------------------------------------------------------

TEST(passes, MatchesSkyfieldFindEvents) {
  const std::vector<CaseRow> cases = read_cases();
  const auto expected = read_passes();
  ASSERT_GE(cases.size(), 50u);
  double max_aos_s = 0, max_los_s = 0, max_tca_s = 0, max_tca_flat_s = 0, max_el_deg = 0,
         max_az_deg = 0;
  std::size_t n_passes = 0, n_sets = 0;
  std::map<std::string, int> sets;
  std::uint64_t evaluations = 0;
  double window_days = 0;
  for (const CaseRow& c : cases) {
    SCOPED_TRACE(c.id);
    sets[c.set]++;
    const sgp4::Propagator sat = propagator(c.l1, c.l2);
    const StationFrame st = station(c.lat, c.lon, c.h);
    PassSettings s;
    s.min_elevation_deg = c.min_el;
    s.dut1_s = c.dut1;
    PassSummary summary;
    const std::vector<Pass> got = all_passes(sat, st, PassWindow{c.from, c.to}, s, &summary);
    evaluations += summary.evaluations;
    window_days += seconds_between(c.to, c.from) / 86400.0;
    const auto it = expected.find(c.id);
    const std::vector<PassRow> none;
    const std::vector<PassRow>& want = it == expected.end() ? none : it->second;
    ASSERT_EQ(want.size(), c.passes);
    ASSERT_EQ(got.size(), want.size());
    // The kind of window.
    if (want.empty()) {
      EXPECT_EQ(summary.kind, WindowKind::kNeverAbove);
    } else if (want.size() == 1 && want[0].starts_before && want[0].ends_after) {
      EXPECT_EQ(summary.kind, WindowKind::kAlwaysAbove);
    } else {
      EXPECT_EQ(summary.kind, WindowKind::kPasses);
    }
    for (std::size_t k = 0; k < got.size(); ++k) {
      const Pass& g = got[k];
      const PassRow& w = want[k];
      SCOPED_TRACE(k);
      EXPECT_EQ(g.starts_before_window, w.starts_before);
      EXPECT_EQ(g.ends_after_window, w.ends_after);
      const double daos = std::fabs(seconds_between(g.aos.t, w.aos));
      const double dlos = std::fabs(seconds_between(g.los.t, w.los));
      EXPECT_LE(daos, 1.0);
      EXPECT_LE(dlos, 1.0);
      max_aos_s = std::max(max_aos_s, daos);
      max_los_s = std::max(max_los_s, dlos);
      const double del = std::fabs(g.tca.el_geometric_deg - w.max_el);
      EXPECT_LE(del, 0.01);
      max_el_deg = std::max(max_el_deg, del);
      // TCA time: defined by the data only where the maximum is sharp. Around a maximum the
      // elevation drops by |el''| dt^2 / 2, so a difference d_el between two models (here
      // ~1e-6 deg for deep-space orbits at 40,000 km) moves the time by sqrt(2 d_el / |el''|):
      // compared where |el''| >= 1e-5 deg/s^2 (every LEO pass; not the flat maxima of GEO and
      // apogee dwells, where only the elevation is compared).
      if (!g.culmination_at_window_edge) {
        ElevationFunction f(sat, st, c.dut1);
        const auto tca_sample = f(g.tca.t);
        ASSERT_TRUE(tca_sample);
        const search::Sample& at_tca = *tca_sample;
        const double dtca = std::fabs(seconds_between(g.tca.t, w.tca));
        if (std::fabs(at_tca.curvature_per_s2) >= 1e-5) {
          EXPECT_LE(dtca, 1.0);
          max_tca_s = std::max(max_tca_s, dtca);
        } else {
          max_tca_flat_s = std::max(max_tca_flat_s, dtca);
        }
      }
      // Azimuths at AOS and LOS (and TCA below 89 deg), degrees.
      const double daz = std::max(std::fabs(wrap180(g.aos.az_deg - w.aos_az)),
                                  std::fabs(wrap180(g.los.az_deg - w.los_az)));
      EXPECT_LE(daz, 0.01);
      max_az_deg = std::max(max_az_deg, daz);
      if (w.max_el < 89.0 && g.duration_s < 7200.0) {
        EXPECT_LE(std::fabs(wrap180(g.tca.az_deg - w.tca_az)), 0.05);
      }
      if (w.starts_before) {
        EXPECT_EQ(g.aos.t, c.from);
        EXPECT_NEAR(g.aos.el_geometric_deg, c.el_start, 1e-4);
      } else {
        EXPECT_NEAR(g.aos.el_geometric_deg, c.min_el, 1e-3);
      }
      if (w.ends_after) {
        EXPECT_EQ(g.los.t, c.to);
        EXPECT_NEAR(g.los.el_geometric_deg, c.el_end, 1e-4);
      } else {
        EXPECT_NEAR(g.los.el_geometric_deg, c.min_el, 1e-3);
      }
      EXPECT_NEAR(g.duration_s, seconds_between(g.los.t, g.aos.t), 1e-9);
      ++n_passes;
    }
  }
  n_sets = sets.size();
  EXPECT_GE(n_sets, 10u);
  EXPECT_GE(n_passes, 500u);
  std::printf(
      "[ skyfield ] %zu cases, %zu element sets, %zu passes: max |dAOS| %.4f s, |dLOS| %.4f s,"
      " |dTCA| %.4f s (flat maxima: %.2f s), |dmax_el| %.2e deg, |daz AOS/LOS| %.2e deg;"
      " %.0f evaluations per satellite-day\n",
      cases.size(), n_sets, n_passes, max_aos_s, max_los_s, max_tca_s, max_tca_flat_s, max_el_deg,
      max_az_deg, static_cast<double>(evaluations) / window_days);
  RecordProperty("max_aos_error_s", std::to_string(max_aos_s));
  RecordProperty("max_los_error_s", std::to_string(max_los_s));
  RecordProperty("max_tca_error_s", std::to_string(max_tca_s));
  RecordProperty("max_el_error_deg", std::to_string(max_el_deg));
}

TEST(passes, VectorsRegenerateIdentically) {
  // Provenance: the committed vectors are what the generator writes. Needs Debian's
  // python3-skyfield 1.45 and ~3 minutes, so it runs only with LAZO_SLOW_TESTS=1.
  if (std::getenv("LAZO_SLOW_TESTS") == nullptr) GTEST_SKIP() << "set LAZO_SLOW_TESTS=1";
  const std::string py = LAZO_PYTHON;
  if (py.empty()) GTEST_SKIP() << "no system python";
  const std::string probe =
      py + " -c \"import skyfield, sys; sys.exit(0 if skyfield.__version__ == '1.45' else 3)\"";
  if (std::system((probe + " > /dev/null 2>&1").c_str()) != 0) {
    GTEST_SKIP() << "python3-skyfield 1.45 not available";
  }
  const std::string cmd = py + " " + std::string(LAZO_SOURCE_DIR) +
                          "/scripts/gen_pass_vectors.py --check 2>/dev/null";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
}

// ---- Never misses: against a brute-force scan of lazo's own elevation -------------------------

struct BruteCase {
  const char* name;
  std::string l1, l2;
};

std::vector<BruteCase> brute_cases() {
  std::vector<BruteCase> out;
  out.push_back({"iss2022", kIss1, kIss2});
  out.push_back({"arsat2", kArsat1, kArsat2});
  const std::vector<CaseRow> cases = read_cases();
  for (const char* id : {"sso800", "leo300", "molniya", "tundra", "meo", "retro", "equatorial"}) {
    for (const CaseRow& c : cases) {
      if (c.set == id) {
        out.push_back({id, c.l1, c.l2});
        break;
      }
    }
  }
  return out;
}

// Passes by a plain fixed-step scan (no skipping) of ElevationFunction: the reference for the
// pass finder's step bounds. Step 20 s with the rate test: a pass is missed only if two
// extrema fall within 20 s.
struct SimplePass {
  Instant aos, los, tca;
  double max_el;
  bool start_flag, end_flag;
};
std::vector<SimplePass> brute_passes(const sgp4::Propagator& sat, const StationFrame& st,
                                     double thr, Instant from, Instant to) {
  ElevationFunction f(sat, st, 0.0, refraction_none(), thr);
  std::vector<SimplePass> out;
  SimplePass cur{};
  bool in = false;
  search::ScanOptions opt;
  opt.tolerance_us = 1000;
  opt.report_minima = false;
  const auto r = search::scan(f, from, to, 20 * kMicrosPerSecond, opt, [&](const search::Event& e) {
    switch (e.kind) {
      case search::EventKind::kWindowStart:
        if (e.at.s.value >= 0) {
          in = true;
          cur = SimplePass{e.at.t, e.at.t, e.at.t, e.at.s.value + thr, true, false};
        }
        break;
      case search::EventKind::kRising:
        in = true;
        cur = SimplePass{e.at.t, e.at.t, e.at.t, e.at.s.value + thr, false, false};
        break;
      case search::EventKind::kMaximum:
        if (in && e.at.s.value + thr > cur.max_el) {
          cur.max_el = e.at.s.value + thr;
          cur.tca = e.at.t;
        }
        break;
      case search::EventKind::kFalling:
      case search::EventKind::kWindowEnd:
        if (in) {
          cur.los = e.at.t;
          cur.end_flag = e.kind == search::EventKind::kWindowEnd;
          if (e.at.s.value + thr > cur.max_el) cur.max_el = e.at.s.value + thr;
          out.push_back(cur);
          in = false;
        }
        break;
      default: break;
    }
    return true;
  });
  EXPECT_TRUE(r.has_value());
  return out;
}

// Both searches stop within 1 ms of the culmination. Near the zenith the elevation has a cusp
// (rate ~1 deg/s on either side), so there the maxima agree to ~rate * tol / 2, not to rounding.
double max_el_tolerance(double max_el_deg) { return max_el_deg > 89.0 ? 5e-4 : 1e-6; }

TEST(passes, NeverMissesAgainstBruteForce) {
  const std::vector<BruteCase> sats = brute_cases();
  ASSERT_GE(sats.size(), 8u);
  const Geodetic stations[] = {{-34.587353, -58.520116, 25.0}, {78.229772, 15.407786, 500.0},
                               {-0.2298, -78.5249, 2850.0},    {40.4314, -4.2481, 830.0},
                               {-77.8463, 166.6683, 10.0},     {64.8378, -147.7164, 140.0}};
  std::size_t compared = 0;
  double max_dt = 0;
  for (const BruteCase& b : sats) {
    const sgp4::Propagator sat = propagator(b.l1, b.l2);
    for (const Geodetic& g : stations) {
      for (const double thr : {0.0, 7.5}) {
        SCOPED_TRACE(std::string(b.name) + " lat " + std::to_string(g.lat_deg) + " thr " +
                     std::to_string(thr));
        const StationFrame st = station(g.lat_deg, g.lon_deg, g.height_m);
        const Instant from = sat.epoch() - kMicrosPerDay / 3;
        const Instant to = from + 2 * kMicrosPerDay;
        const auto want = brute_passes(sat, st, thr, from, to);
        PassSettings s;
        s.min_elevation_deg = thr;
        s.compute_lighting = false;
        const auto got = all_passes(sat, st, PassWindow{from, to}, s);
        ASSERT_EQ(got.size(), want.size());
        for (std::size_t k = 0; k < got.size(); ++k) {
          const double d = std::max(std::fabs(seconds_between(got[k].aos.t, want[k].aos)),
                                    std::fabs(seconds_between(got[k].los.t, want[k].los)));
          EXPECT_LE(d, 0.002);
          max_dt = std::max(max_dt, d);
          EXPECT_NEAR(got[k].tca.el_geometric_deg, want[k].max_el,
                      max_el_tolerance(want[k].max_el));
          EXPECT_EQ(got[k].starts_before_window, want[k].start_flag);
          EXPECT_EQ(got[k].ends_after_window, want[k].end_flag);
          ++compared;
        }
      }
    }
  }
  std::printf("[ brute ] %zu passes identical to a 20 s fixed-step scan (max |dt| %.4f s)\n",
              compared, max_dt);
  EXPECT_GE(compared, 300u);
}

// Random orbits (deterministic): LEO of 200..2000 km with e up to 0.05, HEO (e 0.5..0.75),
// MEO, near-GEO with inclinations up to 15 deg; random stations and thresholds; each against
// the 20 s fixed-step scan.
TEST(passes, NeverMissesRandomOrbits) {
  std::uint64_t state = 0x9E3779B97F4A7C15ull;
  auto uniform = [&](double lo, double hi) {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return lo + (hi - lo) * static_cast<double>(state >> 11) * (1.0 / 9007199254740992.0);
  };
  constexpr double kMu = 398600.8, kRe = 6378.135;
  std::size_t compared = 0, cases = 0;
  // LAZO_RANDOM_ORBITS=N runs a longer soak (default 48 orbits x 3 stations).
  const char* soak = std::getenv("LAZO_RANDOM_ORBITS");
  const int n_orbits = soak != nullptr ? std::atoi(soak) : 48;
  for (int k = 0; k < n_orbits; ++k) {
    ElementSet e{};
    e.norad_id = 90000u + static_cast<std::uint32_t>(k);
    e.epoch = Instant{1700000000LL * kMicrosPerSecond +
                      static_cast<std::int64_t>(uniform(0, 1e6)) * kMicrosPerSecond};
    double a_km = 0;
    switch (k % 4) {
      case 0:
      case 1:  // LEO
        a_km = kRe + uniform(200.0, 2000.0);
        e.eccentricity = uniform(0.0, 0.05) * uniform(0.0, 1.0);
        if (a_km * (1 - e.eccentricity) < kRe + 180.0) e.eccentricity = 0.001;
        e.inclination_deg = uniform(0.0, 180.0);
        e.bstar_per_earth_radii = uniform(0.0, 1e-4);
        break;
      case 2:  // HEO / MEO
        a_km = uniform(12000.0, 42000.0);
        e.eccentricity = a_km > 20000.0 ? uniform(0.5, 0.75) : uniform(0.0, 0.2);
        if (a_km * (1 - e.eccentricity) < kRe + 300.0) e.eccentricity = 1.0 - (kRe + 300.0) / a_km;
        e.inclination_deg = uniform(0.0, 110.0);
        break;
      default:  // near-GEO
        a_km = 42164.0 + uniform(-300.0, 300.0);
        e.eccentricity = uniform(0.0, 0.01);
        e.inclination_deg = uniform(0.0, 15.0);
        break;
    }
    e.mean_motion_rev_day = std::sqrt(kMu / (a_km * a_km * a_km)) * 86400.0 / kTwoPi;
    e.raan_deg = uniform(0.0, 360.0);
    e.arg_perigee_deg = uniform(0.0, 360.0);
    e.mean_anomaly_deg = uniform(0.0, 360.0);
    const auto sat = sgp4::Propagator::create(e);
    ASSERT_TRUE(sat.has_value());
    for (int j = 0; j < 3; ++j) {
      const double lat = std::asin(uniform(-1.0, 1.0)) * kRadToDeg;
      const double lon = uniform(-180.0, 180.0);
      const double thr = j == 0 ? 0.0 : uniform(-2.0, 40.0);
      SCOPED_TRACE("orbit " + std::to_string(k) + " a " + std::to_string(a_km) + " e " +
                   std::to_string(e.eccentricity) + " i " + std::to_string(e.inclination_deg) +
                   " lat " + std::to_string(lat) + " thr " + std::to_string(thr));
      const StationFrame st = station(lat, lon, 100.0);
      const Instant from = e.epoch + static_cast<std::int64_t>(uniform(-0.5, 0.5) * 86400.0) *
                                         kMicrosPerSecond;
      const Instant to = from + 3 * kMicrosPerDay / 2;
      const auto want = brute_passes(*sat, st, thr, from, to);
      PassSettings s;
      s.min_elevation_deg = thr;
      s.compute_lighting = false;
      const auto got = all_passes(*sat, st, PassWindow{from, to}, s);
      ASSERT_EQ(got.size(), want.size());
      for (std::size_t n = 0; n < got.size(); ++n) {
        EXPECT_LE(std::fabs(seconds_between(got[n].aos.t, want[n].aos)), 0.002);
        EXPECT_LE(std::fabs(seconds_between(got[n].los.t, want[n].los)), 0.002);
        EXPECT_NEAR(got[n].tca.el_geometric_deg, want[n].max_el, max_el_tolerance(want[n].max_el));
        ++compared;
      }
      ++cases;
    }
  }
  std::printf("[ random ] %zu cases, %zu passes identical to the 20 s fixed-step scan\n", cases,
              compared);
  EXPECT_GE(compared, 200u);
}

// A threshold just under a pass's maximum finds it; just over does not. Every pass of the ISS
// over 3 days at San Martin, and of the SSO 800 km at Svalbard.
TEST(passes, NearThresholdPassesAreFoundAndOnlyThose) {
  const std::vector<CaseRow> cases = read_cases();
  const auto expected = read_passes();
  std::size_t tested = 0;
  for (const char* id :
       {"iss2022/san_martin/0", "sso800/svalbard/0", "leo300/madrid/0", "retro/quito/0"}) {
    const auto c = std::find_if(cases.begin(), cases.end(),
                                [&](const CaseRow& r) { return r.id == id; });
    ASSERT_NE(c, cases.end()) << id;
    const sgp4::Propagator sat = propagator(c->l1, c->l2);
    const StationFrame st = station(c->lat, c->lon, c->h);
    for (const PassRow& p : expected.at(id)) {
      if (p.starts_before || p.ends_after) continue;
      // A window of +-2 h around the pass (other passes of it are at least an orbit away, and
      // lower or higher does not matter: only a pass culminating at p.tca is looked for).
      const PassWindow w{p.tca - 2 * 3600 * kMicrosPerSecond, p.tca + 2 * 3600 * kMicrosPerSecond};
      PassSettings s;
      s.dut1_s = c->dut1;
      s.compute_lighting = false;
      auto has_it = [&](double thr) {
        s.min_elevation_deg = thr;
        for (const Pass& g : all_passes(sat, st, w, s)) {
          if (std::fabs(seconds_between(g.tca.t, p.tca)) < 60.0) return true;
        }
        return false;
      };
      SCOPED_TRACE(std::string(id) + " max " + std::to_string(p.max_el));
      EXPECT_TRUE(has_it(p.max_el - 0.01));
      EXPECT_FALSE(has_it(p.max_el + 0.01));
      ++tested;
    }
  }
  EXPECT_GE(tested, 60u);
}

// A synthetic "grazing" case: a threshold 1e-4 deg under the maximum of a 2 deg pass. The pass
// then lasts about a second; both samples around it are far below the threshold.
TEST(passes, GrazingPassOfOneSecondIsFound) {
  const sgp4::Propagator sat = propagator(kIss1, kIss2);
  const StationFrame st = station(-34.587353, -58.520116, 25.0);
  PassSettings s;
  s.compute_lighting = false;
  const PassWindow day{sat.epoch(), sat.epoch() + 3 * kMicrosPerDay};
  const auto passes = all_passes(sat, st, day, s);
  ASSERT_FALSE(passes.empty());
  std::size_t n = 0;
  for (const Pass& p : passes) {
    if (p.starts_before_window || p.ends_after_window) continue;
    s.min_elevation_deg = p.tca.el_geometric_deg - 1e-4;
    const auto g = all_passes(sat, st, day, s);
    const auto hit = std::find_if(g.begin(), g.end(), [&](const Pass& q) {
      return std::fabs(seconds_between(q.tca.t, p.tca.t)) < 1.0;
    });
    ASSERT_NE(hit, g.end()) << "max " << p.tca.el_geometric_deg;
    EXPECT_LT(hit->duration_s, 30.0);
    EXPECT_GT(hit->duration_s, 0.0);
    ++n;
  }
  EXPECT_GE(n, 15u);
}

// ---- Window edges, always up, never up --------------------------------------------------------

TEST(passes, InProgressAtWindowStartAndEndAreFlagged) {
  const sgp4::Propagator sat = propagator(kIss1, kIss2);
  const StationFrame st = station(-34.587353, -58.520116, 25.0);
  PassSettings s;
  const PassWindow day{sat.epoch(), sat.epoch() + kMicrosPerDay};
  const auto passes = all_passes(sat, st, day, s);
  ASSERT_GE(passes.size(), 3u);
  const Pass& p = passes[1];
  // Start the window after the culmination, end it mid-way through the next pass.
  const Instant from = p.tca.t + 60 * kMicrosPerSecond;
  const Pass& q = passes[2];
  const Instant to = q.aos.t + (q.tca.t - q.aos.t) / 2;
  const auto got = all_passes(sat, st, PassWindow{from, to}, s);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_TRUE(got[0].starts_before_window);
  EXPECT_FALSE(got[0].ends_after_window);
  EXPECT_EQ(got[0].aos.t, from);
  EXPECT_GT(got[0].aos.el_geometric_deg, 0.0);
  EXPECT_TRUE(got[0].culmination_at_window_edge);  // descending at the start
  EXPECT_EQ(got[0].tca.t, from);
  EXPECT_NEAR(seconds_between(got[0].los.t, p.los.t), 0.0, 0.002);
  EXPECT_FALSE(got[1].starts_before_window);
  EXPECT_TRUE(got[1].ends_after_window);
  EXPECT_EQ(got[1].los.t, to);
  EXPECT_TRUE(got[1].culmination_at_window_edge);  // still rising at the end
  EXPECT_EQ(got[1].tca.t, to);
  EXPECT_NEAR(seconds_between(got[1].aos.t, q.aos.t), 0.0, 0.002);
  // A window entirely inside a pass: always above.
  PassSummary sum;
  const auto inside = all_passes(
      sat, st, PassWindow{q.aos.t + kMicrosPerSecond, q.los.t - kMicrosPerSecond}, s, &sum);
  ASSERT_EQ(inside.size(), 1u);
  EXPECT_EQ(sum.kind, WindowKind::kAlwaysAbove);
  EXPECT_NEAR(inside[0].tca.el_geometric_deg, q.tca.el_geometric_deg, 1e-6);
  EXPECT_FALSE(inside[0].culmination_at_window_edge);
}

TEST(passes, GeostationaryIsAlwaysAboveOrNever) {
  const sgp4::Propagator sat = propagator(kArsat1, kArsat2);
  const PassWindow week{sat.epoch(), sat.epoch() + 7 * kMicrosPerDay};
  PassSettings s;
  PassSummary sum;
  const auto up = all_passes(sat, station(-34.587353, -58.520116, 25.0), week, s, &sum);
  ASSERT_EQ(up.size(), 1u);
  EXPECT_EQ(sum.kind, WindowKind::kAlwaysAbove);
  EXPECT_TRUE(up[0].starts_before_window);
  EXPECT_TRUE(up[0].ends_after_window);
  EXPECT_NEAR(up[0].tca.el_geometric_deg, 43.2, 0.1);
  EXPECT_NEAR(up[0].duration_s, 7 * 86400.0, 1e-6);
  EXPECT_LT(sum.evaluations, 1000u);
  // From Svalbard it never rises (and the visibility cone proves it cheaply).
  const auto down = all_passes(sat, station(78.229772, 15.407786, 500.0), week, s, &sum);
  EXPECT_TRUE(down.empty());
  EXPECT_EQ(sum.kind, WindowKind::kNeverAbove);
  EXPECT_LT(sum.evaluations, 50u);
  // Above 50 deg from San Martin: never.
  s.min_elevation_deg = 50.0;
  EXPECT_TRUE(all_passes(sat, station(-34.587353, -58.520116, 25.0), week, s, &sum).empty());
  EXPECT_EQ(sum.kind, WindowKind::kNeverAbove);
}

TEST(passes, EquatorialLeoNeverRisesFromPolarStation) {
  const std::vector<CaseRow> cases = read_cases();
  const auto c = std::find_if(cases.begin(), cases.end(),
                              [](const CaseRow& r) { return r.id == "equatorial/svalbard/0"; });
  ASSERT_NE(c, cases.end());
  const sgp4::Propagator sat = propagator(c->l1, c->l2);
  PassSettings s;
  PassSummary sum;
  const auto got = all_passes(sat, station(c->lat, c->lon, c->h),
                              PassWindow{c->from, c->from + 30 * kMicrosPerDay}, s, &sum);
  EXPECT_TRUE(got.empty());
  EXPECT_EQ(sum.kind, WindowKind::kNeverAbove);
  EXPECT_TRUE(sum.excluded_by_geometry);
  EXPECT_EQ(sum.evaluations, 0u);
  // From Madrid (40 N) it is not excluded by latitude alone but still never rises (6 deg
  // inclination, 560 km: the visibility circle reaches ~29 deg of latitude).
  const auto mad = all_passes(sat, station(40.4314, -4.2481, 830.0),
                              PassWindow{c->from, c->from + 3 * kMicrosPerDay}, s, &sum);
  EXPECT_TRUE(mad.empty());
  EXPECT_EQ(sum.kind, WindowKind::kNeverAbove);
}

// ---- Buffer, callback, errors ----------------------------------------------------------------

TEST(passes, BufferOverflowIsAnErrorAndResumable) {
  const sgp4::Propagator sat = propagator(kIss1, kIss2);
  const StationFrame st = station(-34.587353, -58.520116, 25.0);
  PassSettings s;
  const PassWindow w{sat.epoch(), sat.epoch() + 3 * kMicrosPerDay};
  Pass all[64];
  const auto full = find_passes(sat, st, w, s, all, 64);
  ASSERT_TRUE(full.has_value());
  ASSERT_GT(full->count, 10u);
  Pass few[4];
  const auto r = find_passes(sat, st, w, s, few, 4);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, PassErrorCode::kBufferFull);
  EXPECT_EQ(r.error().passes_written, 4u);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(few[k].aos.t, all[k].aos.t);
  EXPECT_GT(r.error().resume_at, all[3].los.t);
  EXPECT_LT(r.error().resume_at, all[4].aos.t);
  // Resuming gives the rest, identically.
  Pass rest[64];
  const auto r2 = find_passes(sat, st, PassWindow{r.error().resume_at, w.to}, s, rest, 64);
  ASSERT_TRUE(r2.has_value());
  ASSERT_EQ(r2->count, full->count - 4);
  for (std::size_t k = 0; k < r2->count; ++k) {
    EXPECT_FALSE(rest[k].starts_before_window);
    EXPECT_LE(std::fabs(seconds_between(rest[k].aos.t, all[k + 4].aos.t)), 0.001);
    EXPECT_LE(std::fabs(seconds_between(rest[k].los.t, all[k + 4].los.t)), 0.001);
  }
  // Capacity 0 with passes: overflow at once, resume at the window start.
  const auto r0 = find_passes(sat, st, w, s, nullptr, 0);
  ASSERT_FALSE(r0.has_value());
  EXPECT_EQ(r0.error().code, PassErrorCode::kBufferFull);
  EXPECT_EQ(r0.error().resume_at, w.from);
}

TEST(passes, CallbackCanStop) {
  const sgp4::Propagator sat = propagator(kIss1, kIss2);
  const StationFrame st = station(-34.587353, -58.520116, 25.0);
  int n = 0;
  const auto r = for_each_pass(sat, st, PassWindow{sat.epoch(), sat.epoch() + 3 * kMicrosPerDay},
                               PassSettings{}, [&](const Pass&) { return ++n < 2; });
  ASSERT_TRUE(r.has_value());
  EXPECT_TRUE(r->stopped);
  EXPECT_EQ(n, 2);
  EXPECT_EQ(r->count, 2u);
}

TEST(passes, ErrorsAreValues) {
  const sgp4::Propagator sat = propagator(kIss1, kIss2);
  const StationFrame st = station(-34.587353, -58.520116, 25.0);
  const PassWindow w{sat.epoch(), sat.epoch() + kMicrosPerDay};
  Pass buf[32];
  EXPECT_EQ(find_passes(sat, st, PassWindow{w.to, w.from}, PassSettings{}, buf, 32).error().code,
            PassErrorCode::kInvalidWindow);
  EXPECT_EQ(find_passes(sat, st, PassWindow{w.from, w.from}, PassSettings{}, buf, 32).error().code,
            PassErrorCode::kInvalidWindow);
  PassSettings bad;
  bad.min_elevation_deg = std::nan("");
  EXPECT_EQ(find_passes(sat, st, w, bad, buf, 32).error().code, PassErrorCode::kInvalidSettings);
  bad = PassSettings{};
  bad.tolerance_us = 0;
  EXPECT_EQ(find_passes(sat, st, w, bad, buf, 32).error().code, PassErrorCode::kInvalidSettings);
  bad = PassSettings{};
  bad.tolerance_us = 200'000;  // beyond 0.1 s
  EXPECT_EQ(find_passes(sat, st, w, bad, buf, 32).error().code, PassErrorCode::kInvalidSettings);
  bad = PassSettings{};
  bad.dut1_s = 2.0;
  EXPECT_EQ(find_passes(sat, st, w, bad, buf, 32).error().code, PassErrorCode::kInvalidSettings);
  bad = PassSettings{};
  bad.min_elevation_deg = 90.0;
  EXPECT_EQ(find_passes(sat, st, w, bad, buf, 32).error().code, PassErrorCode::kInvalidSettings);
  // A default-constructed propagator.
  const sgp4::Propagator none;
  const auto u = find_passes(none, st, w, PassSettings{}, buf, 32);
  ASSERT_FALSE(u.has_value());
  EXPECT_EQ(u.error().code, PassErrorCode::kPropagation);
  EXPECT_EQ(u.error().status, sgp4::Status::kUninitialized);
  // A satellite that decays inside the window: SGP4's status and the instant come back.
  const std::string d1 = "1 99999U 24001A   24001.00000000  .05000000  00000+0  50000-1 0  9990";
  const std::string d2 = "2 99999  51.6000  10.0000 0005000  90.0000 270.0000 16.40000000    17";
  const auto de = parse_tle(d1.c_str(), d1.size(), d2.c_str(), d2.size(), TleOptions{false, false});
  ASSERT_TRUE(de.has_value());
  const auto dp = sgp4::Propagator::create(*de);
  ASSERT_TRUE(dp.has_value());
  const auto dr = find_passes(*dp, st, PassWindow{de->epoch, de->epoch + 30 * kMicrosPerDay},
                              PassSettings{}, buf, 32);
  ASSERT_FALSE(dr.has_value());
  EXPECT_EQ(dr.error().code, PassErrorCode::kPropagation);
  EXPECT_NE(dr.error().status, sgp4::Status::kOk);
  EXPECT_GT(dr.error().at, de->epoch);
  std::printf("[ decay ] SGP4 %s at +%.2f days, %zu passes before\n",
              sgp4::to_string(dr.error().status),
              seconds_between(dr.error().at, de->epoch) / 86400.0, dr.error().passes_written);
}

// ---- Refraction, lighting, filters --------------------------------------------------------------

TEST(passes, ApparentThresholdUsesRefraction) {
  const sgp4::Propagator sat = propagator(kIss1, kIss2);
  const StationFrame st = station(-34.587353, -58.520116, 25.0);
  const PassWindow w{sat.epoch(), sat.epoch() + kMicrosPerDay};
  PassSettings geo;
  PassSettings app;
  app.refraction = refraction_standard();
  const auto g = all_passes(sat, st, w, geo);
  const auto a = all_passes(sat, st, w, app);
  ASSERT_EQ(g.size(), a.size());
  for (std::size_t k = 0; k < g.size(); ++k) {
    // The air lifts the image ~0.5 deg at the horizon: the apparent rise comes ~10 s earlier.
    EXPECT_LT(a[k].aos.t, g[k].aos.t - 3 * kMicrosPerSecond);
    EXPECT_GT(a[k].los.t, g[k].los.t + 3 * kMicrosPerSecond);
    EXPECT_NEAR(a[k].aos.el_apparent_deg, 0.0, 1e-3);
    EXPECT_NEAR(a[k].los.el_apparent_deg, 0.0, 1e-3);
    EXPECT_LT(a[k].aos.el_geometric_deg, -0.3);
    EXPECT_NEAR(g[k].aos.el_apparent_deg, g[k].aos.el_geometric_deg, 0.0);
    EXPECT_NEAR(a[k].tca.el_apparent_deg,
                apparent_from_geometric_deg(a[k].tca.el_geometric_deg, app.refraction), 1e-12);
  }
}

TEST(passes, LightingAndShadowIntervals) {
  const sgp4::Propagator sat = propagator(kIss1, kIss2);
  const StationFrame st = station(-34.587353, -58.520116, 25.0);
  const PassWindow w{sat.epoch(), sat.epoch() + 5 * kMicrosPerDay};
  PassSettings s;
  const auto passes = all_passes(sat, st, w, s);
  ASSERT_GT(passes.size(), 20u);
  std::size_t with_shadow = 0, with_umbra = 0, boundaries = 0;
  auto shadow_at = [&](Instant t) {
    sgp4::StateTeme x{};
    EXPECT_EQ(sgp4::testing::propagate_into(sat, t, &x), sgp4::Status::kOk);
    return shadow_conical(vec3_from(x.r_km), sun_teme_km(sun_position_at(t)));
  };
  for (const Pass& p : passes) {
    // TCA values are the colleague's functions at TCA.
    const Shadow sh = shadow_at(p.tca.t);
    EXPECT_EQ(p.illumination_at_tca, sh.state);
    EXPECT_DOUBLE_EQ(p.sunlit_fraction_at_tca, sh.sunlit_fraction);
    const AzEl sun = sun_az_el(st, earth_rotation_at(p.tca.t, 0.0), sun_position_at(p.tca.t));
    EXPECT_NEAR(p.sun_elevation_at_tca_deg, sun.el_geometric_deg, 1e-9);
    EXPECT_FALSE(p.shadow_truncated);
    if (p.shadow_count > 0) ++with_shadow;
    for (std::size_t k = 0; k < p.shadow_count; ++k) {
      const ShadowInterval& iv = p.shadow[k];
      EXPECT_LE(p.aos.t, iv.enter);
      EXPECT_LT(iv.enter, iv.exit);
      EXPECT_LE(iv.exit, p.los.t);
      EXPECT_EQ(iv.starts_at_aos, iv.enter == p.aos.t);
      EXPECT_EQ(iv.ends_at_los, iv.exit == p.los.t);
      // Refined boundaries: 5 ms outside the interval fully sunlit, 5 ms inside not.
      const std::int64_t d = 5000;
      if (!iv.starts_at_aos) {
        EXPECT_EQ(shadow_at(iv.enter - d).state, Illumination::kSunlit);
        EXPECT_NE(shadow_at(iv.enter + d).state, Illumination::kSunlit);
        ++boundaries;
      }
      if (!iv.ends_at_los) {
        EXPECT_EQ(shadow_at(iv.exit + d).state, Illumination::kSunlit);
        EXPECT_NE(shadow_at(iv.exit - d).state, Illumination::kSunlit);
        ++boundaries;
      }
      if (iv.has_umbra) {
        ++with_umbra;
        EXPECT_LE(iv.enter, iv.umbra_enter);
        EXPECT_LT(iv.umbra_enter, iv.umbra_exit);
        EXPECT_LE(iv.umbra_exit, iv.exit);
        if (iv.umbra_enter != iv.enter) {
          EXPECT_NE(shadow_at(iv.umbra_enter - d).state, Illumination::kUmbra);
          EXPECT_EQ(shadow_at(iv.umbra_enter + d).state, Illumination::kUmbra);
        }
        if (iv.umbra_exit != iv.exit) {
          EXPECT_EQ(shadow_at(iv.umbra_exit - d).state, Illumination::kUmbra);
          EXPECT_NE(shadow_at(iv.umbra_exit + d).state, Illumination::kUmbra);
        }
        // ISS penumbra lasts ~8 s.
        if (!iv.starts_at_aos && iv.umbra_enter != iv.enter) {
          EXPECT_NEAR(seconds_between(iv.umbra_enter, iv.enter), 8.0, 4.0);
        }
      }
    }
    if (p.shadow_count == 0) {
      // Sunlit at AOS, TCA and LOS (a check of "no interval missed" at three instants).
      EXPECT_EQ(shadow_at(p.aos.t).state, Illumination::kSunlit);
      EXPECT_EQ(shadow_at(p.tca.t).state, Illumination::kSunlit);
      EXPECT_EQ(shadow_at(p.los.t).state, Illumination::kSunlit);
    }
  }
  EXPECT_GT(with_shadow, 3u);
  EXPECT_GT(with_umbra, 3u);
  EXPECT_GT(boundaries, 2u);

  // Filters: darkness at TCA, and sunlit / eclipsed.
  PassSettings dark = s;
  dark.max_sun_elevation_deg = -12.0;
  PassSummary sum;
  const auto d = all_passes(sat, st, w, dark, &sum);
  EXPECT_LT(d.size(), passes.size());
  EXPECT_EQ(d.size() + sum.filtered_out, passes.size());
  for (const Pass& p : d) EXPECT_LE(p.sun_elevation_at_tca_deg, -12.0);
  PassSettings ecl = s;
  ecl.lighting = LightingFilter::kEclipsed;
  const auto e = all_passes(sat, st, w, ecl, &sum);
  EXPECT_EQ(e.size() + sum.filtered_out, passes.size());
  for (const Pass& p : e) {
    bool umbra = false;
    for (std::size_t k = 0; k < p.shadow_count; ++k) umbra = umbra || p.shadow[k].has_umbra;
    EXPECT_TRUE(umbra);
  }
  PassSettings lit = s;
  lit.lighting = LightingFilter::kSunlit;
  const auto l = all_passes(sat, st, w, lit, &sum);
  EXPECT_EQ(l.size() + sum.filtered_out, passes.size());
  for (const Pass& p : l) {
    EXPECT_FALSE(p.shadow_count == 1 && p.shadow[0].starts_at_aos && p.shadow[0].ends_at_los);
  }
  EXPECT_GT(e.size(), 0u);
  EXPECT_GT(l.size(), e.size() / 2);
  // Without lighting: nothing computed.
  PassSettings none = s;
  none.compute_lighting = false;
  for (const Pass& p : all_passes(sat, st, w, none)) {
    EXPECT_TRUE(std::isnan(p.sun_elevation_at_tca_deg));
    EXPECT_EQ(p.shadow_count, 0u);
  }
}

// ---- The soonest pass over many satellites --------------------------------------------------

TEST(passes, SoonestPassOverManySatellites) {
  const std::vector<CaseRow> cases = read_cases();
  std::vector<sgp4::Propagator> sats;
  sats.push_back(propagator(kIss1, kIss2));
  // Element sets with 2022 epochs (the window is the ISS's), and leo300 (a 2025 epoch: SGP4
  // may refuse to propagate it back 2.5 years; then it is skipped and counted).
  for (const char* id : {"retro", "meo", "molniya", "leo300", "sso800"}) {
    const auto c = std::find_if(cases.begin(), cases.end(),
                                [&](const CaseRow& r) { return r.set == id; });
    ASSERT_NE(c, cases.end());
    sats.push_back(propagator(c->l1, c->l2));
  }
  const StationFrame st = station(40.4314, -4.2481, 830.0);
  const PassWindow w{sats[0].epoch(), sats[0].epoch() + kMicrosPerDay};
  PassSettings s;
  s.min_elevation_deg = 10.0;
  struct Progress {
    std::size_t calls = 0, last_done = 0, total = 0;
  } prog;
  SoonestOptions opt;
  opt.progress = [](void* ctx, std::size_t done, std::size_t total) {
    auto* p = static_cast<Progress*>(ctx);
    ++p->calls;
    p->last_done = done;
    p->total = total;
    return true;
  };
  opt.progress_ctx = &prog;
  const auto r = find_soonest_pass(sats.data(), sats.size(), st, w, s, opt);
  ASSERT_TRUE(r.has_value());
  ASSERT_TRUE(r->found);
  EXPECT_EQ(prog.calls, sats.size());
  EXPECT_EQ(prog.last_done, sats.size());
  EXPECT_EQ(prog.total, sats.size());
  // The same answer by brute force over each satellite's own list.
  Instant best = w.to;
  std::size_t best_i = 0, failed = 0;
  Pass best_pass{};
  for (std::size_t i = 0; i < sats.size(); ++i) {
    Pass buf[64];
    const auto ps = find_passes(sats[i], st, w, s, buf, 64);
    if (!ps) {
      EXPECT_EQ(ps.error().code, PassErrorCode::kPropagation);
      ++failed;
      continue;
    }
    if (ps->count > 0 && buf[0].aos.t < best) {
      best = buf[0].aos.t;
      best_i = i;
      best_pass = buf[0];
    }
  }
  EXPECT_EQ(r->satellites_failed, failed);
  EXPECT_EQ(r->satellite_index, best_i);
  EXPECT_EQ(r->pass.aos.t, best);
  EXPECT_EQ(r->pass.los.t, best_pass.los.t);
  EXPECT_EQ(r->pass.tca.t, best_pass.tca.t);
  std::printf("[ soonest ] satellite %zu at +%.1f min (%zu of %zu skipped: SGP4 failed)\n",
              r->satellite_index, seconds_between(r->pass.aos.t, w.from) / 60.0,
              r->satellites_failed, sats.size());
  // Cancel from the progress callback.
  opt.progress = [](void*, std::size_t done, std::size_t) { return done < 2; };
  const auto c = find_soonest_pass(sats.data(), sats.size(), st, w, s, opt);
  ASSERT_FALSE(c.has_value());
  EXPECT_EQ(c.error().code, PassErrorCode::kCancelled);
  // A GEO that is up counts as "now" only if in-progress passes are allowed.
  std::vector<sgp4::Propagator> with_geo(sats.begin(), sats.begin() + 3);
  with_geo.push_back(propagator(kArsat1, kArsat2));
  const StationFrame sm = station(-34.587353, -58.520116, 25.0);
  SoonestOptions plain;
  const auto g1 = find_soonest_pass(with_geo.data(), with_geo.size(), sm, w, PassSettings{}, plain);
  ASSERT_TRUE(g1.has_value() && g1->found);
  EXPECT_EQ(g1->satellite_index, with_geo.size() - 1);
  EXPECT_EQ(g1->pass.aos.t, w.from);
  plain.include_in_progress = false;
  const auto g2 = find_soonest_pass(with_geo.data(), with_geo.size(), sm, w, PassSettings{}, plain);
  ASSERT_TRUE(g2.has_value() && g2->found);
  EXPECT_NE(g2->satellite_index, with_geo.size() - 1);
  EXPECT_FALSE(g2->pass.starts_before_window);
  EXPECT_EQ(find_soonest_pass(nullptr, 0, sm, w, PassSettings{}).error().code,
            PassErrorCode::kNoSatellites);
}

// ---- The generic search on plain functions --------------------------------------------------

struct Sine {
  // value = amplitude * sin(2 pi t / period) + offset, t in seconds since t0.
  Instant t0;
  double period_s, amplitude, offset;
  bool with_rate = true;
  int calls = 0;
  Result<search::Sample, search::EvaluationError> operator()(Instant t) {
    ++calls;
    const double x = kTwoPi * static_cast<double>(t - t0) * 1e-6 / period_s;
    search::Sample s;
    s.value = amplitude * std::sin(x) + offset;
    s.rate_per_s = with_rate ? amplitude * std::cos(x) * kTwoPi / period_s : search::kUnknownRate;
    return s;
  }
  search::Point point(Instant t) { return search::Point{t, *(*this)(t)}; }
};

TEST(search, RefineCrossingAndMaximum) {
  Sine f{Instant{0}, 100.0, 1.0, 0.0};
  const search::Point a = f.point(Instant{-10 * kMicrosPerSecond});
  const search::Point b = f.point(Instant{20 * kMicrosPerSecond});
  const auto c = search::refine_crossing(f, a, b, 1000);
  ASSERT_TRUE(c.has_value());
  EXPECT_LE(std::llabs(c->t.utc_us), 1000);
  EXPECT_LE(f.calls, 8);
  // The maximum at t = 25 s, by the rate (Illinois) and without it (golden section).
  const search::Point m0 = f.point(Instant{10 * kMicrosPerSecond});
  const search::Point m1 = f.point(Instant{40 * kMicrosPerSecond});
  const auto m = search::refine_maximum(f, m0, m1, 100);
  ASSERT_TRUE(m.has_value());
  EXPECT_LE(std::llabs(m->t.utc_us - 25 * kMicrosPerSecond), 100);
  Sine g{Instant{0}, 100.0, 1.0, 0.0, false};
  const auto mg = search::refine_maximum(g, search::Point{m0.t, {m0.s.value}},
                                         search::Point{m1.t, {m1.s.value}}, 100);
  ASSERT_TRUE(mg.has_value());
  EXPECT_LE(std::llabs(mg->t.utc_us - 25 * kMicrosPerSecond), 200);
  const auto mn = search::refine_minimum(f, search::Point{Instant{60 * kMicrosPerSecond}, {}},
                                         search::Point{Instant{90 * kMicrosPerSecond}, {}}, 100);
  ASSERT_TRUE(mn.has_value());
  EXPECT_LE(std::llabs(mn->t.utc_us - 75 * kMicrosPerSecond), 200);
  EXPECT_NEAR(mn->s.value, -1.0, 1e-9);
  // Errors.
  EXPECT_EQ(search::refine_crossing(f, m0, m0, 10).error().code,
            search::SearchError::kInvalidArgument);
  search::Point p1{Instant{1}, {0.5}}, p2{Instant{2}, {0.7}};
  EXPECT_EQ(search::refine_crossing(f, p1, p2, 10).error().code,
            search::SearchError::kNotBracketed);
}

TEST(search, ScanFindsHiddenPeakBetweenSamples) {
  // A sine whose peaks reach 0.001 above zero: the positive part lasts ~1.4 % of the period,
  // well between two samples 1/4 period apart, both far below zero.
  for (const bool with_rate : {true, false}) {
    Sine f{Instant{0}, 3600.0, 1.0, -0.999, with_rate};
    std::vector<search::Event> ev;
    search::ScanOptions opt;
    opt.tolerance_us = 1000;
    // Samples at 123 s + k 900 s: the peaks (900 s + k 3600 s) fall between two of them.
    const Instant from{123 * kMicrosPerSecond};
    const auto r = search::scan(f, from, from + 3 * 3600 * kMicrosPerSecond, 900 * kMicrosPerSecond,
                                opt, [&](const search::Event& e) {
                                  ev.push_back(e);
                                  return true;
                                });
    ASSERT_TRUE(r.has_value()) << search::to_string(r.error().code) << " at " << r.error().at.utc_us
                               << " with_rate " << with_rate;
    std::vector<search::EventKind> kinds;
    for (const auto& e : ev) kinds.push_back(e.kind);
    using K = search::EventKind;
    const std::vector<K> want = {K::kWindowStart, K::kRising,   K::kMaximum, K::kFalling,
                                 K::kMinimum,     K::kRising,   K::kMaximum, K::kFalling,
                                 K::kMinimum,     K::kRising,   K::kMaximum, K::kFalling,
                                 K::kMinimum,     K::kWindowEnd};
    ASSERT_EQ(kinds, want) << "with_rate " << with_rate;
    // The crossings: sin(x) = 0.999 at x = pi/2 -+ 0.04473 rad.
    const double half_width_s = std::acos(0.999) / kTwoPi * 3600.0;
    EXPECT_NEAR(static_cast<double>(ev[1].at.t.utc_us) * 1e-6, 900.0 - half_width_s, 2e-3);
    EXPECT_NEAR(static_cast<double>(ev[3].at.t.utc_us) * 1e-6, 900.0 + half_width_s, 2e-3);
    EXPECT_NEAR(static_cast<double>(ev[2].at.t.utc_us) * 1e-6, 900.0, 0.05);
    EXPECT_NEAR(ev[2].at.s.value, 0.001, 1e-7);
  }
}

Result<search::Sample, search::EvaluationError> sine_fn(void* ctx, Instant t) {
  return (*static_cast<Sine*>(ctx))(t);
}

TEST(search, FunctionRefPolicyAndStop) {
  Sine f{Instant{0}, 100.0, 1.0, 0.0};
  search::FunctionRef ref{&sine_fn, &f};
  int rises = 0;
  search::ScanOptions opt;
  opt.report_maxima = false;
  opt.report_minima = false;
  const auto r = search::scan(ref, Instant{1}, Instant{1000 * kMicrosPerSecond},
                              10 * kMicrosPerSecond, opt, [&](const search::Event& e) {
                                if (e.kind == search::EventKind::kRising) ++rises;
                                return rises < 3;
                              });
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(rises, 3);
  // A policy that vouches for nothing-happens intervals and stops.
  int steps = 0;
  const auto r2 = search::scan(
      ref, Instant{0}, Instant{1000 * kMicrosPerSecond},
      [&](const search::Point&) {
        ++steps;
        return search::StepAdvice{10 * kMicrosPerSecond, false, steps > 5};
      },
      opt, [](const search::Event&) { return true; });
  ASSERT_TRUE(r2.has_value());
  EXPECT_EQ(steps, 6);
  // Evaluation failure is reported with the instant.
  search::FunctionRef bad{[](void*, Instant t) -> Result<search::Sample, search::EvaluationError> {
                            if (t.utc_us >= 50 * kMicrosPerSecond)
                              return fail(search::EvaluationError::kFailed);
                            return search::Sample{1.0};
                          },
                          nullptr};
  const auto r3 = search::scan(bad, Instant{0}, Instant{100 * kMicrosPerSecond},
                               20 * kMicrosPerSecond, opt,
                               [](const search::Event&) { return true; });
  ASSERT_FALSE(r3.has_value());
  EXPECT_EQ(r3.error().code, search::SearchError::kEvaluation);
  EXPECT_EQ(r3.error().at, Instant{60 * kMicrosPerSecond});
}

TEST(search, SampleWithRateNamesWhyThereIsNoPoint) {
  const Instant t{10 * kMicrosPerSecond};
  // f fails at t.
  auto fails = [](Instant) -> Result<search::Sample, search::EvaluationError> {
    return fail(search::EvaluationError::kFailed);
  };
  const auto a = search::sample_with_rate(fails, t, 1000);
  ASSERT_FALSE(a);
  EXPECT_EQ(a.error(), search::EvaluationError::kFailed);
  // f gives a value that is not finite.
  auto nan = [](Instant) -> Result<search::Sample, search::EvaluationError> {
    return search::Sample{std::nan(""), 0.0};
  };
  const auto b = search::sample_with_rate(nan, t, 1000);
  ASSERT_FALSE(b);
  EXPECT_EQ(b.error(), search::EvaluationError::kNonFinite);
  // f has no rate: the forward difference's sample (at t + max(tol, 1 ms)) fails, or is not
  // finite.
  auto cut = [t](Instant at) -> Result<search::Sample, search::EvaluationError> {
    if (at > t + 1000) return fail(search::EvaluationError::kFailed);
    return search::Sample{at == t ? 1.0 : std::numeric_limits<double>::infinity()};
  };
  const auto c = search::sample_with_rate(cut, t, 5000);
  ASSERT_FALSE(c);
  EXPECT_EQ(c.error(), search::EvaluationError::kFailed);
  const auto d = search::sample_with_rate(cut, t, 1000);
  ASSERT_FALSE(d);
  EXPECT_EQ(d.error(), search::EvaluationError::kNonFinite);
  // Else the point at t, with the forward-difference rate.
  auto ramp = [](Instant at) -> Result<search::Sample, search::EvaluationError> {
    return search::Sample{2.0 * static_cast<double>(at.utc_us) * 1e-6};
  };
  const auto e = search::sample_with_rate(ramp, t, 2000);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->t, t);
  EXPECT_DOUBLE_EQ(e->s.value, 20.0);
  EXPECT_NEAR(e->s.rate_per_s, 2.0, 1e-9);
}

TEST(passes, ElevationFunctionMatchesLookAngles) {
  const sgp4::Propagator sat = propagator(kIss1, kIss2);
  const StationFrame st = station(-34.587353, -58.520116, 25.0);
  ElevationFunction f(sat, st, 0.1, refraction_none(), 5.0);
  for (int k = 0; k < 50; ++k) {
    const Instant t = sat.epoch() + k * 600 * kMicrosPerSecond;
    const auto here = f(t);
    ASSERT_TRUE(here);
    const search::Sample& s = *here;
    sgp4::StateTeme x{};
    ASSERT_EQ(sgp4::testing::propagate_into(sat, t, &x), sgp4::Status::kOk);
    const LookAngles la = look_angles(st, earth_rotation_at(t, 0.1),
                                      StateVector{vec3_from(x.r_km), vec3_from(x.v_km_s)});
    EXPECT_NEAR(s.value, la.el_geometric_deg - 5.0, 1e-10);
    // The rate against a central difference of the elevation.
    const auto after = f(t + 50000);
    const auto before = f(t - 50000);
    ASSERT_TRUE(after && before);
    const search::Sample& p = *after;
    const search::Sample& m = *before;
    EXPECT_NEAR(s.rate_per_s, (p.value - m.value) / 0.1, 2e-5);
    // The curvature (two-body only) against a difference of the rates.
    EXPECT_NEAR(s.curvature_per_s2, (p.rate_per_s - m.rate_per_s) / 0.1,
                2e-3 * std::fabs(s.curvature_per_s2) + 1e-6);
  }
}

}  // namespace
