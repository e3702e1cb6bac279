// Refraction (Bennett 1982 / Saemundsson 1986 as given by Meeus, Astronomical Algorithms ch. 16)
// against published values, the Astronomical Almanac's own formulae and Skyfield 1.45.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "lazo/sky/refraction.hpp"

namespace {

using namespace lazo;

constexpr double kDeg = 3.14159265358979323846 / 180.0;

// The Astronomical Almanac's refraction formulae (section B, "Refraction"), in arcmin, for an
// apparent altitude a (deg), pressure P (hPa) and temperature T (C): below 15 deg a rational
// fit, above 15 deg 0.00452 P / ((273 + T) tan a) degrees. An independent published model.
double aa_low_arcmin(double a, double p = 1010.0, double t = 10.0) {
  return 60.0 * p * ((0.00002 * a + 0.0196) * a + 0.1594) /
         ((273.0 + t) * ((0.0845 * a + 0.505) * a + 1.0));
}
double aa_high_arcmin(double a, double p = 1010.0, double t = 10.0) {
  return 60.0 * 0.00452 * p / ((273.0 + t) * std::tan(a * kDeg));
}

TEST(refraction, PublishedValues) {
  // Meeus ch. 16: at the horizon Bennett's formula gives R = 34.5' (h0 = 0: cot(1.6614 deg)
  // = 34.48'), about the Sun's diameter.
  EXPECT_NEAR(bennett_arcmin(0.0), 34.5, 0.05);
  // ~5.3' (0.09 deg) at 10 deg (what-users-ask item 10; AA: 5.28'; Bennett: 5.39').
  EXPECT_NEAR(bennett_arcmin(10.0), 5.3, 0.1);
  EXPECT_NEAR(refraction_from_apparent_deg(10.0, refraction_standard()), 0.09, 0.002);
  EXPECT_NEAR(refraction_from_geometric_deg(10.0, refraction_standard()), 0.09, 0.002);
  // ~1' at 45 deg, ~0.5' at 60 deg (the 1/tan law 58.3" tan z near the zenith).
  EXPECT_NEAR(bennett_arcmin(45.0), 1.0, 0.02);
  EXPECT_NEAR(bennett_arcmin(60.0), 0.575, 0.01);
  // Zenith: zero (the raw formulas give -0.08" / -0.12"; lazo clamps to 0).
  EXPECT_EQ(bennett_arcmin(90.0), 0.0);
  EXPECT_EQ(saemundsson_arcmin(90.0), 0.0);
  EXPECT_LT(saemundsson_arcmin(89.9), 0.01);
  // Saemundsson's own statement of consistency: the refraction of a body whose apparent
  // position is on the horizon is the same either way.
  const double h_true = -bennett_arcmin(0.0) / 60.0;
  EXPECT_NEAR(saemundsson_arcmin(h_true), bennett_arcmin(0.0), 0.1);
}

TEST(refraction, AgreesWithTheAstronomicalAlmanacFormulae) {
  double worst_low = 0, worst_high = 0;
  for (double a = 0.0; a <= 15.0; a += 0.25) {
    worst_low = std::fmax(worst_low, std::fabs(bennett_arcmin(a) - aa_low_arcmin(a)));
  }
  for (double a = 15.0; a <= 89.0; a += 0.5) {
    worst_high = std::fmax(worst_high, std::fabs(bennett_arcmin(a) - aa_high_arcmin(a)));
  }
  std::printf("  Bennett vs AA: <15 deg max %.3f', >=15 deg max %.3f'\n", worst_low, worst_high);
  EXPECT_LT(worst_low, 0.36);  // largest at the horizon (34.48' vs 34.13')
  EXPECT_LT(worst_high, 0.05);
}

struct Row {
  double alt_deg, refraction_arcmin, apparent_deg;
};
std::vector<Row> skyfield_rows() {
  std::ifstream in(std::string(LAZO_SOURCE_DIR) + "/tests/data/geometry/refraction.csv");
  EXPECT_TRUE(in.good());
  std::vector<Row> rows;
  std::string line;
  bool header = true;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (header) {
      header = false;
      continue;
    }
    std::stringstream ss(line);
    std::string a, b, c;
    std::getline(ss, a, ',');
    std::getline(ss, b, ',');
    std::getline(ss, c, ',');
    rows.push_back({std::strtod(a.c_str(), nullptr), std::strtod(b.c_str(), nullptr),
                    std::strtod(c.c_str(), nullptr)});
  }
  return rows;
}

