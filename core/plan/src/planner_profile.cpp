// The fixed-duration axis profile the planner uses for every replacement (keyhole corner cut,
// flip, rewind, lead-in catch-up): bang-coast-bang between two given states. See planner.hpp.
//
// For a coast velocity vc the profile accelerates from v0 to vc at +-amax, coasts, and
// accelerates from vc to v1 at +-amax; ta + td <= T bounds vc to
// [(v0 + v1 - amax T) / 2, (v0 + v1 + amax T) / 2] (and |vc| <= vmax). Over that interval the
// velocity at every instant is a non-decreasing function of vc, so the distance covered D(vc)
// is monotone and the vc that covers x1 - x0 is found by bisection: a solution exists iff
// x1 - x0 lies between D at the two ends of the interval.
#include <cmath>

#include "lazo/plan/planner.hpp"

namespace lazo::detail {

namespace {

struct Phases {
  double ta, tc, td;
};

Phases phases_for(double v0, double v1, double vc, double duration_s, double amax) {
  const double ta = std::fabs(vc - v0) / amax;
  const double td = std::fabs(v1 - vc) / amax;
  double tc = duration_s - ta - td;
  if (tc < 0) tc = 0;
  return {ta, tc, td};
}

double distance(double v0, double v1, double vc, double duration_s, double amax) {
  const Phases p = phases_for(v0, v1, vc, duration_s, amax);
  return 0.5 * (v0 + vc) * p.ta + vc * p.tc + 0.5 * (vc + v1) * p.td;
}

}  // namespace

const char* to_string(ProfileError e) {
  switch (e) {
    case ProfileError::kInvalidArgument: return "invalid profile argument";
    case ProfileError::kEndRate: return "an end rate above the maximum rate";
    case ProfileError::kRateChange: return "the rate cannot change that much in the time";
    case ProfileError::kDistance: return "the distance is out of reach in the time";
  }
  return "unknown profile error";
}

Result<Profile, ProfileError> solve_profile(double x0, double v0, double x1, double v1,
                                            double duration_s, double vmax, double amax) {
  if (!(duration_s > 0) || !(vmax > 0) || !(amax > 0)) return fail(ProfileError::kInvalidArgument);
  if (!std::isfinite(x0) || !std::isfinite(x1) || !std::isfinite(v0) || !std::isfinite(v1)) {
    return fail(ProfileError::kInvalidArgument);
  }
  const double vtol = vmax * 1e-12;
  if (std::fabs(v0) > vmax + vtol || std::fabs(v1) > vmax + vtol)
    return fail(ProfileError::kEndRate);
  if (std::fabs(v0 - v1) > amax * duration_s) return fail(ProfileError::kRateChange);
  double lo = 0.5 * (v0 + v1 - amax * duration_s);
  double hi = 0.5 * (v0 + v1 + amax * duration_s);
  if (lo < -vmax) lo = -vmax;
  if (hi > vmax) hi = vmax;
  if (lo > hi) return fail(ProfileError::kEndRate);  // the end rates within vtol above vmax
  const double target = x1 - x0;
  const double d_lo = distance(v0, v1, lo, duration_s, amax);
  const double d_hi = distance(v0, v1, hi, duration_s, amax);
  const double tol = 1e-12 * (1.0 + std::fabs(target));
  if (target < d_lo - tol || target > d_hi + tol) return fail(ProfileError::kDistance);
  double vc;
  if (target <= d_lo) {
    vc = lo;
  } else if (target >= d_hi) {
    vc = hi;
  } else {
    for (int it = 0; it < 200 && hi - lo > 1e-15 * (1.0 + std::fabs(hi)); ++it) {
      const double mid = 0.5 * (lo + hi);
      if (distance(v0, v1, mid, duration_s, amax) < target) {
        lo = mid;
      } else {
        hi = mid;
      }
    }
    vc = 0.5 * (lo + hi);
  }
  const Phases ph = phases_for(v0, v1, vc, duration_s, amax);
  Profile p{};
  p.duration_s = duration_s;
  p.x0 = x0;
  p.v0 = v0;
  p.ta = ph.ta;
  p.a1 = ph.ta > 0 ? (vc > v0 ? amax : -amax) : 0.0;
  p.vc = vc;
  p.tc = ph.tc;
  p.td = ph.td;
  p.a2 = ph.td > 0 ? (v1 > vc ? amax : -amax) : 0.0;
  return p;
}

ProfileState profile_state(const Profile& p, double t) {
  const double xa = p.x0 + p.v0 * p.ta + 0.5 * p.a1 * p.ta * p.ta;
  const double xb = xa + p.vc * p.tc;
  const double t_b = p.ta + p.tc;
  // Inside: the phase containing t. Outside: the nearest non-empty phase, extended.
  int phase;
  if (t < 0) {
    phase = p.ta > 0 ? 1 : (p.tc > 0 ? 2 : 3);
  } else if (t > p.duration_s) {
    phase = p.td > 0 ? 3 : (p.tc > 0 ? 2 : 1);
  } else {
    phase = t < p.ta ? 1 : (t < t_b ? 2 : 3);
  }
  if (phase == 1) return {p.x0 + p.v0 * t + 0.5 * p.a1 * t * t, p.v0 + p.a1 * t, p.a1};
  if (phase == 2) return {xa + p.vc * (t - p.ta), p.vc, 0.0};
  const double u = t - t_b;
  return {xb + p.vc * u + 0.5 * p.a2 * u * u, p.vc + p.a2 * u, p.a2};
}

ProfileRange profile_range(const Profile& p) {
  double lo = profile_state(p, 0).x;
  double hi = lo;
  auto take = [&](double t) {
    const double x = profile_state(p, t).x;
    if (x < lo) lo = x;
    if (x > hi) hi = x;
  };
  take(p.duration_s);
  if (p.a1 != 0) {
    const double t = -p.v0 / p.a1;
    if (t > 0 && t < p.ta) take(t);
  }
  if (p.a2 != 0) {
    const double u = -p.vc / p.a2;
    if (u > 0 && u < p.td) take(p.ta + p.tc + u);
  }
  return ProfileRange{lo, hi};
}

float quantise_rate(double rate_usteps_s) {
  return static_cast<float>(std::nearbyint(rate_usteps_s * 256.0) / 256.0);
}

}  // namespace lazo::detail
