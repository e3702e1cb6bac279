// The Sun (Meeus ch. 25 low-accuracy series) against Meeus's worked examples and ERFA, and the
// Earth-shadow models against geometry and a brute-force integration over the solar disk.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/vector_csv.hpp"
#include "lazo/sky/frames.hpp"
#include "lazo/sky/sun.hpp"

namespace {

using namespace lazo;

using namespace lazo::test;
Csv read_csv(const std::string& name) { return read_vector_csv("geometry", name); }

// ---- The Sun -------------------------------------------------------------------------------

TEST(sun, MeeusExample25a) {
  // Meeus, Astronomical Algorithms (2nd ed.), Example 25.a: 1992 October 13.0 TD
  // (JDE 2448908.5), low accuracy: apparent lambda = 199.90895 deg (199d54'32"),
  // R = 0.99766 au, alpha = 198.38083 deg (13h13m31.4s), delta = -7.78507 deg (-7d47'06").
  const SunPosition s = sun_position(JulianDate{2448908.5, 0.0});
  EXPECT_NEAR(s.apparent_longitude_deg, 199.90895, 2e-5);
  EXPECT_NEAR(s.distance_au, 0.99766, 1e-5);
  EXPECT_NEAR(s.ra_tod_deg, 198.38083, 2e-5);
  EXPECT_NEAR(s.dec_deg, -7.78507, 2e-5);
  // Example 25.b, the same instant with the full VSOP87 theory, FK5, nutation and aberration
  // (the accurate value): alpha = 13h13m30.749s, delta = -7d47'01.74", R = 0.99760775 au.
  // The low-accuracy series is within 0.01 deg of it.
  const double alpha_b = (13.0 + 13.0 / 60.0 + 30.749 / 3600.0) * 15.0;
  const double delta_b = -(7.0 + 47.0 / 60.0 + 1.74 / 3600.0);
  EXPECT_NEAR(s.ra_tod_deg, alpha_b, 0.01);
  EXPECT_NEAR(s.dec_deg, delta_b, 0.01);
  EXPECT_NEAR(s.distance_au, 0.99760775, 1e-4);
  EXPECT_NEAR(norm(s.teme_unit), 1.0, 1e-15);
  EXPECT_NEAR(norm(sun_teme_km(s)), s.distance_au * kAstronomicalUnitKm, 1e-6);
  // TEME differs from true-of-date only by the equation of the equinoxes (~1 s of time).
  const double ra_teme = std::atan2(s.teme_unit.y, s.teme_unit.x) * kRadToDeg + 360.0;
  EXPECT_LT(std::fabs(wrap180(ra_teme - s.ra_tod_deg)), 0.0055);
  EXPECT_NEAR(std::asin(s.teme_unit.z) * kRadToDeg, s.dec_deg, 1e-12);
}

TEST(sun, DirectionMatchesErfa1950To2050) {
  const Csv csv = read_csv("sun.csv");
  ASSERT_GE(csv.rows.size(), 300u);
  const std::size_t c_t = csv.col("unix_us"), c_u = csv.col("ux"), c_d = csv.col("distance_au");
  double worst_deg = 0, worst_au = 0, sum = 0;
  for (const auto& row : csv.rows) {
    const Instant t{std::strtoll(row[c_t].c_str(), nullptr, 10)};
    const SunPosition s = sun_position_at(t);
    const Vec3 ref{num(row, c_u), num(row, c_u + 1), num(row, c_u + 2)};
    const double err = angle_between_rad(s.teme_unit, ref) * kRadToDeg;
    worst_deg = std::fmax(worst_deg, err);
    sum += err;
    worst_au = std::fmax(worst_au, std::fabs(s.distance_au - num(row, c_d)));
  }
  std::printf(
      "  Sun direction vs ERFA (TEME), %zu instants 1950-2050: max %.4f deg, mean %.4f deg;"
      " distance max %.2e au\n",
      csv.rows.size(), worst_deg, sum / static_cast<double>(csv.rows.size()), worst_au);
  EXPECT_LE(worst_deg, 0.01);
  EXPECT_LE(worst_au, 1e-4);
}

TEST(sun, ElevationAtStationsMatchesErfaPlusSkyfield) {
  const Csv csv = read_csv("sun_topocentric.csv");
  ASSERT_GE(csv.rows.size(), 600u);
  const std::size_t c_t = csv.col("unix_us"), c_lat = csv.col("lat_deg"),
                    c_lon = csv.col("lon_deg"), c_h = csv.col("height_m"), c_az = csv.col("az_deg"),
                    c_el = csv.col("el_deg");
  double worst_el = 0, worst_az = 0;
  for (const auto& row : csv.rows) {
    const Instant t{std::strtoll(row[c_t].c_str(), nullptr, 10)};
    const auto st = make_station_frame({num(row, c_lat), num(row, c_lon), num(row, c_h)});
    ASSERT_TRUE(st.has_value());
    const AzEl ae = sun_az_el(*st, earth_rotation_at(t, 0.0), sun_position_at(t));
    const double el_ref = num(row, c_el);
    worst_el = std::fmax(worst_el, std::fabs(ae.el_geometric_deg - el_ref));
    worst_az = std::fmax(worst_az, std::fabs(wrap180(ae.az_deg - num(row, c_az))) *
                                       std::cos(el_ref * kDegToRad));
  }
  std::printf(
      "  Sun at 6 stations, %zu samples 1972-2050: max |d el| %.4f deg, max |d az|cos(el) "
      "%.4f deg\n",
      csv.rows.size(), worst_el, worst_az);
  EXPECT_LE(worst_el, 0.01);
  EXPECT_LE(worst_az, 0.01);
}

// ---- Shadow ------------------------------------------------------------------------------

// Visible fraction of the solar disk by brute force: a grid of directions over the disk, each
// ray from the satellite tested against the Earth sphere exactly.
double brute_force_fraction(Vec3 r_sat, Vec3 r_sun) {
  const Vec3 d = r_sun - r_sat;
  const double dist = norm(d);
  const Vec3 w = (1.0 / dist) * d;
  const double a = std::asin(kSunRadiusKm / dist);
  // An orthonormal basis (p, q) perpendicular to w.
  const Vec3 seed = std::fabs(w.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
  Vec3 p = cross(w, seed);
  p = (1.0 / norm(p)) * p;
  const Vec3 q = cross(w, p);
  const int n = 200;
  int inside = 0, visible = 0;
  const double rr = dot(r_sat, r_sat) - kEarthShadowRadiusKm * kEarthShadowRadiusKm;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const double u = (2.0 * (i + 0.5) / n - 1.0), v = (2.0 * (j + 0.5) / n - 1.0);
      if (u * u + v * v > 1.0) continue;
      ++inside;
      // A direction at angular offset (u, v) * a from the centre (gnomonic, tan a ~ a).
      Vec3 dir = w + std::tan(a) * (u * p + v * q);
      dir = (1.0 / norm(dir)) * dir;
      const double b = dot(r_sat, dir);
      const bool hits = b < 0.0 && b * b - rr > 0.0;
      visible += hits ? 0 : 1;
    }
  }
  return static_cast<double>(visible) / static_cast<double>(inside);
}

