// Station geometry, Earth rotation and look angles, against Skyfield 1.45 (vectors made by
// scripts/gen_geometry_vectors.py, see tests/data/geometry/*.csv headers) and against
// textbook values.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "core/vector_csv.hpp"
#include "lazo/sky/frames.hpp"

namespace {

using namespace lazo;

using namespace lazo::test;
Csv read_csv(const std::string& name) { return read_vector_csv("geometry", name); }

std::int64_t int64(const std::vector<std::string>& row, std::size_t i) {
  return std::strtoll(row[i].c_str(), nullptr, 10);
}

StationFrame station(double lat, double lon, double h, PolarMotion pm = {}) {
  const auto s = make_station_frame(Geodetic{lat, lon, h}, pm);
  EXPECT_TRUE(s.has_value());
  return *s;
}

// ---- Against Skyfield --------------------------------------------------------------------

TEST(frames, TopocentricMatchesSkyfield) {
  const Csv csv = read_csv("topocentric.csv");
  ASSERT_GE(csv.rows.size(), 500u);
  const std::size_t c_case = csv.col("case"), c_lat = csv.col("lat_deg"),
                    c_lon = csv.col("lon_deg"), c_h = csv.col("height_m"), c_t = csv.col("unix_us"),
                    c_dut1 = csv.col("dut1_s"), c_xp = csv.col("xp_arcsec"),
                    c_yp = csv.col("yp_arcsec"), c_rx = csv.col("rx_km"), c_vx = csv.col("vx_km_s"),
                    c_az = csv.col("az_deg"), c_el = csv.col("el_deg"),
                    c_range = csv.col("range_km"), c_rr = csv.col("range_rate_km_s");
  double max_el_arcsec = 0, max_az_sky_arcsec = 0, max_az_arcsec = 0, max_range_m = 0,
         max_rr_mm_s = 0, max_rr_no_pm_mm_s = 0;
  std::map<std::string, int> cases;
  int above = 0;
  for (const auto& row : csv.rows) {
    const StationFrame st = station(num(row, c_lat), num(row, c_lon), num(row, c_h),
                                    PolarMotion{num(row, c_xp), num(row, c_yp)});
    const EarthRotation rot = earth_rotation_at(Instant{int64(row, c_t)}, num(row, c_dut1));
    const StateVector teme{{num(row, c_rx), num(row, c_rx + 1), num(row, c_rx + 2)},
                           {num(row, c_vx), num(row, c_vx + 1), num(row, c_vx + 2)}};
    const LookAngles look = look_angles(st, rot, teme);
    const AzEl fast = az_el(st, rot, teme.r_km);
    const double el_ref = num(row, c_el);
    const double daz = wrap180(look.az_deg - num(row, c_az)) * 3600.0;
    const double del = (look.el_geometric_deg - el_ref) * 3600.0;
    max_el_arcsec = std::fmax(max_el_arcsec, std::fabs(del));
    max_az_sky_arcsec = std::fmax(max_az_sky_arcsec, std::fabs(daz * std::cos(el_ref * kDegToRad)));
    if (el_ref < 89.0) max_az_arcsec = std::fmax(max_az_arcsec, std::fabs(daz));
    max_range_m = std::fmax(max_range_m, std::fabs(look.range_km - num(row, c_range)) * 1000.0);
    const double drr_mm_s = std::fabs(look.range_rate_km_s - num(row, c_rr)) * 1e6;
    max_rr_mm_s = std::fmax(max_rr_mm_s, drr_mm_s);
    if (num(row, c_xp) == 0.0 && num(row, c_yp) == 0.0) {
      max_rr_no_pm_mm_s = std::fmax(max_rr_no_pm_mm_s, drr_mm_s);
    }
    // The position-only path is the same arithmetic.
    EXPECT_DOUBLE_EQ(fast.az_deg, look.az_deg);
    EXPECT_DOUBLE_EQ(fast.el_geometric_deg, look.el_geometric_deg);
    EXPECT_DOUBLE_EQ(fast.range_km, look.range_km);
    EXPECT_GE(look.az_deg, 0.0);
    EXPECT_LT(look.az_deg, 360.0);
    cases[row[c_case]]++;
    above += el_ref > 0 ? 1 : 0;
  }
  std::printf("  %zu samples, %zu element sets, %d above the horizon\n", csv.rows.size(),
              cases.size(), above);
  std::printf(
      "  max |d el| %.3g arcsec, max |d az|cos(el) %.3g arcsec, max |d az| (el<89) %.3g "
      "arcsec, max |d range| %.3g m, max |d range rate| %.3g mm/s (%.3g without polar motion)\n",
      max_el_arcsec, max_az_sky_arcsec, max_az_arcsec, max_range_m, max_rr_mm_s, max_rr_no_pm_mm_s);
  EXPECT_GE(cases.size(), 10u);
  EXPECT_LE(max_el_arcsec, 1.0);
  EXPECT_LE(max_az_sky_arcsec, 1.0);
  EXPECT_LE(max_az_arcsec, 1.0);
  EXPECT_LE(max_range_m, 1.0);
  // Range rate: Skyfield moves its station at 7.2921150e-5 rad/s about the ITRS z axis; lazo
  // at d(GMST82)/dt = 7.29211585e-5 rad/s about the PEF (CIP) axis. Without polar motion that
  // is 0.05 mm/s; with xp, yp ~0.3" the two axes differ by ~1.6e-6 rad, ~0.9 mm/s.
  EXPECT_LE(max_rr_no_pm_mm_s, 0.1);
  EXPECT_LE(max_rr_mm_s, 1.5);
}

TEST(frames, TemeToItrfMatchesSkyfield) {
  const Csv csv = read_csv("teme_itrf.csv");
  ASSERT_GE(csv.rows.size(), 100u);
  const std::size_t c_t = csv.col("unix_us"), c_dut1 = csv.col("dut1_s"),
                    c_xp = csv.col("xp_arcsec"), c_yp = csv.col("yp_arcsec"),
                    c_rx = csv.col("rx_km"), c_vx = csv.col("vx_km_s"), c_ix = csv.col("itrf_x_km"),
                    c_ivx = csv.col("itrf_vx_km_s");
  double max_r_mm = 0, max_v_um_s = 0;
  for (const auto& row : csv.rows) {
    const EarthRotation rot = earth_rotation_at(Instant{int64(row, c_t)}, num(row, c_dut1));
    const PolarMotion pm{num(row, c_xp), num(row, c_yp)};
    const StateVector teme{{num(row, c_rx), num(row, c_rx + 1), num(row, c_rx + 2)},
                           {num(row, c_vx), num(row, c_vx + 1), num(row, c_vx + 2)}};
    const StateVector itrf = teme_to_itrf(rot, pm, teme);
    const Vec3 r_ref{num(row, c_ix), num(row, c_ix + 1), num(row, c_ix + 2)};
    const Vec3 v_ref{num(row, c_ivx), num(row, c_ivx + 1), num(row, c_ivx + 2)};
    max_r_mm = std::fmax(max_r_mm, norm(itrf.r_km - r_ref) * 1e6);
    max_v_um_s = std::fmax(max_v_um_s, norm(itrf.v_km_s - v_ref) * 1e9);
  }
  std::printf("  TEME->ITRF: max |d r| %.3g mm, max |d v| %.3g um/s over %zu states\n", max_r_mm,
              max_v_um_s, csv.rows.size());
  EXPECT_LE(max_r_mm, 1.0);
  EXPECT_LE(max_v_um_s, 1.0);
}

TEST(frames, VectorsRegenerateIdentically) {
  // Provenance: the committed vectors are exactly what the generator writes. Needs Debian's
  // python3-skyfield 1.45 (the version recorded in the file headers); skipped elsewhere.
  const std::string py = LAZO_PYTHON;
  if (py.empty()) GTEST_SKIP() << "no system python";
  const std::string probe =
      py +
      " -c \"import skyfield, erfa, sys; sys.exit(0 if skyfield.__version__ == '1.45' else 3)\"";
  if (std::system((probe + " > /dev/null 2>&1").c_str()) != 0) {
    GTEST_SKIP() << "python3-skyfield 1.45 / python3-erfa not available";
  }
  const std::string cmd = py + " " + std::string(LAZO_SOURCE_DIR) +
                          "/scripts/gen_geometry_vectors.py --check";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
}

// ---- Stations ------------------------------------------------------------------------------

TEST(frames, GeodeticToEcef) {
  const auto eq = geodetic_to_ecef_km({0.0, 0.0, 0.0});
  ASSERT_TRUE(eq.has_value());
  EXPECT_NEAR(eq->x, 6378.137, 1e-9);
  EXPECT_NEAR(eq->y, 0.0, 1e-9);
  EXPECT_NEAR(eq->z, 0.0, 1e-9);
  // North pole: the polar radius b = a (1 - f) = 6356.752314245 km (NIMA TR8350.2 table 3.1).
  const auto np = geodetic_to_ecef_km({90.0, 123.0, 1000.0});
  ASSERT_TRUE(np.has_value());
  EXPECT_NEAR(np->z, 6356.752314245 + 1.0, 1e-8);
  EXPECT_NEAR(std::hypot(np->x, np->y), 0.0, 1e-9);
  // 90 deg east on the equator, 100 m up.
  const auto e90 = geodetic_to_ecef_km({0.0, 90.0, 100.0});
  ASSERT_TRUE(e90.has_value());
  EXPECT_NEAR(e90->y, 6378.237, 1e-9);
  // lon -58.52 and 301.48 are the same meridian.
  const auto a = geodetic_to_ecef_km({-34.587353, -58.520116, 25.0});
  const auto b = geodetic_to_ecef_km({-34.587353, 360.0 - 58.520116, 25.0});
  ASSERT_TRUE(a.has_value() && b.has_value());
  EXPECT_LT(norm(*a - *b), 1e-9);
  // The geodetic latitude is the angle of the normal: the station lies on the ellipsoid
  // x^2/a^2 + z^2/b^2 = 1 at zero height.
  const auto s = geodetic_to_ecef_km({-34.587353, -58.520116, 0.0});
  const double a2 = 6378.137 * 6378.137, b2 = 6356.752314245 * 6356.752314245;
  EXPECT_NEAR((s->x * s->x + s->y * s->y) / a2 + s->z * s->z / b2, 1.0, 1e-12);
}

TEST(frames, StationValidationErrorsAreValues) {
  EXPECT_EQ(make_station_frame({90.5, 0, 0}).error(), StationError::kLatitudeRange);
  EXPECT_EQ(make_station_frame({-91, 0, 0}).error(), StationError::kLatitudeRange);
  EXPECT_EQ(make_station_frame({0, 361, 0}).error(), StationError::kLongitudeRange);
  EXPECT_EQ(make_station_frame({0, -360.5, 0}).error(), StationError::kLongitudeRange);
  EXPECT_EQ(make_station_frame({0, 0, 100'001}).error(), StationError::kHeightRange);
  EXPECT_EQ(make_station_frame({0, 0, -11'001}).error(), StationError::kHeightRange);
  EXPECT_EQ(make_station_frame({std::nan(""), 0, 0}).error(), StationError::kNonFinite);
  EXPECT_EQ(make_station_frame({0, HUGE_VAL, 0}).error(), StationError::kNonFinite);
  EXPECT_EQ(make_station_frame({0, 0, 0}, {2.5, 0}).error(), StationError::kPolarMotionRange);
  EXPECT_EQ(make_station_frame({0, 0, 0}, {0, std::nan("")}).error(), StationError::kNonFinite);
  EXPECT_EQ(geodetic_to_ecef_km({100, 0, 0}).error(), StationError::kLatitudeRange);
  EXPECT_TRUE(make_station_frame({90, 360, 100'000}).has_value());
  EXPECT_TRUE(make_station_frame({-90, -360, -11'000}, {-2, 2}).has_value());
  EXPECT_STRNE(to_string(StationError::kHeightRange), "");
}

TEST(frames, StationAxesAreOrthonormalAndPolarMotionRotatesThem) {
  const StationFrame st = station(78.229772, 15.407786, 500.0, {0.2345, 0.3456});
  EXPECT_NEAR(norm(st.east), 1.0, 1e-15);
  EXPECT_NEAR(norm(st.north), 1.0, 1e-15);
  EXPECT_NEAR(norm(st.up), 1.0, 1e-15);
  EXPECT_NEAR(dot(st.east, st.north), 0.0, 1e-15);
  EXPECT_NEAR(dot(st.north, st.up), 0.0, 1e-15);
  // Right-handed: east x north = up.
  EXPECT_LT(norm(cross(st.east, st.north) - st.up), 1e-15);
  // Polar motion moves the station by |W - I| r ~ 0.42 arcsec * 6360 km ~ 13 m.
  const double moved_m = norm(st.pef_km - st.itrf_km) * 1000.0;
  EXPECT_GT(moved_m, 5.0);
  EXPECT_LT(moved_m, 20.0);
  const Vec3 back = pef_to_itrf(st.polar_motion, st.pef_km);
  EXPECT_LT(norm(back - st.itrf_km), 1e-12);
}

// ---- Earth rotation ----------------------------------------------------------------------------

TEST(frames, Gmst82TextbookValues) {
  // At J2000.0 (2000-01-01 12:00 UT1) GMST = 18.697374558 h (the constant of the IAU 1982
  // formula: 67310.54841 s).
  EXPECT_NEAR(gmst82_rad({2451545.0, 0.0}) * kRadToDeg, 18.697374558 * 15.0, 1e-7);
  // Vallado, "Fundamentals of Astrodynamics and Applications", Example 3-5: 1992 August 20,
  // 12:14 UT1 (JD 2448855.009722) -> GMST = 152.578787810 deg.
  const JulianDate jd{2448854.5, (12.0 * 60.0 + 14.0) / 1440.0};
  EXPECT_NEAR(gmst82_rad(jd) * kRadToDeg, 152.578787810, 1e-6);
  // The same instant as an Instant with UT1 = UTC.
  const EarthRotation r = earth_rotation_at(Instant::from_unix_s(714312840), 0.0);
  EXPECT_NEAR(r.gmst_rad * kRadToDeg, 152.578787810, 1e-6);
  EXPECT_NEAR(r.cos_gmst, std::cos(r.gmst_rad), 1e-16);
  // Rate: 1.00273790935 turns per UT1 day plus the T term.
  EXPECT_NEAR(gmst82_rate_rad_s({2451545.0, 0.0}), 7.2921158553e-5, 1e-15);
  // dUT1 of +1 s advances GMST by the rate times 1 s.
  const EarthRotation r1 = earth_rotation_at(Instant::from_unix_s(714312840), 1.0);
  EXPECT_NEAR(r1.gmst_rad - r.gmst_rad, 7.2921158553e-5, 1e-12);
}

TEST(frames, SiderealClockMatchesFullFormulaWithinADay) {
  const Instant t0 = Instant::from_unix_ms(1'740'571'200'123);  // 2025-02-26
  const SiderealClock clock = sidereal_clock(t0, -0.0123);
  double worst = 0;
  for (std::int64_t s = -86'400; s <= 86'400; s += 997) {
    const Instant t = t0 + s * kMicrosPerSecond + 321;
    const EarthRotation exact = earth_rotation_at(t, -0.0123);
    const EarthRotation lin = earth_rotation(clock, t);
    worst = std::fmax(worst, std::fabs(std::remainder(lin.gmst_rad - exact.gmst_rad, kTwoPi)));
    EXPECT_GE(lin.gmst_rad, 0.0);
    EXPECT_LT(lin.gmst_rad, kTwoPi);
  }
  std::printf("  sidereal clock vs full GMST82 over +-1 day: %.3g rad\n", worst);
  EXPECT_LT(worst, 1e-11);
}

TEST(frames, RoundTripsAreExact) {
  const EarthRotation rot = earth_rotation_at(Instant::from_unix_s(1'700'000'000), 0.1);
  const StateVector teme{{-4000.1, 5123.4, 2345.6}, {-5.1, -3.2, 4.4}};
  const StateVector back = pef_to_teme(rot, teme_to_pef(rot, teme));
  EXPECT_LT(norm(back.r_km - teme.r_km), 1e-11);
  EXPECT_LT(norm(back.v_km_s - teme.v_km_s), 1e-14);
  const PolarMotion pm{0.3, -0.4};
  EXPECT_LT(norm(itrf_to_pef(pm, pef_to_itrf(pm, teme.r_km)) - teme.r_km), 1e-11);
  // The Earth-rotation term: a point fixed in PEF has zero PEF velocity.
  const Vec3 fixed_pef{1000.0, 6000.0, 500.0};
  const StateVector inertial = pef_to_teme(rot, StateVector{fixed_pef, {0, 0, 0}});
  EXPECT_NEAR(norm(inertial.v_km_s), rot.omega_rad_s * std::hypot(1000.0, 6000.0), 1e-15);
  const StateVector pef = teme_to_pef(rot, inertial);
  EXPECT_LT(norm(pef.v_km_s), 1e-16);
}

// ---- Look angles ---------------------------------------------------------------------------

TEST(frames, AzimuthConventionAndInverse) {
  // A target straight up, north, east, south, west of a station.
  const StationFrame st = station(-34.587353, -58.520116, 25.0);
  const EarthRotation rot = earth_rotation_at(Instant::from_unix_s(1'750'000'000), 0.0);
  struct Case {
    Vec3 enu;
    double az, el;
  } cases[] = {{{0, 1000, 0}, 0, 0},    {{1000, 0, 0}, 90, 0},
               {{0, -1000, 0}, 180, 0}, {{-1000, 0, 0}, 270, 0},
               {{0, 0, 500}, 0, 90},    {{500, 500, 707.1067811865476}, 45, 45}};
  for (const Case& c : cases) {
    const Vec3 r_teme = pef_to_teme(rot, st.pef_km + enu_to_pef(st, c.enu));
    const AzEl ae = az_el(st, rot, r_teme);
    if (c.el < 90) {
      EXPECT_NEAR(ae.az_deg, c.az, 1e-9);  // undefined at the zenith
    }
    EXPECT_NEAR(ae.el_geometric_deg, c.el, 1e-9);
    EXPECT_NEAR(ae.range_km, norm(c.enu), 1e-9);
    const Vec3 u = enu_unit_from_az_el(c.az, c.el);
    EXPECT_LT(norm(u - (1.0 / norm(c.enu)) * c.enu), 1e-12);
  }
  for (double az = 0; az < 360; az += 7.5) {
    for (double el = -89; el <= 89; el += 11) {
      double a2 = 0, e2 = 0;
      az_el_of_enu(enu_unit_from_az_el(az, el), &a2, &e2);
      EXPECT_NEAR(a2, az, 1e-11);
      EXPECT_NEAR(e2, el, 1e-11);
    }
  }
  const Vec3 sez = sez_from_enu({1, 2, 3});
  EXPECT_EQ(sez.x, -2);
  EXPECT_EQ(sez.y, 1);
  EXPECT_EQ(sez.z, 3);
  const Vec3 enu = enu_from_sez(sez);
  EXPECT_EQ(enu.x, 1);
  EXPECT_EQ(enu.y, 2);
}

TEST(frames, FastAtan2MatchesTheLibrary) {
  // Deterministic pseudo-random arguments over all quadrants and magnitudes.
  std::uint64_t state = 0x9E3779B97F4A7C15ull;
  auto next = [&]() {
    state ^= state << 13;
    state ^= state >> 7;
    state ^= state << 17;
    return static_cast<double>(state >> 11) / 9007199254740992.0;  // [0, 1)
  };
  double worst = 0;
  for (int i = 0; i < 2'000'000; ++i) {
    const double y = (next() - 0.5) * std::pow(10.0, 8.0 * next() - 4.0);
    const double x = (next() - 0.5) * std::pow(10.0, 8.0 * next() - 4.0);
    worst = std::fmax(worst, std::fabs(detail::atan2_fast(y, x) - std::atan2(y, x)));
  }
  std::printf("  atan2_fast vs std::atan2: max %.3g rad\n", worst);
  EXPECT_LT(worst, 1e-15);
  // Special values follow std::atan2.
  for (double y : {0.0, -0.0, 1.0, -1.0, HUGE_VAL, -HUGE_VAL}) {
    for (double x : {0.0, -0.0, 1.0, -1.0, HUGE_VAL, -HUGE_VAL}) {
      EXPECT_EQ(detail::atan2_fast(y, x), std::atan2(y, x)) << y << " " << x;
    }
  }
  EXPECT_TRUE(std::isnan(detail::atan2_fast(std::nan(""), 1.0)));
  EXPECT_TRUE(std::isnan(detail::atan2_fast(1.0, std::nan(""))));
  EXPECT_EQ(detail::atan2_fast(1.0, 1.0), std::atan2(1.0, 1.0));
  EXPECT_EQ(detail::atan2_fast(-3.0, -3.0), std::atan2(-3.0, -3.0));
}

TEST(frames, RangeRateIsTheDerivativeOfRange) {
  // Finite differences of the range of a uniformly moving TEME point, seen from a rotating
  // station: the analytic rate must match.
  const StationFrame st = station(40.4314, -4.2481, 830.0, {0.1, 0.2});
  const Instant t = Instant::from_unix_s(1'760'000'000);
  const SiderealClock clock = sidereal_clock(t, 0.05);
  const StateVector s{{5200.0, -1800.0, 4100.0}, {2.1, 6.5, -2.8}};
  const LookAngles look = look_angles(st, earth_rotation(clock, t), s);
  const double h = 0.01;
  auto range_at = [&](double dt) {
    const Vec3 r = s.r_km + dt * s.v_km_s;
    return az_el(st, earth_rotation_offset(clock, dt), r).range_km;
  };
  const double fd = (range_at(h) - range_at(-h)) / (2 * h);
  EXPECT_NEAR(look.range_rate_km_s, fd, 1e-8);
  EXPECT_NEAR(norm(look.enu_km), look.range_km, 1e-9);
}

TEST(frames, SkyDirectionIsTheLookAnglesAndTheApparentDirection) {
  // The one station->satellite direction: bit-equal to look_angles()/az_el() where they overlap,
  // its ENU rate the derivative of its ENU vector, and with refraction the same azimuth with
  // the elevation lifted by apparent_from_geometric_deg().
  const StationFrame st = station(-34.587353, -58.520116, 25.0, {0.1, 0.2});
  const Instant t = Instant::from_unix_s(1'661'197'507);
  const SiderealClock clock = sidereal_clock(t, -0.0214);
  const EarthRotation rot = earth_rotation(clock, t);
  // About 30 deg up, north-east of the station.
  const Vec3 r_pef = st.pef_km + 500.0 * st.east + 700.0 * st.north + 500.0 * st.up;
  const StateVector s{pef_to_teme(rot, r_pef), {6.1, -2.9, 0.9}};
  const SkyDirection d = sky_direction(st, rot, s);
  const LookAngles look = look_angles(st, rot, s);
  const AzEl fast = az_el(st, rot, s.r_km);
  EXPECT_EQ(d.el_geometric_deg, look.el_geometric_deg);
  EXPECT_EQ(d.el_geometric_deg, fast.el_geometric_deg);
  EXPECT_EQ(d.range_km, look.range_km);
  EXPECT_EQ(d.range_km, fast.range_km);
  EXPECT_EQ(azimuth_deg(d.enu_km.x, d.enu_km.y), look.az_deg);
  EXPECT_EQ(d.el_deg, d.el_geometric_deg);  // no refraction
  EXPECT_NEAR(norm(d.unit), 1.0, 1e-15);
  EXPECT_NEAR(d.horizontal_km, std::hypot(d.enu_km.x, d.enu_km.y), 1e-9);
  const double h = 0.01;
  auto enu_at = [&](double dt) {
    return enu_km(st, earth_rotation_offset(clock, dt), s.r_km + dt * s.v_km_s);
  };
  const Vec3 fd = (1.0 / (2 * h)) * (enu_at(h) - enu_at(-h));
  EXPECT_NEAR(d.enu_rate_km_s.x, fd.x, 1e-7);
  EXPECT_NEAR(d.enu_rate_km_s.y, fd.y, 1e-7);
  EXPECT_NEAR(d.enu_rate_km_s.z, fd.z, 1e-7);

  const RefractionSettings refr = refraction_standard();
  const SkyDirection a = sky_direction(st, rot, s, refr);
  ASSERT_GT(a.el_geometric_deg, 0.0);
  EXPECT_EQ(a.el_geometric_deg, d.el_geometric_deg);
  EXPECT_EQ(a.el_deg, apparent_from_geometric_deg(d.el_geometric_deg, refr));
  EXPECT_GT(a.el_deg, d.el_deg);
  EXPECT_NEAR(norm(a.unit), 1.0, 1e-15);
  double az = 0, el = 0;
  az_el_of_enu(a.unit, &az, &el);
  EXPECT_NEAR(az, look.az_deg, 1e-12);
  EXPECT_NEAR(el, a.el_deg, 1e-12);
}

TEST(frames, UniformTrackEqualsPerSampleLookAngles) {
  const StationFrame st = station(-34.587353, -58.520116, 25.0, {0.05, 0.3});
  const Instant t0 = Instant::from_unix_ms(1'661'159'366'996);
  const SiderealClock clock = sidereal_clock(t0, -0.0214);
  const std::size_t n = 50'000;
  const std::int64_t step_us = 1000;
  std::vector<double> rx(n), ry(n), rz(n), az(n), el(n), range(n);
  for (std::size_t k = 0; k < n; ++k) {
    // A point on a 6778 km circle, 90 min period (not physical SGP4, only geometry).
    const double a = 2 * kPi * static_cast<double>(k) * 1e-3 / 5400.0;
    rx[k] = 6778.0 * std::cos(a);
    ry[k] = 6778.0 * std::sin(a) * 0.6;
    rz[k] = 6778.0 * std::sin(a) * 0.8;
  }
  az_el_uniform(st, clock, step_us, n, rx.data(), ry.data(), rz.data(), az.data(), el.data(),
                range.data());
  double worst_deg = 0, worst_km = 0;
  for (std::size_t k = 0; k < n; k += 7) {
    const Instant t = t0 + static_cast<std::int64_t>(k) * step_us;
    const AzEl ae = az_el(st, earth_rotation_at(t, -0.0214), {rx[k], ry[k], rz[k]});
    worst_deg = std::fmax(worst_deg, std::fabs(wrap180(ae.az_deg - az[k])) *
                                         std::cos(ae.el_geometric_deg * kDegToRad));
    worst_deg = std::fmax(worst_deg, std::fabs(ae.el_geometric_deg - el[k]));
    worst_km = std::fmax(worst_km, std::fabs(ae.range_km - range[k]));
  }
  std::printf("  uniform track vs per-sample: %.3g arcsec, %.3g mm\n", worst_deg * 3600,
              worst_km * 1e6);
  EXPECT_LT(worst_deg * 3600.0, 1e-6);
  EXPECT_LT(worst_km * 1e6, 1e-3);
  // range_km may be null.
  az_el_uniform(st, clock, step_us, 10, rx.data(), ry.data(), rz.data(), az.data(), el.data(),
                nullptr);
}

// ---- Point-ahead -------------------------------------------------------------------------------

TEST(frames, PointAheadForLeoIsAFewArcsec) {
  // The ISS state of the first visible sample of the Skyfield vectors.
  const Csv csv = read_csv("topocentric.csv");
  const std::size_t c_lat = csv.col("lat_deg"), c_lon = csv.col("lon_deg"),
                    c_h = csv.col("height_m"), c_t = csv.col("unix_us"), c_dut1 = csv.col("dut1_s"),
                    c_rx = csv.col("rx_km"), c_vx = csv.col("vx_km_s"), c_el = csv.col("el_deg"),
                    c_case = csv.col("case");
  int checked = 0;
  double min_corr = 1e9, max_corr = 0;
  for (const auto& row : csv.rows) {
    const int case_id = std::atoi(row[c_case].c_str());
    if (num(row, c_el) < 10.0) continue;
    const StationFrame st = station(num(row, c_lat), num(row, c_lon), num(row, c_h));
    const EarthRotation rot = earth_rotation_at(Instant{int64(row, c_t)}, num(row, c_dut1));
    const StateVector s{{num(row, c_rx), num(row, c_rx + 1), num(row, c_rx + 2)},
                        {num(row, c_vx), num(row, c_vx + 1), num(row, c_vx + 2)}};
    const auto pa = point_ahead(st, rot, s);
    ASSERT_TRUE(pa.has_value());
    EXPECT_LE(pa->iterations, 4);
    // Light time = range at arrival / c, exactly, and close to the instantaneous range / c.
    EXPECT_NEAR(pa->light_time_s, pa->range_at_arrival_km / kSpeedOfLightKmS, 1e-12);
    EXPECT_NEAR(pa->light_time_s * kSpeedOfLightKmS, pa->geometric.range_km, 1.0);
    EXPECT_LE(pa->aberration_arcsec, 0.33);
    // The correction is about the transverse relative velocity over c.
    if (case_id == 0 || case_id == 12 || case_id == 8 || case_id == 3) {  // LEO element sets
      min_corr = std::fmin(min_corr, pa->correction_arcsec);
      max_corr = std::fmax(max_corr, pa->correction_arcsec);
      EXPECT_GT(pa->correction_arcsec, 1.0);
      EXPECT_LT(pa->correction_arcsec, 12.0);
    }
    // Independent check of the aim: the future position minus the station at emission,
    // with the light time found by bisection.
    const Vec3 s_teme = pef_to_teme(rot, st.pef_km);
    auto future = [&](double dt) {
      const double rn = norm(s.r_km);
      const Vec3 a = (-398600.4418 / (rn * rn * rn)) * s.r_km;
      return s.r_km + dt * s.v_km_s + (0.5 * dt * dt) * a;
    };
    double lo = 0, hi = 1.0;
    for (int i = 0; i < 200; ++i) {
      const double mid = 0.5 * (lo + hi);
      (norm(future(mid) - s_teme) > kSpeedOfLightKmS * mid ? lo : hi) = mid;
    }
    EXPECT_NEAR(pa->light_time_s, lo, 1e-12);
    ++checked;
  }
  std::printf("  point-ahead, LEO element sets above 10 deg: %.2f .. %.2f arcsec\n", min_corr,
              max_corr);
  EXPECT_GT(checked, 50);
}

TEST(frames, PointAheadWithAFunctor) {
  const StationFrame st = station(-34.587353, -58.520116, 25.0);
  const EarthRotation rot = earth_rotation_at(Instant::from_unix_s(1'661'159'366), 0.0);
  // A satellite 800 km above the station moving east at 7.45 km/s.
  const Vec3 up_pef = st.pef_km + 800.0 * st.up;
  const Vec3 east_v = pef_to_teme(rot, 7.45 * st.east);
  const Vec3 r0 = pef_to_teme(rot, up_pef);
  int calls = 0;
  const auto pa = point_ahead(st, rot, [&](double dt_s) -> Result<Vec3, PointAheadError> {
    ++calls;
    return r0 + dt_s * east_v;
  });
  ASSERT_TRUE(pa.has_value());
  EXPECT_NEAR(pa->geometric.el_geometric_deg, 90.0, 1e-9);
  EXPECT_NEAR(pa->light_time_s, 800.0 / kSpeedOfLightKmS, 1e-8);
  // Light-time lead: v tau / 800 km = 7.45 / c rad = 5.1 arcsec towards the east, less the
  // station's own velocity aberration (~0.4 km/s east at -34.6 deg): net ~ (7.45 - 0.38) / c.
  EXPECT_GT(pa->correction_arcsec, 4.0);
  EXPECT_LT(pa->correction_arcsec, 5.5);
  EXPECT_GT(pa->enu_unit.x, 0.0);  // leads towards the east
  EXPECT_EQ(calls, 1 + pa->iterations);
  // A failing propagator is an error value.
  const auto bad = point_ahead(st, rot, [](double) -> Result<Vec3, PointAheadError> {
    return fail(PointAheadError::kPropagation);
  });
  ASSERT_FALSE(bad.has_value());
  EXPECT_EQ(bad.error(), PointAheadError::kPropagation);
  const auto nan = point_ahead(st, rot, [](double) -> Result<Vec3, PointAheadError> {
    return Vec3{std::nan(""), 0, 0};
  });
  ASSERT_FALSE(nan.has_value());
  EXPECT_EQ(nan.error(), PointAheadError::kNoConvergence);
}

}  // namespace
