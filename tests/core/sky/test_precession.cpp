// TEME <-> J2000 (precession.hpp): IAU 1976 precession and IAU 1980 nutation against ERFA
// (python3-erfa, run through scripts/teme_j2000_oracle.py) and against Skyfield's TEME -> GCRS.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "lazo/sky/precession.hpp"

using namespace lazo;

namespace {

Instant at(const char* iso) {
  const std::string s = iso;
  return *parse_iso8601(s.data(), s.size());
}

double max_abs_diff(const Mat3& a, const double* b) {
  double m = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m = std::fmax(m, std::fabs(a.m[i][j] - b[3 * i + j]));
  return m;
}

}  // namespace

TEST(precession, MatrixIsOrthonormal) {
  const Mat3 m = teme_to_j2000_matrix(at("2025-02-26T12:00:00Z"));
  const Mat3 p = mat_mul(m, mat_transpose(m));
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(p.m[i][j], i == j ? 1.0 : 0.0, 1e-15);
  const Vec3 r{-282.8, -4705.6, 5063.8};
  const Vec3 back = j2000_to_teme(m, teme_to_j2000(m, r));
  EXPECT_LT(norm(back - r), 1e-11);
}

TEST(precession, KnownSizes) {
  // Precession in 25 years: ~50.3"/yr in longitude -> the x axis moves ~0.35 deg.
  const double t = tt_centuries_j2000(at("2025-01-01T00:00:00Z"));
  EXPECT_NEAR(t, 0.25, 0.001);
  const Mat3 p = precession76(t);
  const double ang = std::acos(p.m[0][0]) * kRadToDeg;
  EXPECT_NEAR(ang, 0.35, 0.01);
  // Nutation in longitude is bounded by ~17.2" + 1.3" + ...; the obliquity at J2000 is 84381.448".
  const Nutation80 n0 = nutation80(0.0);
  EXPECT_NEAR(n0.eps_mean_rad / kArcsecToRad, 84381.448, 1e-9);
  for (double tc = -0.5; tc <= 0.5; tc += 0.01) {
    const Nutation80 n = nutation80(tc);
    EXPECT_LT(std::fabs(n.dpsi_rad / kArcsecToRad), 19.5);
    EXPECT_LT(std::fabs(n.deps_rad / kArcsecToRad), 10.5);
  }
}

TEST(precession, AgreesWithErfaAndSkyfield) {
  const std::string py = LAZO_PYTHON;
  if (py.empty()) GTEST_SKIP() << "no system python";
  if (std::system((py + " -c 'import erfa, skyfield' > /dev/null 2>&1").c_str()) != 0)
    GTEST_SKIP() << "python3-erfa / python3-skyfield not available";
  const char* epochs[] = {"1990-03-01T00:00:00Z",   "2000-01-01T12:00:00Z", "2006-06-30T18:30:00Z",
                          "2022-08-22T19:39:57Z",   "2023-01-29T11:24:42Z", "2025-02-26T12:00:00Z",
                          "2026-08-22T03:00:00.5Z", "2040-12-31T23:59:59Z"};
  std::ostringstream cmd_text;
  cmd_text << py << ' ' << LAZO_SOURCE_DIR << "/scripts/teme_j2000_oracle.py";
  for (const char* e : epochs) cmd_text << ' ' << at(e).utc_us;
  const std::string cmd = cmd_text.str();
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen((cmd + " 2>/dev/null").c_str(), "r"), pclose);
  ASSERT_TRUE(pipe);
  char line[4096];
  std::size_t k = 0;
  double worst_erfa = 0, worst_sky = 0;
  while (std::fgets(line, sizeof line, pipe.get()) != nullptr) {
    ASSERT_LT(k, std::size(epochs));
    std::istringstream in(line);
    std::vector<double> v(18);
    for (double& x : v) in >> x;
    ASSERT_TRUE(in) << line;
    const Mat3 m = teme_to_j2000_matrix(at(epochs[k]));
    const double de = max_abs_diff(m, v.data()), ds = max_abs_diff(m, v.data() + 9);
    std::printf("  %s: |M - ERFA| %.2e, |M - Skyfield GCRS| %.2e (%.2f m at 7000 km)\n", epochs[k],
                de, ds, ds * 7.0e6);
    worst_erfa = std::fmax(worst_erfa, de);
    worst_sky = std::fmax(worst_sky, ds);
    ++k;
  }
  ASSERT_EQ(k, std::size(epochs));
  EXPECT_LT(worst_erfa, 1e-12);  // the same models: rounding only
  EXPECT_LT(worst_sky, 1e-6);    // GCRS vs EME2000 (IAU 2006 / frame bias): < 7 m at LEO
}
