// The plan model's grids (positions in 1/256 microstep, rates in 1/256 microstep/s) and the
// extrema of a stored segment, the keyframe search.
#include "lazo/plan/plan.hpp"

#include <cmath>
#include <cstddef>

namespace lazo {

const char* to_string(GridError e) {
  switch (e) {
    case GridError::kOffGrid: return "not finite or beyond the plan grid's range";
  }
  return "unknown grid error";
}

double plan_quantise_position(double pos_usteps) {
  const auto u = plan_pos_units(pos_usteps);
  return u ? plan_pos_from_units(*u) : pos_usteps;
}

float plan_quantise_rate(float rate_usteps_s) {
  const auto u = plan_rate_units(rate_usteps_s);
  return u ? plan_rate_from_units(*u) : rate_usteps_s;
}

SegmentExtrema segment_extrema(const Keyframe& a, const Keyframe& b, int axis) {
  const auto i = static_cast<std::size_t>(axis);
  const double h = static_cast<double>(b.t_us - a.t_us) * 1e-6;
  const double p0 = a.pos_usteps[i];
  const double dp = b.pos_usteps[i] - p0;
  const double r0 = static_cast<double>(a.rate_usteps_s[i]) * h;
  const double r1 = static_cast<double>(b.rate_usteps_s[i]) * h;
  const double c2 = 3 * dp - 2 * r0 - r1;
  const double c3 = -2 * dp + r0 + r1;
  // p(s) = p0 + r0 s + c2 s^2 + c3 s^3; p' = r0 + 2 c2 s + 3 c3 s^2; p'' = 2 c2 + 6 c3 s.
  auto pos = [&](double s) { return p0 + s * (r0 + s * (c2 + s * c3)); };
  auto vel = [&](double s) { return (r0 + s * (2 * c2 + s * 3 * c3)) / h; };
  double cand[4] = {0.0, 1.0, -1.0, -1.0};
  if (c3 != 0) {
    const double disc = 4 * c2 * c2 - 12 * c3 * r0;
    if (disc >= 0) {
      cand[2] = (-2 * c2 + std::sqrt(disc)) / (6 * c3);
      cand[3] = (-2 * c2 - std::sqrt(disc)) / (6 * c3);
    }
  } else if (c2 != 0) {
    cand[2] = -r0 / (2 * c2);
  }
  SegmentExtrema e{1e300, -1e300, 0.0, 0.0};
  for (double s : cand) {
    if (s < 0 || s > 1) continue;
    e.min_pos = std::fmin(e.min_pos, pos(s));
    e.max_pos = std::fmax(e.max_pos, pos(s));
  }
  e.peak_rate = std::fmax(std::fabs(vel(0)), std::fabs(vel(1)));
  if (c3 != 0) {
    const double sv = -c2 / (3 * c3);
    if (sv > 0 && sv < 1) e.peak_rate = std::fmax(e.peak_rate, std::fabs(vel(sv)));
  }
  e.peak_accel = std::fmax(std::fabs(2 * c2), std::fabs(2 * c2 + 6 * c3)) / (h * h);
  return e;
}

std::size_t find_keyframe_segment(const Keyframe* kf, std::size_t n, std::int64_t t_us) {
  if (n == 0 || t_us < kf[0].t_us) return 0;
  // Last k with t_k <= t: kf[lo].t_us <= t < kf[hi].t_us, with kf[n] taken as +infinity.
  std::size_t lo = 0;
  std::size_t hi = n;
  while (hi - lo > 1) {
    const std::size_t mid = lo + (hi - lo) / 2;
    if (kf[mid].t_us <= t_us) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return lo;
}

}  // namespace lazo
