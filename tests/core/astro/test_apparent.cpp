// The observed place of a star (apparent.hpp) against ERFA's atco13/atoc13/epv00 (python3-erfa,
// run through scripts/astro_oracle.py): 20 catalog stars x 5 stations (both hemispheres, 19 to
// 70 deg latitude, 10 m to 4200 m) x 7 dates 1990-2050.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "lazo/astro/apparent.hpp"
#include "lazo/sky/sun.hpp"

using namespace lazo;

namespace {

Instant at(const char* iso) {
  const std::string s = iso;
  return *parse_iso8601(s.data(), s.size());
}

struct Station {
  Geodetic g;
  PolarMotion pm;
  double temperature_c;
};
// Munich, Cape Town, Tromso, Paranal, Mauna Kea: north and south, 19-70 deg, 10-4200 m.
const Station kStations[] = {
    {{48.15, 11.58, 520.0}, {0.12, 0.35}, 5.0},
    {{-33.93, 18.42, 10.0}, {-0.05, 0.21}, 18.0},
    {{69.65, 18.96, 100.0}, {0.25, 0.45}, -12.0},
    {{-24.627, -70.404, 2635.0}, {0.03, 0.30}, 12.0},
    {{19.823, -155.47, 4205.0}, {0.18, 0.27}, 0.0},
};
const char* const kDates[] = {"1990-03-01T03:10:00Z", "1998-07-15T21:45:30Z",
                              "2005-11-20T11:00:00Z", "2013-02-10T00:30:00Z",
                              "2021-06-30T17:20:00Z", "2034-09-05T06:05:00Z",
                              "2050-12-01T14:40:00Z"};
const double kDut1[] = {-0.2, 0.35, -0.6, 0.25, -0.15, 0.1, -0.4};
const char* const kStars[] = {"Sirius",  "Canopus", "Rigil Kentaurus", "Arcturus", "Vega",
                              "Capella", "Rigel",   "Procyon",         "Achernar", "Betelgeuse",
                              "Altair",  "Acrux",   "Antares",         "Spica",    "Fomalhaut",
                              "Deneb",   "Polaris", "Atria",           "Kochab",   "Miaplacidus"};

const CatalogStar* find(const char* name) {
  for (std::size_t i = 0; i < bright_star_count(); ++i)
    if (std::strcmp(bright_stars()[i].name, name) == 0) return &bright_stars()[i];
  return nullptr;
}

// One oracle call: the lines go to a scratch file, the answers come back as numbers.
std::vector<std::vector<double>> oracle(const char* mode, const std::vector<std::string>& lines,
                                        std::size_t fields) {
  // The process id in the name: two runs at once (release and sanitizer builds, two checkouts)
  // must not read each other's lines.
  const std::string path = ::testing::TempDir() + "lazo_astro_oracle_" + mode + "_" +
                           std::to_string(::getpid()) + ".txt";
  {
    std::ofstream out(path);
    for (const std::string& l : lines) out << l << '\n';
  }
  const std::string cmd = std::string(LAZO_PYTHON) + ' ' + LAZO_SOURCE_DIR +
                          "/scripts/astro_oracle.py " + mode + ' ' + path + " 2>/dev/null";
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(cmd.c_str(), "r"), pclose);
  std::vector<std::vector<double>> rows;
  if (!pipe) return rows;
  char buf[1024];
  while (std::fgets(buf, sizeof buf, pipe.get()) != nullptr) {
    std::istringstream in(buf);
    std::vector<double> v(fields);
    for (double& x : v) in >> x;
    rows.push_back(v);
  }
  std::remove(path.c_str());
  return rows;
}

bool have_erfa() {
  const std::string py = LAZO_PYTHON;
  return !py.empty() && std::system((py + " -c 'import erfa' > /dev/null 2>&1").c_str()) == 0;
}