TEST(sun_shadow, CylindricalModel) {
  const Vec3 sun{1, 0, 0};
  EXPECT_EQ(shadow_cylindrical({-7000, 0, 0}, sun), Illumination::kUmbra);
  EXPECT_EQ(shadow_cylindrical({-7000, 6000, 0}, sun), Illumination::kUmbra);
  EXPECT_EQ(shadow_cylindrical({-7000, 6400, 0}, sun), Illumination::kSunlit);
  EXPECT_EQ(shadow_cylindrical({7000, 0, 0}, sun), Illumination::kSunlit);
  EXPECT_EQ(shadow_cylindrical({0, 0, 7000}, sun), Illumination::kSunlit);
  EXPECT_EQ(shadow_cylindrical({-42164, 0, 0}, Vec3{2, 0, 0}), Illumination::kUmbra);
  EXPECT_STREQ(to_string(Illumination::kPenumbra), "penumbra");
}

TEST(sun_shadow, ConicalModelAgainstGeometry) {
  const Vec3 sun = kAstronomicalUnitKm * Vec3{1, 0, 0};
  const Shadow deep = shadow_conical({-7000, 0, 0}, sun);
  EXPECT_EQ(deep.state, Illumination::kUmbra);
  EXPECT_EQ(deep.sunlit_fraction, 0.0);
  const Shadow day = shadow_conical({7000, 0, 0}, sun);
  EXPECT_EQ(day.state, Illumination::kSunlit);
  EXPECT_EQ(day.sunlit_fraction, 1.0);
  EXPECT_EQ(shadow_conical({0, 0, 0}, sun).state, Illumination::kUmbra);  // inside the Earth
  // Beyond the umbra's apex (~1.38e6 km) on the axis: annular, the Earth's disk inside the Sun's.
  const Shadow annular = shadow_conical({-1.6e6, 0, 0}, sun);
  EXPECT_EQ(annular.state, Illumination::kPenumbra);
  const double a = std::asin(kSunRadiusKm / (kAstronomicalUnitKm + 1.6e6));
  const double b = std::asin(kEarthShadowRadiusKm / 1.6e6);
  EXPECT_NEAR(annular.sunlit_fraction, 1.0 - b * b / (a * a), 1e-12);
  // Before the apex the umbra narrows: at 1.2e6 km its radius is ~ 6378 (1 - 1.2/1.38) ~ 830 km.
  EXPECT_EQ(shadow_conical({-1.2e6, 500, 0}, sun).state, Illumination::kUmbra);
  EXPECT_EQ(shadow_conical({-1.2e6, 1200, 0}, sun).state, Illumination::kPenumbra);
}