TEST(refraction, AgreesWithSkyfield) {
  const auto rows = skyfield_rows();
  ASSERT_GE(rows.size(), 15u);
  double worst_rel = 0, worst_app = 0;
  for (const Row& r : rows) {
    // Skyfield's Bennett has 0.016667 for 1/60 and 0.28 P / (273 + T) for the scale: 0.07 %
    // below the exact form at 1010 hPa / 10 C.
    const double mine = bennett_arcmin(r.alt_deg);
    worst_rel = std::fmax(worst_rel, std::fabs(mine - r.refraction_arcmin) / mine);
    if (r.alt_deg >= 0.0) {
      // Skyfield inverts Bennett by iteration; lazo uses Saemundsson: consistent to 0.1'.
      const double app = apparent_from_geometric_deg(r.alt_deg, refraction_standard());
      worst_app = std::fmax(worst_app, std::fabs(app - r.apparent_deg) * 60.0);
    }
  }
  std::printf("  vs Skyfield: Bennett max rel %.2e, apparent elevation max %.3f'\n", worst_rel,
              worst_app);
  EXPECT_LT(worst_rel, 1e-3);
  EXPECT_LT(worst_app, 0.1);
}

TEST(refraction, ConversionsAreInverseToATenthOfAnArcminute) {
  double worst = 0;
  for (double h = 0.0; h <= 90.0; h += 0.01) {
    const double app = apparent_from_geometric_deg(h, refraction_standard());
    const double back = geometric_from_apparent_deg(app, refraction_standard());
    worst = std::fmax(worst, std::fabs(back - h) * 60.0);
    EXPECT_GE(app, h);
  }
  std::printf("  geometric -> apparent -> geometric, 0..90 deg: max %.3f'\n", worst);
  EXPECT_LT(worst, 0.07);
}

TEST(refraction, SettingsScaleAndValidation) {
  const RefractionSettings none = refraction_none();
  for (double h : {-10.0, -1.0, 0.0, 10.0, 89.0}) {
    EXPECT_EQ(apparent_from_geometric_deg(h, none), h);
    EXPECT_EQ(geometric_from_apparent_deg(h, none), h);
  }
  const auto same = refraction_custom(1010.0, 10.0);
  ASSERT_TRUE(same.has_value());
  EXPECT_DOUBLE_EQ(refraction_scale(*same), 1.0);
  EXPECT_DOUBLE_EQ(refraction_from_geometric_deg(5.0, *same),
                   refraction_from_geometric_deg(5.0, refraction_standard()));
  const auto half = refraction_custom(505.0, 10.0);
  ASSERT_TRUE(half.has_value());
  EXPECT_NEAR(refraction_from_apparent_deg(3.0, *half),
              0.5 * refraction_from_apparent_deg(3.0, refraction_standard()), 1e-15);
  const auto cold = refraction_custom(1010.0, -10.0);
  ASSERT_TRUE(cold.has_value());
  EXPECT_NEAR(refraction_scale(*cold), 283.0 / 263.0, 1e-15);
  const auto vacuum = refraction_custom(0.0, 10.0);
  ASSERT_TRUE(vacuum.has_value());
  EXPECT_EQ(refraction_from_geometric_deg(1.0, *vacuum), 0.0);

  EXPECT_EQ(refraction_custom(std::nan(""), 10.0).error(), RefractionError::kNonFinite);
  EXPECT_EQ(refraction_custom(1010.0, HUGE_VAL).error(), RefractionError::kNonFinite);
  EXPECT_EQ(refraction_custom(-1.0, 10.0).error(), RefractionError::kPressureRange);
  EXPECT_EQ(refraction_custom(1300.0, 10.0).error(), RefractionError::kPressureRange);
  EXPECT_EQ(refraction_custom(1010.0, -100.0).error(), RefractionError::kTemperatureRange);
  EXPECT_EQ(refraction_custom(1010.0, 70.0).error(), RefractionError::kTemperatureRange);
  EXPECT_STRNE(to_string(RefractionError::kPressureRange), "");
  // Skyfield/NOVAS pressure-height convention.
  EXPECT_DOUBLE_EQ(standard_pressure_hpa_at_height(0.0), 1010.0);
  EXPECT_NEAR(standard_pressure_hpa_at_height(2800.0), 1010.0 * std::exp(-2800.0 / 9100.0), 1e-12);
}