// Angle on the sky between two az/el pairs, arcsec.
double separation_arcsec(double az1, double el1, double az2, double el2) {
  return angle_between_rad(enu_unit_from_az_el(az1, el1), enu_unit_from_az_el(az2, el2)) *
         kRadToArcsec;
}

struct Case {
  const CatalogStar* star;
  std::size_t station;
  std::size_t date;
};

std::vector<Case> all_cases() {
  std::vector<Case> cases;
  for (const char* n : kStars)
    for (std::size_t s = 0; s < std::size(kStations); ++s)
      for (std::size_t d = 0; d < std::size(kDates); ++d) cases.push_back({find(n), s, d});
  return cases;
}

double pressure_of(std::size_t station) {
  return standard_pressure_hpa_at_height(kStations[station].g.height_m);
}

std::string oracle_line(const Case& c, bool refracted) {
  const Station& st = kStations[c.station];
  std::ostringstream l;
  l.precision(17);
  l << c.star->ra_deg << ' ' << c.star->dec_deg << ' ' << c.star->pm_ra_cosdec_mas_yr << ' '
    << c.star->pm_dec_mas_yr << ' ' << c.star->parallax_mas << ' ' << c.star->radial_velocity_km_s
    << ' ' << at(kDates[c.date]).utc_us << ' ' << kDut1[c.date] << ' ' << st.g.lon_deg << ' '
    << st.g.lat_deg << ' ' << st.g.height_m << ' ' << st.pm.xp_arcsec << ' ' << st.pm.yp_arcsec
    << ' ' << (refracted ? pressure_of(c.station) : 0.0) << ' ' << st.temperature_c;
  return l.str();
}

ObservedAzEl lazo_place(const Case& c, bool refracted, const astro_detail::Steps& steps = {}) {
  const Station& st = kStations[c.station];
  const StationFrame frame = *make_station_frame(st.g, st.pm);
  const AstroEpoch ep = *astro_detail::astro_epoch_steps(at(kDates[c.date]), kDut1[c.date], steps);
  const RefractionSettings r = refracted
                                   ? *refraction_custom(pressure_of(c.station), st.temperature_c)
                                   : refraction_none();
  return *astro_detail::observe_star_steps(*c.star, ep, frame, r, steps);
}

// Max and RMS separation from ERFA's unrefracted place over all cases.
struct Errors {
  double max_arcsec = 0;
  double rms_arcsec = 0;
};
Errors unrefracted_errors(const std::vector<Case>& cases,
                          const std::vector<std::vector<double>>& erfa,
                          const astro_detail::Steps& steps) {
  Errors e;
  double sum2 = 0;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const ObservedAzEl p = lazo_place(cases[i], false, steps);
    const double d = separation_arcsec(p.az_deg, p.el_unrefracted_deg, erfa[i][0], erfa[i][1]);
    e.max_arcsec = std::fmax(e.max_arcsec, d);
    sum2 += d * d;
  }
  e.rms_arcsec = std::sqrt(sum2 / static_cast<double>(cases.size()));
  return e;
}

class AstroErfa : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!have_erfa()) GTEST_SKIP() << "python3-erfa not available";
  }
};

}  // namespace

TEST(apparent, TwentyStarsAreInTheCatalog) {
  for (const char* n : kStars) EXPECT_NE(find(n), nullptr) << n;
}

TEST_F(AstroErfa, UnrefractedWithinOneArcsecOfAtco13) {
  const std::vector<Case> cases = all_cases();
  std::vector<std::string> lines;
  for (const Case& c : cases) lines.push_back(oracle_line(c, false));
  const auto erfa = oracle("observe", lines, 2);
  ASSERT_EQ(erfa.size(), cases.size());
  const Errors e = unrefracted_errors(cases, erfa, {});
  std::printf("unrefracted vs erfa.atco13, %zu cases: max %.3f\" rms %.3f\"\n", cases.size(),
              e.max_arcsec, e.rms_arcsec);
  EXPECT_LT(e.max_arcsec, 1.0);
}