TEST(sun_shadow, ConicalFractionMatchesBruteForceAcrossThePenumbra) {
  // Walk a LEO (7000 km) and a GEO radius across the shadow edge, perpendicular to the axis.
  const Vec3 sun = kAstronomicalUnitKm * Vec3{0.6, 0.8, 0.0};
  const Vec3 axis{-0.6, -0.8, 0.0};
  const Vec3 side{-0.8, 0.6, 0.0};
  double worst = 0;
  int penumbra = 0;
  for (double radius : {7000.0, 26560.0, 42164.0}) {
    for (double off = 6000.0; off <= 7000.0; off += 8.0) {
      const double along = std::sqrt(radius * radius - off * off);
      const Vec3 r = along * axis + off * side;
      const Shadow s = shadow_conical(r, sun);
      const double bf = brute_force_fraction(r, sun);
      if (s.state == Illumination::kPenumbra) ++penumbra;
      if (s.state == Illumination::kUmbra) {
        EXPECT_LT(bf, 0.01) << radius << " " << off;
      }
      if (s.state == Illumination::kSunlit) {
        EXPECT_GT(bf, 0.99) << radius << " " << off;
      }
      worst = std::fmax(worst, std::fabs(s.sunlit_fraction - bf));
    }
  }
  std::printf(
      "  conical sunlit fraction vs brute-force disk integration: max %.4f (%d penumbra "
      "samples)\n",
      worst, penumbra);
  EXPECT_GT(penumbra, 10);
  EXPECT_LT(worst, 0.01);
}

TEST(sun_shadow, CylinderLiesBetweenUmbraAndPenumbraForLeo) {
  // For a LEO the cylinder's edge falls inside the penumbra: umbra => cylinder shadow, and
  // cylinder shadow => not fully sunlit (conical), except within the thin penumbra band.
  const SunPosition sp = sun_position_at(Instant::from_unix_s(1'750'000'000));
  const Vec3 sun = sun_teme_km(sp);
  int umbra = 0, pen = 0, lit = 0;
  for (int i = 0; i < 20000; ++i) {
    const double th = 2 * kPi * i / 20000.0;
    const double inc = 0.3 + 0.2 * std::sin(7.0 * th);
    const Vec3 r{6878.0 * std::cos(th), 6878.0 * std::sin(th) * std::cos(inc),
                 6878.0 * std::sin(th) * std::sin(inc)};
    const Shadow c = shadow_conical(r, sun);
    const Illumination cyl = shadow_cylindrical(r, sp.teme_unit);
    if (c.state == Illumination::kUmbra) {
      ++umbra;
      EXPECT_EQ(cyl, Illumination::kUmbra);
    } else if (c.state == Illumination::kSunlit) {
      ++lit;
      EXPECT_EQ(cyl, Illumination::kSunlit);
    } else {
      ++pen;
    }
  }
  EXPECT_GT(umbra, 1000);
  EXPECT_GT(lit, 1000);
  EXPECT_GT(pen, 10);
}

TEST(sun_shadow, LeoPenumbraLastsSeconds) {
  // A 500 km circular orbit through the Sun-Earth axis (beta = 0): eclipse ~35 min, each
  // penumbra transit ~ (0.53 deg / 360) * period / sin(angle to the limb) ~ 8-9 s.
  const Vec3 sun = kAstronomicalUnitKm * Vec3{1, 0, 0};
  const double r = 6878.137, period_s = 2 * kPi * std::sqrt(r * r * r / 398600.4418);
  double pen_s = 0, umbra_s = 0;
  const double dt = 0.05;
  for (double t = 0; t < period_s; t += dt) {
    const double th = 2 * kPi * t / period_s;
    const Shadow s = shadow_conical({r * std::cos(th), r * std::sin(th), 0}, sun);
    if (s.state == Illumination::kPenumbra) pen_s += dt;
    if (s.state == Illumination::kUmbra) umbra_s += dt;
  }
  std::printf("  500 km, beta 0: umbra %.1f min, penumbra %.1f s per transit\n", umbra_s / 60,
              pen_s / 2);
  EXPECT_NEAR(umbra_s / 60.0, 35.0, 2.0);
  EXPECT_GT(pen_s / 2, 5.0);
  EXPECT_LT(pen_s / 2, 12.0);
}

}  // namespace