TEST(refraction, BelowTheHorizonIsClampedAndFinite) {
  const RefractionSettings std_atm = refraction_standard();
  // Held at the -1 deg value below -1 deg: finite, continuous, no pole at -5.11 / -4.4 deg.
  EXPECT_DOUBLE_EQ(saemundsson_arcmin(-5.11), saemundsson_arcmin(-1.0));
  EXPECT_DOUBLE_EQ(bennett_arcmin(-4.4), bennett_arcmin(-1.0));
  EXPECT_NEAR(saemundsson_arcmin(-1.0), 38.8, 0.1);
  EXPECT_NEAR(bennett_arcmin(-1.0), 49.8, 0.1);
  double prev = 1e9;
  for (double h = -90.0; h <= 90.0; h += 0.05) {
    const double r1 = refraction_from_geometric_deg(h, std_atm);
    const double r2 = refraction_from_apparent_deg(h, std_atm);
    ASSERT_TRUE(std::isfinite(r1) && std::isfinite(r2)) << h;
    EXPECT_GE(r1, 0.0);
    EXPECT_GE(r2, 0.0);
    EXPECT_LE(r1, prev + 1e-15) << "not monotone at " << h;
    prev = r1;
  }
  // The Sun's centre at geometric -0.833 + ... : apparent sunrise happens at geometric
  // elevation ~ -0.57 deg (refraction at the horizon).
  EXPECT_NEAR(apparent_from_geometric_deg(-0.5746, std_atm), 0.0, 0.01);
  EXPECT_TRUE(std::isnan(apparent_from_geometric_deg(std::nan(""), std_atm)));
  EXPECT_TRUE(std::isnan(geometric_from_apparent_deg(std::nan(""), refraction_none())));
}

// The targets' model (tan_z_refraction): refco's constants at 1010 hPa / 10 C are A = 58.07",
// B = -0.065" (Green's dry air at 0.55 um); R = A tan z + B tan^3 z from the observed z, so at a
// geometric 45 deg ~A - a little; scaled by P/T; none is 0; held below cos z = 0.05; NaN stays.
TEST(Refraction, TanZModelConstantsAndShape) {
  const TanZRefraction k = tan_z_refraction(refraction_standard());
  EXPECT_NEAR(k.a_rad * 206264.806, 58.07, 0.01);
  EXPECT_NEAR(k.b_rad * 206264.806, -0.065, 0.001);
  const double r45 = tan_z_refraction_from_geometric_deg(45.0, k) * 3600;
  EXPECT_NEAR(r45, 57.9, 0.1);
  // Against Saemundsson: 2.9-4.8 % less above 10 deg.
  for (double el : {10.0, 15.0, 30.0, 45.0, 60.0}) {
    const double ratio = tan_z_refraction_from_geometric_deg(el, k) /
                         refraction_from_geometric_deg(el, refraction_standard());
    EXPECT_GT(ratio, 0.95) << el;
    EXPECT_LT(ratio, 0.972) << el;
  }
  const TanZRefraction low = tan_z_refraction(*refraction_custom(505.0, 10.0));
  EXPECT_NEAR(low.a_rad / k.a_rad, 0.5, 1e-3);
  EXPECT_EQ(tan_z_refraction(refraction_none()).a_rad, 0.0);
  EXPECT_EQ(tan_z_refraction_from_geometric_deg(30.0, tan_z_refraction(refraction_none())), 0.0);
  // Below cos z = 0.05 (2.87 deg) the zenith distance's cosine is held: finite, near the value
  // there (only sin z still moves).
  const double r_hold = tan_z_refraction_from_geometric_deg(std::asin(0.05) * 57.29577951, k);
  for (double el : {-10.0, -3.0, 0.0, 2.0})
    EXPECT_NEAR(tan_z_refraction_from_geometric_deg(el, k), r_hold, 0.005) << el;
  EXPECT_NEAR(tan_z_refraction_from_geometric_deg(90.0, k), 0.0, 1e-7);
  EXPECT_TRUE(std::isnan(tan_z_refraction_from_geometric_deg(std::nan(""), k)));
}

}  // namespace