// Each step of the chain brings lazo closer to ERFA: without it the agreement is lost (the
// large steps) or measurably worse (diurnal aberration, <= 0.32"; parallax, <= 0.74").
TEST_F(AstroErfa, EveryStepMatters) {
  const std::vector<Case> cases = all_cases();
  std::vector<std::string> lines;
  for (const Case& c : cases) lines.push_back(oracle_line(c, false));
  const auto erfa = oracle("observe", lines, 2);
  ASSERT_EQ(erfa.size(), cases.size());
  const Errors all = unrefracted_errors(cases, erfa, {});
  astro_detail::Steps no_aberration;
  no_aberration.annual_aberration = false;
  astro_detail::Steps no_nutation;
  no_nutation.nutation = false;
  astro_detail::Steps no_diurnal;
  no_diurnal.diurnal_aberration = false;
  astro_detail::Steps no_parallax;
  no_parallax.parallax = false;
  const Errors e_ab = unrefracted_errors(cases, erfa, no_aberration);
  const Errors e_nut = unrefracted_errors(cases, erfa, no_nutation);
  const Errors e_di = unrefracted_errors(cases, erfa, no_diurnal);
  const Errors e_px = unrefracted_errors(cases, erfa, no_parallax);
  std::printf(
      "max/rms without: aberration %.2f/%.2f\", nutation %.2f/%.2f\", diurnal %.3f/%.3f\","
      " parallax %.3f/%.3f\"; all steps %.3f/%.3f\"\n",
      e_ab.max_arcsec, e_ab.rms_arcsec, e_nut.max_arcsec, e_nut.rms_arcsec, e_di.max_arcsec,
      e_di.rms_arcsec, e_px.max_arcsec, e_px.rms_arcsec, all.max_arcsec, all.rms_arcsec);
  EXPECT_GT(e_ab.max_arcsec, 10.0);
  EXPECT_GT(e_nut.max_arcsec, 5.0);
  EXPECT_GT(e_di.rms_arcsec, 1.2 * all.rms_arcsec);
  EXPECT_GT(e_px.max_arcsec, all.max_arcsec + 0.2);
}

// Refraction: the targets' A tan z + B tan^3 z (tan_z_refraction, refraction.hpp) is ERFA's
// model (refco with dry air at 0.55 um, applied as atioq does), so the refracted place is
// atco13's within the 1" at every elevation of the cases above 5 deg (measured: 0.06"
// max, the unrefracted steps' 0.063"). Below ~2.9 deg both hold the refraction at its value
// there; lazo's satellites keep Saemundsson, 3-5 % more (refraction.hpp).
TEST_F(AstroErfa, RefractedWithinOneArcsecOfAtco13) {
  const std::vector<Case> cases = all_cases();
  std::vector<std::string> lines;
  for (const Case& c : cases) lines.push_back(oracle_line(c, true));
  const auto erfa = oracle("observe", lines, 2);
  ASSERT_EQ(erfa.size(), cases.size());
  double worst_high = 0, worst_low = 0, lowest = 90;
  int n_high = 0, n_low = 0;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    if (erfa[i][1] < 5.0) continue;
    const ObservedAzEl p = lazo_place(cases[i], true);
    const double d = separation_arcsec(p.az_deg, p.el_deg, erfa[i][0], erfa[i][1]);
    lowest = std::fmin(lowest, erfa[i][1]);
    if (erfa[i][1] >= 15.0) {
      worst_high = std::fmax(worst_high, d);
      ++n_high;
    } else {
      worst_low = std::fmax(worst_low, d);
      ++n_low;
    }
    // The refraction itself is there (58" tan z at 1010 hPa, less at a high station's
    // pressure: > 5" below 70 deg at every station of the cases).
    if (erfa[i][1] < 70.0) {
      EXPECT_GT(p.el_deg - p.el_unrefracted_deg, 5.0 / 3600) << i;
    }
  }
  std::printf(
      "refracted vs erfa.atco13: el >= 15: %d cases, max %.3f\"; 5..15: %d cases, max %.3f\" "
      "(lowest %.1f deg)\n",
      n_high, worst_high, n_low, worst_low, lowest);
  EXPECT_GT(n_high, 200);
  EXPECT_GT(n_low, 10);
  EXPECT_LT(worst_high, 1.0);
  EXPECT_LT(worst_low, 1.0);
}

