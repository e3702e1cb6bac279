// Planner steps 6-7 (planner.hpp): the virtual grid over lead-in, track and lead-out (the
// planned motor trajectory in microsteps), keyframe placement -- adaptive to the error bound
// of the STORED plan, or at a fixed step -- and the exact verification of the stored keyframes
// against the full axis limits.
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "planner_impl.hpp"

namespace lazo::planner_impl {

std::int64_t Planner::g_time_us(std::size_t g) const {
  if (g < n_in_) return static_cast<std::int64_t>(g) * grid_;
  if (g < n_in_ + n_) return lead_in_us_ + track_t_us(g - n_in_);
  return lead_in_us_ + dur_ + static_cast<std::int64_t>(g - n_in_ - n_ + 1) * grid_;
}

double Planner::g_pos_raw(std::size_t g, int axis) const {
  const auto i = static_cast<std::size_t>(axis);
  if (g < n_in_) {
    const double T = us_to_s(lead_in_us_);
    const double t = us_to_s(g_time_us(g));
    const double v = v_start_[i];
    return s_[0].planned_usteps[i] - v * T / 2 + 0.5 * (v / T) * t * t;
  }
  if (g < n_in_ + n_) return s_[g - n_in_].planned_usteps[i];
  const double T = us_to_s(lead_out_us_);
  const double u = us_to_s(g_time_us(g) - lead_in_us_ - dur_);
  const double v = v_end_[i];
  return s_[n_ - 1].planned_usteps[i] + v * u - 0.5 * (v / T) * u * u;
}

double Planner::g_rate_raw(std::size_t g, int axis) const {
  const auto i = static_cast<std::size_t>(axis);
  if (g < n_in_) return v_start_[i] * us_to_s(g_time_us(g)) / us_to_s(lead_in_us_);
  if (g >= n_in_ + n_) {
    const double u = us_to_s(g_time_us(g) - lead_in_us_ - dur_);
    return v_end_[i] * (1.0 - u / us_to_s(lead_out_us_));
  }
  const std::size_t k = g - n_in_;
  if (k == 0) return v_start_[i];
  if (k == n_ - 1) return v_end_[i];
  // Three-point derivative on the (possibly non-uniform at the end) track grid.
  const double h1 = track_t_s(k) - track_t_s(k - 1);
  const double h2 = track_t_s(k + 1) - track_t_s(k);
  const double f0 = s_[k - 1].planned_usteps[i];
  const double f1 = s_[k].planned_usteps[i];
  const double f2 = s_[k + 1].planned_usteps[i];
  return -h2 / (h1 * (h1 + h2)) * f0 + (h2 - h1) / (h1 * h2) * f1 + h1 / (h2 * (h1 + h2)) * f2;
}

// Cubic Hermite through the exact knot values (unrounded) vs the trajectory on the grid.
bool Planner::segment_ok(std::size_t a, std::size_t b, double bound) const {
  const double h = us_to_s(g_time_us(b) - g_time_us(a));
  for (int ax = 0; ax < 2; ++ax) {
    const double p0 = g_pos(a, ax);
    const double dp = g_pos(b, ax) - p0;
    const double r0 = g_rate(a, ax) * h;
    const double r1 = g_rate(b, ax) * h;
    const double c2 = 3 * dp - 2 * r0 - r1;
    const double c3 = -2 * dp + r0 + r1;
    for (std::size_t g = a + 1; g < b; ++g) {
      const double s = us_to_s(g_time_us(g) - g_time_us(a)) / h;
      const double v = p0 + s * (r0 + s * (c2 + s * c3));
      if (!(std::fabs(v - g_pos(g, ax)) <= bound)) return false;
    }
  }
  return true;
}

// Rounding of grid point g's planned motor positions to the stored position grid (the larger
// of the two axes, microsteps).
double Planner::knot_rounding(std::size_t g) const {
  double e = 0;
  for (int ax = 0; ax < 2; ++ax) {
    const double p = g_pos(g, ax);
    e = std::fmax(e, std::fabs(p - plan_quantise_position(p)));
  }
  return e;
}

// The next knot after a (kAdaptive): the longest segment within the bound (doubling, then
// bisection), at most max_keyframe_step_us; then, if that knot rounds badly to the stored
// position grid, a nearby earlier one that rounds better (only matters for bounds below
// ~1/128 microstep).
std::size_t Planner::next_adaptive_knot(std::size_t a, double bound) const {
  const std::size_t G = grid_count();
  const auto max_span = static_cast<std::size_t>(set_.max_keyframe_step_us / grid_);
  std::size_t good = a + 1;
  std::size_t span = 2;
  std::size_t bad = kNoIndex;
  while (true) {
    const std::size_t c = a + span;
    if (c > G - 1 || span > max_span) {
      const std::size_t cap = a + max_span < G - 1 ? a + max_span : G - 1;
      if (segment_ok(a, cap, bound)) {
        good = cap;
      } else {
        bad = cap;
      }
      break;
    }
    if (!segment_ok(a, c, bound)) {
      bad = c;
      break;
    }
    good = c;
    span *= 2;
  }
  if (bad != kNoIndex) {
    while (bad - good > 1) {
      const std::size_t mid = good + (bad - good) / 2;
      if (segment_ok(a, mid, bound)) {
        good = mid;
      } else {
        bad = mid;
      }
    }
  }
  std::size_t b = good;
  if (b < G - 1 && knot_rounding(b) > bound / 2) {
    std::size_t best = b;
    double best_r = knot_rounding(b);
    for (std::size_t c = b; c > a + 1 && c + kKnotRoundingSearchPoints > b; --c) {
      const double rc = knot_rounding(c - 1);
      if (rc < best_r) {
        best_r = rc;
        best = c - 1;
        if (rc <= bound / 4) break;
      }
    }
    b = best;
  }
  return b;
}

// Stores the keyframes in buf_.keyframes (kf_count_ of them); returns `sr` with their numbers.
Result<SamplingReport, PlanError> Planner::place_keyframes(SamplingReport sr) {
  const std::size_t G = grid_count();
  const double bound = set_.error_bound_usteps;
  const std::size_t fixed_span = grid_points(set_.fixed_step_us, grid_);
  std::size_t count = 0;
  double spacing_min = 1e300, spacing_max = 0;
  auto emit = [&](std::size_t g) {
    if (count < buf_.keyframe_capacity) {
      Keyframe& k = buf_.keyframes[count];
      k.t_us = g_time_us(g);
      for (int ax = 0; ax < 2; ++ax) {
        const auto i = static_cast<std::size_t>(ax);
        k.pos_usteps[i] = plan_quantise_position(g_pos(g, ax));
        k.rate_usteps_s[i] = detail::quantise_rate(g_rate(g, ax));
      }
    }
    ++count;
  };
  std::size_t a = 0;
  emit(0);
  std::size_t knots_over = 0;
  while (a < G - 1) {
    std::size_t b;
    if (set_.sampling == SamplingMode::kFixed) {
      b = a + fixed_span < G - 1 ? a + fixed_span : G - 1;
    } else {
      b = next_adaptive_knot(a, bound);
    }
    if (knot_rounding(b) > bound / 2) ++knots_over;
    const double sp = us_to_s(g_time_us(b) - g_time_us(a));
    spacing_min = std::fmin(spacing_min, sp);
    spacing_max = std::fmax(spacing_max, sp);
    emit(b);
    a = b;
  }
  if (count > buf_.keyframe_capacity) {
    PlanError e = error_of(PlanErrorCode::kKeyframeCapacity);
    e.needed = count;
    return fail(e);
  }
  kf_count_ = count;
  const std::int64_t end_us = buf_.keyframes[count - 1].t_us;
  sr.mode = set_.sampling;
  sr.keyframes = count;
  sr.bound_usteps = bound;
  sr.spacing_min_s = count > 1 ? spacing_min : 0;
  sr.spacing_max_s = spacing_max;
  sr.spacing_median_s = count > 1 ? us_to_s(end_us) / static_cast<double>(count - 1) : 0;
  sr.knots_over_bound = knots_over;
  // Stored plan (rounded, quantised) vs the planned trajectory on the grid.
  for (int ax = 0; ax < 2; ++ax) sr.max_error_usteps[ax] = 0;
  for (std::size_t g = 0; g < G; ++g) {
    for (int ax = 0; ax < 2; ++ax) {
      const double st = keyframe_state(buf_.keyframes, count, ax, g_time_us(g)).pos_usteps;
      const auto i = static_cast<std::size_t>(ax);
      sr.max_error_usteps[i] = std::fmax(sr.max_error_usteps[i], std::fabs(st - g_pos(g, ax)));
    }
  }
  return sr;
}

// The stored keyframes' usage of each axis (the direct peaks left 0), or the first limit they
// pass.
Result<AxisUsages, PlanError> Planner::verify() const {
  const Keyframe* kf = buf_.keyframes;
  const std::size_t n = kf_count_;
  AxisUsages usages{};
  for (int ax = 0; ax < 2; ++ax) {
    const auto i = static_cast<std::size_t>(ax);
    const AxisConfig& a = m_.axis(ax);
    const double k = usteps_per_deg(a);
    double pmin = 1e300, pmax = -1e300, vpk = 0, apk = 0;
    for (std::size_t j = 0; j + 1 < n; ++j) {
      const SegmentExtrema se = segment_extrema(kf[j], kf[j + 1], ax);
      pmin = std::fmin(pmin, se.min_pos);
      pmax = std::fmax(pmax, se.max_pos);
      vpk = std::fmax(vpk, se.peak_rate);
      apk = std::fmax(apk, se.peak_accel);
    }
    AxisUsage& u = usages.axis[i];
    const double dmin = deg_from_usteps(a, a.direction > 0 ? pmin : pmax);
    const double dmax = deg_from_usteps(a, a.direction > 0 ? pmax : pmin);
    u.min_deg = dmin;
    u.max_deg = dmax;
    u.min_limit_deg = a.min_deg;
    u.max_limit_deg = a.max_deg;
    u.max_rate_deg_s = vpk / k;
    u.rate_limit_deg_s = a.max_rate_deg_s;
    u.max_accel_deg_s2 = apk / k;
    u.accel_limit_deg_s2 = a.max_accel_deg_s2;
    u.backlash_reversals = reversals_seen_[i];
    // Half a microstep of rounding at the knots; with backlash the motor may pass the axis's
    // soft limits by half the play (the load, dragged, stays inside; docs/mounts.md).
    const double tol_deg = 0.5 / k + 0.5 * a.backlash_deg;
    PlanError e = error_of(PlanErrorCode::kVerification);
    e.axis = static_cast<std::uint8_t>(ax);
    e.at = plan_start();
    if (dmin < a.min_deg - tol_deg || dmax > a.max_deg + tol_deg) {
      e.limit_kind = dmin < a.min_deg - tol_deg ? LimitKind::kBelowMin : LimitKind::kAboveMax;
      e.value = dmin < a.min_deg - tol_deg ? dmin : dmax;
      e.limit = dmin < a.min_deg - tol_deg ? a.min_deg : a.max_deg;
      return fail(e);
    }
    if (u.max_rate_deg_s > a.max_rate_deg_s) {
      e.limit_kind = LimitKind::kRate;
      e.value = u.max_rate_deg_s;
      e.limit = a.max_rate_deg_s;
      return fail(e);
    }
    if (u.max_accel_deg_s2 > a.max_accel_deg_s2) {
      e.limit_kind = LimitKind::kAccel;
      e.value = u.max_accel_deg_s2;
      e.limit = a.max_accel_deg_s2;
      return fail(e);
    }
  }
  return usages;
}

}  // namespace lazo::planner_impl
