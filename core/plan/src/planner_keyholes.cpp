// Planner step 2 (planner.hpp): the direct track unwrapped on a solution, and every interval
// where it needs more than the planning limits (a keyhole) replaced -- the primary by a corner
// cut or a flip (the bang-coast-bang profile of smallest maximum pointing error), the
// secondary alone by its own smoothed profile.
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "planner_impl.hpp"

namespace lazo::planner_impl {

const char* to_string(CutRejection r) {
  switch (r) {
    case CutRejection::kNoProfile: return "no primary profile joins the cut's ends in its time";
    case CutRejection::kSecondaryRate: return "the secondary would exceed its rate limit";
    case CutRejection::kSecondaryAccel: return "the secondary would exceed its acceleration limit";
    case CutRejection::kLanding: return "the cut would not land on the track";
  }
  return "unknown cut rejection";
}

void Planner::unwrap_from(std::size_t k0, int branch, double first_primary_deg) {
  double prev = first_primary_deg;
  double prev1 = 0;
  for (std::size_t k = k0; k < n_; ++k) {
    const AxisAngles a = m_.inverse(s_[k].enu, branch);
    const double p = nearest_turn(a.deg[0], prev);
    double sec = a.deg[1];
    if (k > k0) sec = nearest_turn(sec, prev1);
    s_[k].ref_deg[0] = p;
    s_[k].ref_deg[1] = sec;
    prev = p;
    prev1 = sec;
  }
}

double Planner::ref_rate(std::size_t k, int axis) const {
  const auto i = static_cast<std::size_t>(axis);
  if (n_ < 2) return 0;
  if (k == 0) return (s_[1].ref_deg[i] - s_[0].ref_deg[i]) / track_t_s(1);
  if (k == n_ - 1) {
    return (s_[k].ref_deg[i] - s_[k - 1].ref_deg[i]) / (track_t_s(k) - track_t_s(k - 1));
  }
  return (s_[k + 1].ref_deg[i] - s_[k - 1].ref_deg[i]) / (track_t_s(k + 1) - track_t_s(k - 1));
}

double Planner::ref_accel(std::size_t k, int axis) const {
  const auto i = static_cast<std::size_t>(axis);
  if (k == 0 || k + 1 >= n_) return 0;
  const double h1 = track_t_s(k) - track_t_s(k - 1);
  const double h2 = track_t_s(k + 1) - track_t_s(k);
  const double d1 = (s_[k].ref_deg[i] - s_[k - 1].ref_deg[i]) / h1;
  const double d2 = (s_[k + 1].ref_deg[i] - s_[k].ref_deg[i]) / h2;
  return 2.0 * (d2 - d1) / (h1 + h2);
}

bool Planner::violates(std::size_t k, int axis) const {
  const auto i = static_cast<std::size_t>(axis);
  return std::fabs(ref_rate(k, axis)) > vmax_[i] || std::fabs(ref_accel(k, axis)) > amax_[i];
}

Result<Cut, CutRejection> Planner::evaluate_cut(std::size_t ia, std::size_t ib, int branch,
                                                bool flip) {
  const double xa = s_[ia].ref_deg[0];
  const double va = ref_rate(ia, 0);
  double xb = s_[ib].ref_deg[0];
  const double vb = ref_rate(ib, 0);  // the other solution's primary moves at the same rate
  double sec_b = s_[ib].ref_deg[1];
  if (flip) {
    const AxisAngles o = m_.inverse(s_[ib].enu, 1 - branch);
    xb = nearest_turn(o.deg[0], xa);
    sec_b = o.deg[1];
  }
  const double T = track_t_s(ib) - track_t_s(ia);
  const auto solved = detail::solve_profile(xa, va, xb, vb, T, vmax_[0], amax_[0]);
  if (!solved) return fail(CutRejection::kNoProfile);
  const detail::Profile& p = *solved;
  // Secondary: the closest the beam can get with the primary on the profile, inside the
  // secondary's soft limits; its motion must respect the planning limits too.
  const AxisConfig& ax1 = m_.axis(1);
  double worst = 0;
  double prev = s_[ia].ref_deg[1];
  double sec_m1 = 0, sec_m2 = 0;
  double t_m1 = 0, t_m2 = 0;
  for (std::size_t k = ia; k <= ib; ++k) {
    const double t = track_t_s(k) - track_t_s(ia);
    const double a0 = detail::profile_state(p, t).x;
    double a1 = m_.best_secondary_deg(a0, s_[k].enu, nullptr);
    a1 = nearest_turn(a1, prev);
    if (a1 > ax1.max_deg) a1 = ax1.max_deg;
    if (a1 < ax1.min_deg) a1 = ax1.min_deg;
    const double e = sep_deg(m_.forward(a0, a1), s_[k].enu);
    if (e > worst) worst = e;
    const double tk = track_t_s(k);
    if (k >= ia + 2) {
      const double r1 = (sec_m1 - sec_m2) / (t_m1 - t_m2);
      const double r2 = (a1 - sec_m1) / (tk - t_m1);
      if (std::fabs(r2) > vmax_[1]) return fail(CutRejection::kSecondaryRate);
      if (std::fabs(2.0 * (r2 - r1) / (tk - t_m2)) > amax_[1])
        return fail(CutRejection::kSecondaryAccel);
    }
    sec_m2 = sec_m1;
    t_m2 = t_m1;
    sec_m1 = a1;
    t_m1 = tk;
    prev = a1;
  }
  // The secondary must land on the track it continues on (same or other solution).
  if (std::fabs(wrap180_deg(prev - sec_b)) > kFlipLandingToleranceDeg)
    return fail(CutRejection::kLanding);
  Cut c{};
  c.found = true;
  c.ia = ia;
  c.ib = ib;
  c.flip = flip;
  c.profile = p;
  c.max_error_deg = worst;
  return c;
}

Cut Planner::search_cut(std::size_t lo_allowed, std::size_t k1, std::size_t k2, int branch,
                        bool flip) {
  Cut best{};
  const std::size_t step = grid_points(kWindowStepUs, grid_);
  std::size_t extra_after_found = 0;
  for (std::size_t tr = 1; tr <= kMaxWindowSteps; ++tr) {
    const std::size_t w = tr * step;
    const std::size_t ia = (k1 >= lo_allowed + w) ? k1 - w : lo_allowed;
    const std::size_t ib = (k2 + w < n_ - 1) ? k2 + w : n_ - 1;
    if (const auto c = evaluate_cut(ia, ib, branch, flip)) {
      if (!best.found || c->max_error_deg < best.max_error_deg) best = *c;
    }
    if (best.found && ++extra_after_found > kExtraWindowSteps) break;
    if (ia == lo_allowed && ib == n_ - 1) break;
  }
  return best;
}

void Planner::apply_cut(const Cut& c, int branch) {
  const AxisConfig& ax1 = m_.axis(1);
  double prev = s_[c.ia].ref_deg[1];
  for (std::size_t k = c.ia; k <= c.ib; ++k) {
    const double t = track_t_s(k) - track_t_s(c.ia);
    const double a0 = detail::profile_state(c.profile, t).x;
    double a1 = nearest_turn(m_.best_secondary_deg(a0, s_[k].enu, nullptr), prev);
    if (a1 > ax1.max_deg) a1 = ax1.max_deg;
    if (a1 < ax1.min_deg) a1 = ax1.min_deg;
    s_[k].planned_deg[0] = a0;
    s_[k].planned_deg[1] = a1;
    prev = a1;
  }
  if (c.flip) {
    const AxisAngles o = m_.inverse(s_[c.ib].enu, 1 - branch);
    unwrap_from(c.ib, 1 - branch, nearest_turn(o.deg[0], s_[c.ia].ref_deg[0]));
  }
}

Violation Planner::violation_at(std::size_t k1) const {
  Violation v{k1, k1, violates(k1, 0) ? 0 : 1, 0.0, 0.0};
  const auto gap = static_cast<std::size_t>(kViolationJoinGapUs / grid_);
  for (std::size_t j = k1; j < n_ && j <= v.k2 + gap; ++j) {
    if (violates(j, v.axis)) {
      v.k2 = j;
      v.need_rate = std::fmax(v.need_rate, std::fabs(ref_rate(j, v.axis)));
      v.need_accel = std::fmax(v.need_accel, std::fabs(ref_accel(j, v.axis)));
    }
  }
  return v;
}

// kKeyhole (corner cutting off) with what the track needs at the violation's start; the
// searches reuse it as kInfeasible.
PlanError Planner::keyhole_error(const Violation& v) const {
  const int axis = v.axis;
  PlanError e = error_of(PlanErrorCode::kKeyhole);
  e.axis = static_cast<std::uint8_t>(axis);
  e.at = rq_.track_start + track_t_us(v.k1);
  const bool rate_bad = std::fabs(ref_rate(v.k1, axis)) > vmax_[axis];
  e.limit_kind = rate_bad ? LimitKind::kRate : LimitKind::kAccel;
  e.value = rate_bad ? std::fabs(ref_rate(v.k1, axis)) : std::fabs(ref_accel(v.k1, axis));
  e.limit = rate_bad ? m_.axis(axis).max_rate_deg_s : m_.axis(axis).max_accel_deg_s2;
  return e;
}

// Copies the current solution's direct track into the planned trajectory up to each
// violation and replaces the violation. Returns the solution the track ends on (`branch`: the
// one it starts on).
Result<int, PlanError> Planner::replace_keyholes(int branch) {
  for (std::size_t k = 0; k < n_; ++k) {
    s_[k].planned_deg[0] = s_[k].ref_deg[0];
    s_[k].planned_deg[1] = s_[k].ref_deg[1];
  }
  std::size_t k = 0;
  std::size_t lo_allowed = 0;
  while (k < n_) {
    std::size_t k1 = kNoIndex;
    for (; k < n_; ++k) {
      s_[k].planned_deg[0] = s_[k].ref_deg[0];
      s_[k].planned_deg[1] = s_[k].ref_deg[1];
      if (violates(k, 0) || violates(k, 1)) {
        k1 = k;
        break;
      }
    }
    if (k1 == kNoIndex) break;
    const Violation v = violation_at(k1);
    if (!set_.allow_corner_cut) return fail(keyhole_error(v));
    std::size_t end = 0;
    if (v.axis == 1) {
      const auto smoothed = smooth_secondary(v, lo_allowed);
      if (!smoothed) return fail(smoothed.error());
      end = *smoothed;
    } else {
      const auto cut = cut_keyhole(v, lo_allowed, branch);
      if (!cut) return fail(cut.error());
      end = cut->ib;
      if (cut->flip) branch = 1 - branch;
    }
    lo_allowed = end;
    k = end + 1;
  }
  return branch;
}

// The secondary alone: [ia, ib] around the violation replaced by the bang-coast-bang profile
// between the track's states there, the primary following the track. Windows widen by
// kWindowStepUs; of the feasible ones that stay inside the soft limits (up to
// kExtraWindowSteps wider than the first) the one of smallest maximum pointing error is kept.
// Returns the window's last track point.
Result<std::size_t, PlanError> Planner::smooth_secondary(const Violation& v,
                                                         std::size_t lo_allowed) {
  const AxisConfig& a1 = m_.axis(1);
  const std::size_t step = grid_points(kWindowStepUs, grid_);
  bool done = false;
  std::size_t best_a = 0, best_b = 0, extra = 0;
  double best_err = 1e300;
  detail::Profile best_p{};
  for (std::size_t w = step; w <= kMaxWindowSteps * step; w += step) {
    const std::size_t ia = v.k1 >= lo_allowed + w ? v.k1 - w : lo_allowed;
    const std::size_t ib = v.k2 + w < n_ - 1 ? v.k2 + w : n_ - 1;
    const auto solved = detail::solve_profile(s_[ia].ref_deg[1], ref_rate(ia, 1), s_[ib].ref_deg[1],
                                              ref_rate(ib, 1), track_t_s(ib) - track_t_s(ia),
                                              vmax_[1], amax_[1]);
    if (solved) {
      const detail::Profile& p = *solved;
      const detail::ProfileRange range = detail::profile_range(p);
      if (range.min_x >= a1.min_deg && range.max_x <= a1.max_deg) {
        double err = 0;
        for (std::size_t j = ia; j <= ib; ++j) {
          const double a1_deg = detail::profile_state(p, track_t_s(j) - track_t_s(ia)).x;
          err = std::fmax(err, sep_deg(m_.forward(s_[j].ref_deg[0], a1_deg), s_[j].enu));
        }
        if (err < best_err) {
          best_err = err;
          best_a = ia;
          best_b = ib;
          best_p = p;
        }
        done = true;
      }
    }
    if (done && ++extra > kExtraWindowSteps) break;
    if (ia == lo_allowed && ib == n_ - 1) break;
  }
  if (!done) {
    PlanError e = keyhole_error(v);
    e.code = PlanErrorCode::kInfeasible;
    return fail(e);
  }
  if (dev_count_ == kMaxDeviations) return fail(error_of(PlanErrorCode::kTooManyDeviations));
  for (std::size_t j = best_a; j <= best_b; ++j) {
    s_[j].planned_deg[0] = s_[j].ref_deg[0];
    s_[j].planned_deg[1] = detail::profile_state(best_p, track_t_s(j) - track_t_s(best_a)).x;
  }
  Deviation& d = add_deviation(DeviationKind::kAxisLimit, 1, best_a, best_b);
  d.max_error_deg = best_err;
  d.needed_rate_deg_s = v.need_rate;
  d.needed_accel_deg_s2 = v.need_accel;
  return best_b;
}

// The primary: the best corner cut, or flip where the mount allows it, from solution `branch`.
// Returns the cut applied (its last track point ib; flip: the track goes on on the other
// solution).
Result<Cut, PlanError> Planner::cut_keyhole(const Violation& v, std::size_t lo_allowed,
                                            int branch) {
  Cut best = search_cut(lo_allowed, v.k1, v.k2, branch, false);
  if (set_.allow_flip && m_.second_branch_allowed()) {
    const Cut f = search_cut(lo_allowed, v.k1, v.k2, branch, true);
    if (f.found && (!best.found || f.max_error_deg < best.max_error_deg)) best = f;
  }
  if (!best.found) {
    PlanError e = keyhole_error(v);
    e.code = PlanErrorCode::kInfeasible;
    return fail(e);
  }
  if (best.max_error_deg > set_.max_keyhole_error_deg) {
    PlanError ke = error_of(PlanErrorCode::kKeyholeError);
    ke.value = best.max_error_deg;
    ke.limit = set_.max_keyhole_error_deg;
    ke.at = rq_.track_start + track_t_us(v.k1);
    return fail(ke);
  }
  if (dev_count_ == kMaxDeviations) return fail(error_of(PlanErrorCode::kTooManyDeviations));
  apply_cut(best, branch);
  Deviation& d = add_deviation(DeviationKind::kKeyhole, 0, best.ia, best.ib);
  d.switches_solution = best.flip;
  d.max_error_deg = best.max_error_deg;
  d.needed_rate_deg_s = v.need_rate;
  d.needed_accel_deg_s2 = v.need_accel;
  return best;
}

}  // namespace lazo::planner_impl