TEST_F(AstroErfa, EarthVelocityAgainstEpv00) {
  std::vector<std::string> lines;
  std::vector<Instant> ts;
  for (int y = 1990; y <= 2050; y += 1) {
    for (int m : {1, 4, 7, 10}) {
      char iso[32];
      std::snprintf(iso, sizeof iso, "%04d-%02d-11T06:00:00Z", y, m);
      ts.push_back(at(iso));
      lines.push_back(std::to_string(ts.back().utc_us));
    }
  }
  const auto erfa = oracle("earth", lines, 6);
  ASSERT_EQ(erfa.size(), ts.size());
  double worst_v_km_s = 0, worst_r_au = 0;
  for (std::size_t i = 0; i < ts.size(); ++i) {
    const AstroEpoch ep = *astro_epoch(ts[i], 0.0);
    const EarthBarycentric e = earth_barycentric(ep.tt_years_j2000);
    const Vec3 dr = e.position_au - Vec3{erfa[i][0], erfa[i][1], erfa[i][2]};
    const Vec3 dv = e.velocity_au_d - Vec3{erfa[i][3], erfa[i][4], erfa[i][5]};
    worst_r_au = std::fmax(worst_r_au, norm(dr));
    worst_v_km_s = std::fmax(worst_v_km_s, norm(dv) * kAstronomicalUnitKm / 86400.0);
  }
  // |dv| / c is the aberration error: 0.004 km/s -> 0.003". The position error is the Sun's
  // reflex on Uranus and Neptune, which the model leaves out. (A Kepler orbit of the Earth-Moon
  // barycentre is 0.03 km/s and 0.01 au off: these limits would fail it.)
  std::printf("Earth vs epv00 1990-2050: position %.2e au, velocity %.4f km/s (%.3f\")\n",
              worst_r_au, worst_v_km_s, worst_v_km_s / kSpeedOfLightKmS * kRadToArcsec);
  EXPECT_LT(worst_v_km_s, 0.004);
  EXPECT_LT(worst_r_au, 0.004);
}

