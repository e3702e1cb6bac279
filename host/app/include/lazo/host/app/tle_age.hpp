// Element-set age: how far SGP4 from one element set is from the satellite as a later (or
// earlier) element set puts it, as a function of the time between them (docs/accuracy.md).
//
// For every ordered pair (A, B) of element sets of one object with 0 < |epoch_B - epoch_A| <=
// max_age: A is propagated to B's epoch and compared with B at its own epoch (B's fit is the
// best knowledge of the position there: "truth"). age = epoch_B - epoch_A: positive when A is
// propagated forward (the usual case: old elements used later), negative backward. The
// difference is split in B's RSW frame: radial (r), cross-track (along h = r x v), along-track
// (h x r).
//
// Per age bin: count, medians and percentiles (68 %, 90 %, 95 %) of the total, medians and 90 %
// of |radial|, |along|, |cross|. The dP(age) model is fitted to the bin medians of the total:
//   dP(age) = dp0 + k |age_h|^p,  dp0, k >= 0, p on a grid 0.5 .. 3 (least squares on log dP).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "lazo/elements/elements.hpp"
#include "lazo/time/instant.hpp"

namespace lazo::host {

struct AgePair {
  Instant from_epoch;  // A (propagated)
  Instant to_epoch;    // B (reference)
  double age_h;
  double radial_km;
  double along_km;
  double cross_km;
  double total_km;
};

// Pairs of a history (one object; any order). Sets with an equal epoch, or where SGP4 fails,
// are skipped (failures are counted in *failed when given).
std::vector<AgePair> age_pairs(const std::vector<const ElementSet*>& history, double max_age_h,
                               std::size_t* failed = nullptr);

struct AgeBin {
  double lo_h;
  double hi_h;
  std::size_t count;
  double median_age_h;
  double median_km, p68_km, p95_km;  // total
  double median_radial_km, median_along_km, median_cross_km;
  double p90_km, p90_radial_km, p90_along_km, p90_cross_km;  // 90 % (the --plot curves)
};
// Bins [edges[k], edges[k+1]); empty bins are kept with count 0.
std::vector<AgeBin> age_bins(const std::vector<AgePair>& pairs, const std::vector<double>& edges_h);
std::vector<double> default_age_edges_h();

struct DpAgeModel {
  double dp0_km = 0;
  double k_km = 0;
  double p = 1;
  double rms_log = 0;    // fit residual, natural-log units
  std::size_t bins = 0;  // bins used (count >= min_count)
  [[nodiscard]] double at(double age_h) const;
};
DpAgeModel fit_dp_age(const std::vector<AgeBin>& bins, std::size_t min_count = 5);

// Against a truth ephemeris instead of the other sets: every set propagated to the truth's
// instants from .. to every step_us; age = instant - the set's epoch; RSW of the truth state.
class EphemerisInterpolator;
std::vector<AgePair> truth_pairs(const std::vector<const ElementSet*>& history,
                                 const EphemerisInterpolator& truth, Instant from, Instant to,
                                 std::int64_t step_us, double max_age_h,
                                 std::size_t* failed = nullptr);

// Median |total| of the pairs whose age is within +-half_width_h of age_h (0 when none).
double median_near(const std::vector<AgePair>& pairs, double age_h, double half_width_h,
                   std::size_t* count = nullptr);

}  // namespace lazo::host
