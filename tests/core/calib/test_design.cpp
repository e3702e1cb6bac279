// The design of a calibration (lazo/calib/design.hpp): its partials are the fit's (the standard
// errors it predicts are the ones fit_pointing_model reports), sightings at one elevation leave
// an az-el mount's azimuth index and collimation indistinguishable and the sighting that best
// mends the worst prediction is then the highest, and the greedy G-optimal choice over a grid
// of the sky covers the elevations and keeps every correlation of the seven basic terms below
// 1.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "lazo/calib/design.hpp"
#include "lazo/calib/fit.hpp"

namespace lazo {
namespace {

using T = PointingTerm;
constexpr double kLat = -34.6;

Vec3 dir_of(double az_deg, double el_deg) {
  const double a = az_deg * kDegToRad;
  const double e = el_deg * kDegToRad;
  return {std::cos(e) * std::sin(a), std::cos(e) * std::cos(a), std::sin(e)};
}

DesignRequest request(MountType type = MountType::kAzEl) {
  DesignRequest rq;
  rq.mount = reference_mount_config();
  rq.mount.type = type;
  rq.station_lat_deg = kLat;
  return rq;
}

TEST(PointingDesign, StandardErrorsAreTheFitsOwn) {
  for (const MountType type :
       {MountType::kAzEl, MountType::kEquatorial, MountType::kXyNorthSouth}) {
    DesignRequest rq = request(type);
    rq.sigma_deg = 0.02;
    PointingDesign d = *PointingDesign::create(rq);
    const MountModel ideal = *MountModel::create(rq.mount, kLat);
    std::vector<Sighting> s;
    for (int i = 0; i < 12; ++i) {
      const double az = std::fmod(23.0 + 137.508 * i, 360.0);
      const double el = 15.0 + 65.0 * std::fmod(0.5 + 0.618034 * i, 1.0);
      const Vec3 v = dir_of(az, el);
      if (ideal.singularity_distance_deg(v) < 12.0) continue;
      const AxisAngles a = ideal.inverse(v, 0);
      s.push_back(Sighting{v, {a.deg[0], a.deg[1]}, rq.sigma_deg});
      ASSERT_TRUE(d.add(v));
    }
    FitRequest f;
    f.mount = rq.mount;
    f.station_lat_deg = kLat;
    f.candidates = kBasicTerms;
    f.mode = FitMode::kAllCandidates;
    const auto r = fit_pointing_model(f, s.data(), s.size(), nullptr);
    ASSERT_TRUE(r.has_value()) << to_string(r.error().code);
    ASSERT_EQ(d.terms(), 7);
    for (int i = 0; i < kPointingTermCount; ++i) {
      const auto t = static_cast<T>(i);
      if ((kBasicTerms & term_bit(t)) == 0) continue;
      EXPECT_NEAR(d.std_error(t), r->std_error[i], 0.01 * r->std_error[i])
          << to_string(type) << " " << pointing_term_name(t, type);
    }
    EXPECT_EQ(d.std_error(T::kScale0), 0.0);  // not one of the design's terms
  }
}

// The rows of the sky a satellite tracker uses: every 15 deg of azimuth, elevations 0..85.
std::vector<PointingDesign::Row> sky_rows(const PointingDesign& d) {
  std::vector<PointingDesign::Row> rows;
  for (double el : {0.0, 10.0, 20.0, 30.0, 45.0, 60.0, 75.0, 85.0}) {
    for (double az = 0; az < 360; az += 15) {
      if (const auto r = d.partials(dir_of(az, el))) rows.push_back(*r);
    }
  }
  return rows;
}

PointingDesign::Row row_of(const PointingDesign& d, double az, double el) {
  const auto r = d.partials(dir_of(az, el));
  EXPECT_TRUE(r) << to_string(r.error());
  return r ? *r : PointingDesign::Row{};
}

TEST(PointingDesign, OneElevationLeavesIndexAndCollimationTogetherAndTheNextGoesHigh) {
  PointingDesign d = *PointingDesign::create(request());
  EXPECT_EQ(d.max_correlation(), 1.0);  // nothing sighted: nothing determined
  EXPECT_TRUE(std::isinf(d.std_error(T::kIndex0)));
  for (int i = 0; i < 10; ++i) ASSERT_TRUE(d.add(dir_of(36.0 * i + 5.0, 25.0)));
  EXPECT_EQ(d.sightings(), 10U);
  // CA shifts the across residual by a constant, IA by cos E: at one elevation the same.
  EXPECT_GT(d.max_correlation(), 0.9999);
  // The prediction is poor away from the sighted elevation, good on it.
  EXPECT_GT(d.prediction_sd_deg(row_of(d, 100, 80)), 10 * d.prediction_sd_deg(row_of(d, 100, 25)));
  // The next sighting that makes the worst prediction over the sky best is a high one.
  const std::vector<PointingDesign::Row> sky = sky_rows(d);
  const double before = d.max_prediction_sd_deg(sky.data(), sky.size());
  double best = INFINITY, best_el = 0;
  for (double el = 15; el <= 80; el += 5) {
    const PointingDesign::Row c = row_of(d, 100, el);
    const double after = d.max_prediction_sd_deg(sky.data(), sky.size(), &c);
    EXPECT_LE(after, before);
    if (after < best) {
      best = after;
      best_el = el;
    }
  }
  EXPECT_GE(best_el, 60.0);
  // The rank-2 update is the sighting added.
  PointingDesign e = d;
  ASSERT_TRUE(e.add(dir_of(100, best_el)));
  EXPECT_NEAR(e.max_prediction_sd_deg(sky.data(), sky.size()), best, 1e-9 * best);
  // IA, CA and NPAE act across as cos E, 1 and sin E: three elevations tell them apart.
  EXPECT_GT(e.max_correlation(), 0.9999);
  ASSERT_TRUE(e.add(dir_of(200, best_el < 75 ? 80.0 : 50.0)));
  EXPECT_LT(e.max_correlation(), 0.999);
  const std::size_t before_nan = e.sightings();
  const auto nan = e.add(Vec3{NAN, 0, 1});
  ASSERT_FALSE(nan);
  EXPECT_EQ(nan.error(), SightingError::kNotFinite);
  EXPECT_EQ(e.add(Vec3{0, 0, 0}).error(), SightingError::kZero);
  EXPECT_EQ(e.sightings(), before_nan);  // nothing added
  const auto zero = e.partials(Vec3{0, 0, 0});
  ASSERT_FALSE(zero);
  EXPECT_EQ(zero.error(), SightingError::kZero);
  for (const Vec3 v : {Vec3{NAN, 0, 1}, Vec3{0, INFINITY, 0}, Vec3{0, 0, -INFINITY}}) {
    const auto bad = e.partials(v);
    ASSERT_FALSE(bad);
    EXPECT_EQ(bad.error(), SightingError::kNotFinite);
  }
  // any length > 0
  const auto unit = e.partials(dir_of(30, 40));
  const auto longer = e.partials(1e3 * dir_of(30, 40));
  ASSERT_TRUE(unit && longer);
  for (int i = 0; i < e.terms(); ++i) {
    EXPECT_NEAR(longer->j[0][i], unit->j[0][i], 1e-9) << i;
    EXPECT_NEAR(longer->j[1][i], unit->j[1][i], 1e-9) << i;
  }
}

// Greedy G-optimal over a 5 deg grid of the sky between 15 and 80 deg: 12 picks.
struct Picks {
  std::vector<double> el;
  double max_correlation = 1;
  double max_sd = 0;
};
Picks greedy(const DesignRequest& rq, int n) {
  PointingDesign d = *PointingDesign::create(rq);
  const std::vector<PointingDesign::Row> sky = sky_rows(d);
  Picks p;
  for (int i = 0; i < n; ++i) {
    double best = INFINITY, baz = 0, bel = 0;
    for (double el = 15; el <= 80; el += 5) {
      for (double az = 0; az < 360; az += 10) {
        const PointingDesign::Row c = row_of(d, az, el);
        const double g = d.max_prediction_sd_deg(sky.data(), sky.size(), &c);
        if (g < best) {
          best = g;
          baz = az;
          bel = el;
        }
      }
    }
    EXPECT_TRUE(d.add(dir_of(baz, bel)));
    p.el.push_back(bel);
  }
  p.max_correlation = d.max_correlation();
  p.max_sd = d.max_prediction_sd_deg(sky.data(), sky.size());
  std::printf("greedy picks: max correlation %.4f, worst prediction %.4f deg, elevations",
              p.max_correlation, p.max_sd);
  for (const double e : p.el) std::printf(" %.0f", e);
  std::printf("\n");
  return p;
}

TEST(PointingDesign, GreedyChoiceCoversTheElevationsAndSeparatesTheTerms) {
  const Picks p = greedy(request(), 12);
  int low = 0, high = 0;
  for (const double e : p.el) {
    low += e <= 30 ? 1 : 0;
    high += e >= 70 ? 1 : 0;
  }
  EXPECT_GE(low, 3);
  EXPECT_GE(high, 2);
  // Over 15..80 deg CA and NPAE (sec E and tan E on the axis) stay correlated by ~0.98 at best.
  EXPECT_LT(p.max_correlation, 0.995);
}

TEST(PointingDesign, BadRequests) {
  DesignRequest rq = request();
  rq.terms = 0;
  EXPECT_EQ(PointingDesign::create(rq).error(), DesignErrorCode::kBadRequest);
  rq = request();
  rq.sigma_deg = 0;
  EXPECT_EQ(PointingDesign::create(rq).error(), DesignErrorCode::kBadRequest);
  rq = request();
  rq.prior_deg = NAN;
  EXPECT_EQ(PointingDesign::create(rq).error(), DesignErrorCode::kBadRequest);
  rq = request();
  rq.mount.model.set(T::kIndex0, 50.0);  // outside the model's bounds
  EXPECT_EQ(PointingDesign::create(rq).error(), DesignErrorCode::kMount);
}

// A sighting whose information does not fit a double (sigma so small that 1 / sigma^2
// overflows) leaves a matrix the Cholesky refuses: counted, the covariance unchanged.
TEST(PointingDesign, AnAddThatBreaksTheCovarianceSaysSo) {
  DesignRequest rq = request();
  rq.sigma_deg = 1e-200;
  PointingDesign d = *PointingDesign::create(rq);
  const PointingDesign::Row row = row_of(d, 100, 40);
  const double before = d.prediction_sd_deg(row);
  const auto r = d.add(dir_of(100, 40));
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error(), SightingError::kNotPositiveDefinite);
  EXPECT_EQ(d.sightings(), 1U);
  EXPECT_EQ(d.prediction_sd_deg(row), before);
}

}  // namespace
}  // namespace lazo