TEST_F(AstroErfa, InverseAgainstAtoc13AndRoundTrip) {
  std::vector<std::string> lines;
  std::vector<Case> cases;
  for (const Case& c : all_cases())
    if (c.date % 3 == 0) cases.push_back(c);
  std::vector<ObservedAzEl> places;
  for (const Case& c : cases) {
    places.push_back(lazo_place(c, false));
    const Station& st = kStations[c.station];
    std::ostringstream l;
    l.precision(17);
    l << places.back().az_deg << ' ' << places.back().el_unrefracted_deg << ' '
      << at(kDates[c.date]).utc_us << ' ' << kDut1[c.date] << ' ' << st.g.lon_deg << ' '
      << st.g.lat_deg << ' ' << st.g.height_m << ' ' << st.pm.xp_arcsec << ' ' << st.pm.yp_arcsec;
    lines.push_back(l.str());
  }
  const auto erfa = oracle("inverse", lines, 2);
  ASSERT_EQ(erfa.size(), cases.size());
  double worst_erfa = 0, worst_trip = 0;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const Case& c = cases[i];
    const Station& st = kStations[c.station];
    const StationFrame frame = *make_station_frame(st.g, st.pm);
    const AstroEpoch ep = *astro_epoch(at(kDates[c.date]), kDut1[c.date]);
    const IcrsDirection d = *icrs_from_observed(places[i].az_deg, places[i].el_unrefracted_deg, ep,
                                                frame, refraction_none());
    const Vec3 u = enu_unit_from_az_el(90.0 - d.ra_deg, d.dec_deg);  // any fixed mapping
    const Vec3 w = enu_unit_from_az_el(90.0 - erfa[i][0], erfa[i][1]);
    worst_erfa = std::fmax(worst_erfa, angle_between_rad(u, w) * kRadToArcsec);
    // Round trip through the refracted forward and inverse.
    const RefractionSettings r = *refraction_custom(pressure_of(c.station), st.temperature_c);
    const ObservedAzEl fwd = *observe_icrs(d.ra_deg, d.dec_deg, ep, frame, r);
    const IcrsDirection back = *icrs_from_observed(fwd.az_deg, fwd.el_deg, ep, frame, r);
    const Vec3 b = enu_unit_from_az_el(90.0 - back.ra_deg, back.dec_deg);
    worst_trip = std::fmax(worst_trip, angle_between_rad(u, b) * kRadToArcsec);
  }
  std::printf("inverse vs erfa.atoc13: max %.3f\"; refracted round trip max %.2e\"\n", worst_erfa,
              worst_trip);
  EXPECT_LT(worst_erfa, 1.0);
  EXPECT_LT(worst_trip, 1e-6);
}

TEST(apparent, ErrorsAreValues) {
  const StationFrame st = *make_station_frame({48.0, 11.0, 500.0});
  EXPECT_EQ(astro_epoch(at("2025-01-01T00:00:00Z"), 200.5).error(), AstroError::kDut1Range);
  EXPECT_TRUE(astro_epoch(at("2060-01-01T00:00:00Z"), -40.0));  // a UT1 of decades ahead
  // The Earth's series, and so every apparent place, are refused outside 1900..2100.
  EXPECT_EQ(astro_epoch(at("1899-12-31T23:59:59Z"), 0.0).error(), AstroError::kDateRange);
  EXPECT_EQ(astro_epoch(at("2100-01-01T00:00:01Z"), 0.0).error(), AstroError::kDateRange);
  EXPECT_EQ(astro_epoch(at("2025-01-01T00:00:00Z"), NAN).error(), AstroError::kNonFinite);
  const AstroEpoch ep = *astro_epoch(at("2025-01-01T00:00:00Z"), 0.1);
  EXPECT_EQ(observe_icrs(10.0, 91.0, ep, st, refraction_none()).error(), AstroError::kDecRange);
  EXPECT_EQ(observe_icrs(NAN, 0.0, ep, st, refraction_none()).error(), AstroError::kNonFinite);
  CatalogStar s = *find("Vega");
  s.parallax_mas = -1.0;
  EXPECT_EQ(observe_star(s, ep, st, refraction_none()).error(), AstroError::kParallaxRange);
  EXPECT_EQ(icrs_from_observed(10.0, 95.0, ep, st, refraction_none()).error(),
            AstroError::kElevationRange);
  EXPECT_STREQ(to_string(AstroError::kDecRange), "declination outside -90..90 deg");
}

TEST(apparent, PolarisStaysNearTheLatitude) {
  // Polaris is 0.7 deg from the pole: its elevation is the latitude within ~0.8 deg, always.
  const StationFrame st = *make_station_frame({52.0, 5.0, 0.0});
  for (int h = 0; h < 24; h += 3) {
    const AstroEpoch ep = *astro_epoch(at("2026-12-24T00:00:00Z") + h * 3600 * kMicrosPerSecond, 0);
    const ObservedAzEl p = *observe_star(*find("Polaris"), ep, st, refraction_standard());
    EXPECT_NEAR(p.el_unrefracted_deg, 52.0, 0.8);
    EXPECT_GT(p.el_deg, p.el_unrefracted_deg);
  }
}
