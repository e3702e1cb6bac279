// The design of a calibration: where the next sighting tells the pointing model most
// (docs/align.md "Which target").
//
// A sighting at direction d adds J(d)^T J(d) / sigma^2 to the information matrix of the terms,
// J(d) the 2 x k partials of its sky residual (across, elevation: fit.hpp's SightingResidual)
// with respect to the terms, linearised at the mount's present model (the partials the fit
// takes). C = (P + sum J^T J / sigma^2)^-1 is the covariance of the fitted terms, P the prior
// information (each term's a-priori uncertainty: prior_deg, prior_scale) that makes it defined
// from the first sighting on, and J(g) C J(g)^T the covariance of the model's prediction at a
// direction g: sqrt of its trace is how far the fitted model may point off there (1 sigma,
// radial). The choice of the next target (max_prediction_sd_deg with a candidate) is greedy
// G-optimal: the sighting after which the worst prediction over a grid of the sky is best.
//
// Freestanding: no heap (the caller keeps the rows of its grid), errors are values.
#pragma once

#include <cstddef>
#include <cstdint>

#include "lazo/base/math.hpp"
#include "lazo/base/result.hpp"
#include "lazo/calib/fit.hpp"
#include "lazo/mount/mount.hpp"

namespace lazo {

struct DesignRequest {
  MountConfig mount{};                // type, axes, alignment; mount.model: where to linearise
  double station_lat_deg = 0;         // places the polar axis of kEquatorial
  std::uint16_t terms = kBasicTerms;  // the terms the sightings are to determine
  double sigma_deg = 0.05;            // a sighting's uncertainty on the sky, per axis
  double prior_deg = 1.0;             // an angle term's a-priori uncertainty
  double prior_scale = 1e-3;          // a step scale's
};

enum class DesignErrorCode : std::uint8_t {
  kBadRequest,  // no term, or a sigma / prior not finite and > 0
  kMount,       // the mount (or it moved by a finite-difference step) fails MountModel::create
};
const char* to_string(DesignErrorCode c);

// Why a direction gives no partials, or a sighting of it did not update the design.
enum class SightingError : std::uint8_t {
  kNotFinite,     // a component is not finite
  kZero,          // the direction has no length
  kNoAxisAngles,  // the model's inverse has no finite axis angles there (a guard, not expected)
  kNotPositiveDefinite,  // add: the information with the sighting is not positive definite to
                         // rounding (the sighting is counted; the covariance is the one before)
};
const char* to_string(SightingError e);

class PointingDesign {
 public:
  PointingDesign() = default;
  static Result<PointingDesign, DesignErrorCode> create(const DesignRequest& rq);

  // The 2 x k partials of a sighting at the direction (ENU, any length > 0; deg per unit term,
  // the design's terms in increasing PointingTerm order), or why there are none.
  struct Row {
    double j[2][kPointingTermCount];
  };
  Result<Row, SightingError> partials(Vec3 target_enu) const;
  // Adds a sighting of the direction (ENU, any length > 0), or why not (the errors of partials:
  // nothing added).
  Result<void, SightingError> add(Vec3 target_enu);
  // The model's prediction uncertainty at a direction (deg): sqrt of the trace of J C J^T, the
  // prior included (it bounds what the terms not yet determined can do).
  [[nodiscard]] double prediction_sd_deg(const Row& row) const;
  // The largest prediction_sd_deg over n rows (a grid of the sky), as it is (with == nullptr)
  // or with one more sighting of the row `with` (the rank-2 update of C).
  [[nodiscard]] double max_prediction_sd_deg(const Row* rows, std::size_t n,
                                             const Row* with = nullptr) const;
  // The largest |correlation| between two terms from the sightings alone (no prior): 1 when
  // they do not determine every term.
  [[nodiscard]] double max_correlation() const;
  // A term's standard error from the sightings alone (deg; the scales dimensionless): what a
  // fit of exactly these terms with sightings of sigma_deg reports (fit.hpp); infinite when the
  // sightings do not determine every term, 0 when the term is not one of the design's.
  [[nodiscard]] double std_error(PointingTerm t) const;
  [[nodiscard]] int terms() const { return k_; }
  [[nodiscard]] std::size_t sightings() const { return n_; }

 private:
  static constexpr int kN = kPointingTermCount;
  // covariance_ = (prior + info)^-1, or kNotPositiveDefinite (covariance_ unchanged).
  Result<void, SightingError> update_covariance();

  MountModel base_{};
  MountModel moved_[kN] = {};
  double step_[kN] = {};
  PointingTerm term_[kN] = {};
  int k_ = 0;
  double sigma_deg_ = 0.05;
  double prior_info_[kN] = {};
  double info_[kN][kN] = {};        // sum J^T J / sigma^2
  double covariance_[kN][kN] = {};  // (diag prior_info + info)^-1
  std::size_t n_ = 0;
};

}  // namespace lazo
