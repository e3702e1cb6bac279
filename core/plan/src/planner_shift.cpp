// Planner steps 3-4 (planner.hpp): the lead-in from rest and the lead-out to rest (or the
// secondary's catch-up inside the track where a lead would leave its soft limits), the k*360
// shift of the primary (or one rewind), the pre-position, and the planned trajectory converted
// from degrees (PlanScratch::planned_deg) to shifted microsteps (planned_usteps).
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "planner_impl.hpp"

namespace lazo::planner_impl {

const char* to_string(RewindFailure f) {
  switch (f) {
    case RewindFailure::kNoRoom:
      return "no room for a rewind (deviation table full or track too short)";
    case RewindFailure::kNoneFits: return "no rewind candidate fits the primary's soft limits";
  }
  return "unknown rewind failure";
}

const char* to_string(CatchUpFailure f) {
  switch (f) {
    case CatchUpFailure::kNoRoom:
      return "no room for a catch-up (deviation table full or track too short)";
    case CatchUpFailure::kNoneFits:
      return "no catch-up profile stays inside the secondary's soft limits";
  }
  return "unknown catch-up failure";
}

Result<Preposition, PlanError> Planner::lead_and_shift() {
  const auto caught_up = catch_up_secondary(size_leads());
  if (!caught_up) return fail(caught_up.error());
  Leads ld = *caught_up;
  for (std::size_t i = 0; i < 2; ++i) {
    ld.pre[i] = s_[0].planned_deg[i] - ld.v0[i] * ld.T / 2;
    ld.post[i] = s_[n_ - 1].planned_deg[i] + ld.v1[i] * ld.T / 2;
    ld.lo[i] = std::fmin(ld.lo[i], std::fmin(ld.pre[i], ld.post[i]));
    ld.hi[i] = std::fmax(ld.hi[i], std::fmax(ld.pre[i], ld.post[i]));
  }
  const auto shift = choose_turns(ld);
  if (!shift) return fail(shift.error());
  return apply_shift(*shift);
}

// The rates at the track's ends, the lead-in = lead-out length (constant acceleration from
// rest within the planning limits, at least min_lead_in_us, whole grid steps; the planner's
// lead members) and the planned ranges.
Leads Planner::size_leads() {
  Leads ld{};
  for (int ax = 0; ax < 2; ++ax) {
    const auto i = static_cast<std::size_t>(ax);
    const double h0 = track_t_s(1);
    const double h1 = track_t_s(n_ - 1) - track_t_s(n_ - 2);
    ld.v0[i] = (s_[1].planned_deg[i] - s_[0].planned_deg[i]) / h0;
    ld.v1[i] = (s_[n_ - 1].planned_deg[i] - s_[n_ - 2].planned_deg[i]) / h1;
  }
  double lead_s = us_to_s(set_.min_lead_in_us);
  for (std::size_t i = 0; i < 2; ++i) {
    lead_s = std::fmax(lead_s, std::fabs(ld.v0[i]) / amax_[i]);
    lead_s = std::fmax(lead_s, std::fabs(ld.v1[i]) / amax_[i]);
  }
  const auto lead_steps = static_cast<std::int64_t>(
      std::ceil(lead_s * 1e6 / us_to_s(grid_) * 1e-6));
  n_in_ = static_cast<std::size_t>(lead_steps);
  n_out_ = n_in_;
  lead_in_us_ = lead_steps * grid_;
  lead_out_us_ = lead_in_us_;
  ld.T = us_to_s(lead_in_us_);
  for (std::size_t i = 0; i < 2; ++i) {
    ld.lo[i] = 1e300;
    ld.hi[i] = -1e300;
  }
  for (std::size_t j = 0; j < n_; ++j) {
    for (std::size_t i = 0; i < 2; ++i) {
      ld.lo[i] = std::fmin(ld.lo[i], s_[j].planned_deg[i]);
      ld.hi[i] = std::fmax(ld.hi[i], s_[j].planned_deg[i]);
    }
  }
  return ld;
}

// Secondary axis: where a lead-in from rest (or a lead-out to rest) outside the track would
// leave the soft limits -- elevation 0..90 with a pass that starts at 0 -- the axis waits at
// rest at the track's first point instead and catches up inside the track (a kLeadIn
// deviation, emission off), or slows down to rest at its last point (kLeadOut). Returns the
// leads with the secondary's end rates and range after that.
Result<Leads, PlanError> Planner::catch_up_secondary(Leads ld) {
  const AxisConfig& a1 = m_.axis(1);
  const double pre1 = s_[0].planned_deg[1] - ld.v0[1] * ld.T / 2;
  const double post1 = s_[n_ - 1].planned_deg[1] + ld.v1[1] * ld.T / 2;
  for (int end = 0; end < 2; ++end) {
    const double p = end == 0 ? pre1 : post1;
    if (p >= a1.min_deg && p <= a1.max_deg) continue;
    if (!catch_up(end == 1)) {  // either failure: the lead's limit is the error
      PlanError e = error_of(PlanErrorCode::kPositionLimit);
      e.axis = 1;
      e.value = p;
      e.limit = p < a1.min_deg ? a1.min_deg : a1.max_deg;
      e.limit_kind = p < a1.min_deg ? LimitKind::kBelowMin : LimitKind::kAboveMax;
      e.at = end == 0 ? rq_.track_start : rq_.track_end;
      return fail(e);
    }
    if (end == 0) {
      ld.v0[1] = 0;
    } else {
      ld.v1[1] = 0;
    }
  }
  ld.lo[1] = 1e300;
  ld.hi[1] = -1e300;
  for (std::size_t j = 0; j < n_; ++j) {
    ld.lo[1] = std::fmin(ld.lo[1], s_[j].planned_deg[1]);
    ld.hi[1] = std::fmax(ld.hi[1], s_[j].planned_deg[1]);
  }
  return ld;
}

// The k*360 shift that fits the primary's range and puts the pre-position nearest the current
// (or home) position. None: one rewind if the policy allows, else kNoShiftFits. The secondary's
// range must fit its limits as it is.
Result<Shift, PlanError> Planner::choose_turns(Leads ld) {
  const AxisConfig& ax0 = m_.axis(0);
  const AxisConfig& ax1 = m_.axis(1);
  const double cur0 = rq_.has_current_position ? rq_.current_axis_deg[0] : ax0.home_deg;
  std::size_t rewind_count = 0;
  auto turns = choose_primary_turns(ax0, ld.lo[0], ld.hi[0], ld.pre[0], cur0);
  if (!turns && set_.rewind == RewindPolicy::kOutsideEmission) {
    if (const auto rw = plan_rewind(ld.pre[0], ld.post[0])) {
      ld.post[0] = rw->post_deg;
      ld.lo[0] = rw->lo_deg;
      ld.hi[0] = rw->hi_deg;
      turns = choose_primary_turns(ax0, ld.lo[0], ld.hi[0], ld.pre[0], cur0);
      rewind_count = 1;
    }
  }
  if (!turns) {
    PlanError e = error_of(PlanErrorCode::kNoShiftFits);
    e.value = ld.lo[0];
    e.value2 = ld.hi[0];
    e.limit = ax0.max_deg - ax0.min_deg;
    e.at = rq_.track_start;
    return fail(e);
  }
  if (ld.lo[1] < ax1.min_deg || ld.hi[1] > ax1.max_deg) {
    PlanError e = error_of(PlanErrorCode::kPositionLimit);
    e.axis = 1;
    const bool below = ld.lo[1] < ax1.min_deg;
    e.value = below ? ld.lo[1] : ld.hi[1];
    e.limit = below ? ax1.min_deg : ax1.max_deg;
    e.limit_kind = below ? LimitKind::kBelowMin : LimitKind::kAboveMax;
    for (std::size_t j = 0; j < n_; ++j) {
      if (s_[j].planned_deg[1] == e.value) e.at = rq_.track_start + track_t_us(j);
    }
    return fail(e);
  }
  return Shift{ld, *turns, rewind_count};
}

// The shift applied: the pre-position (and the move to it) returned; the end rates and the
// planned trajectory in microsteps, the deviations in plan time (origin at the lead-in start)
// kept in the planner.
Preposition Planner::apply_shift(const Shift& sh) {
  const Leads& ld = sh.leads;
  const double shift = 360.0 * sh.turns;
  Preposition pp{};
  pp.turns = sh.turns;
  pp.rewind_count = sh.rewind_count;
  pp.primary_offset_deg = shift + (s_[0].planned_deg[0] - m_.inverse(s_[0].enu, 0).deg[0]);
  double cur[2];
  for (std::size_t i = 0; i < 2; ++i) {
    const AxisConfig& a = m_.axis(static_cast<int>(i));
    cur[i] = rq_.has_current_position ? rq_.current_axis_deg[i] : a.home_deg;
  }
  for (std::size_t i = 0; i < 2; ++i) {
    const double axis_shift = i == 0 ? shift : 0.0;
    const AxisConfig& a = m_.axis(static_cast<int>(i));
    pp.deg[i] = ld.pre[i] + axis_shift;
    pp.usteps[i] = round_usteps(usteps_from_deg(a, ld.pre[i] + axis_shift));
    pp.move_deg[i] = ld.pre[i] + axis_shift - cur[i];
    pp.approach[i] = ld.v0[i] >= 0 ? 1 : -1;
    v_start_[i] = usteps_from_deg(a, ld.v0[i]);
    v_end_[i] = usteps_from_deg(a, ld.v1[i]);
    for (std::size_t j = 0; j < n_; ++j) {
      s_[j].planned_usteps[i] = usteps_from_deg(a, s_[j].planned_deg[i] + axis_shift);
    }
  }
  double slew = 0;
  for (int i = 0; i < 2; ++i) {
    const AxisConfig& a = m_.axis(i);
    const double dx = std::fabs(pp.move_deg[i]);
    const double tv = a.max_rate_deg_s / a.max_accel_deg_s2;
    const double t = dx < a.max_rate_deg_s * tv ? 2 * std::sqrt(dx / a.max_accel_deg_s2)
                                                : dx / a.max_rate_deg_s + tv;
    slew = std::fmax(slew, t);
  }
  pp.slew_s = slew;
  for (std::size_t d = 0; d < dev_count_; ++d) {
    dev_[d].start_us += lead_in_us_;
    dev_[d].end_us += lead_in_us_;
  }
  return pp;
}

// Secondary axis at rest at the track's first point (clamped into the soft limits) until the
// track starts, then the profile that joins the track (position and rate) soonest while
// staying inside the limits; at_end: the mirror image, leaving the track to stop at its last
// point. Works in degrees (before the microstep conversion).
Result<void, CatchUpFailure> Planner::catch_up(bool at_end) {
  const AxisConfig& a = m_.axis(1);
  if (dev_count_ == kMaxDeviations || n_ < 3) return fail(CatchUpFailure::kNoRoom);
  auto clamp_lim = [&](double x) {
    return x < a.min_deg ? a.min_deg : (x > a.max_deg ? a.max_deg : x);
  };
  auto rate = [&](std::size_t k) {
    const std::size_t lo = k > 0 ? k - 1 : 0, hi = k + 1 < n_ ? k + 1 : n_ - 1;
    return (s_[hi].planned_deg[1] - s_[lo].planned_deg[1]) / (track_t_s(hi) - track_t_s(lo));
  };
  const std::size_t rest = at_end ? n_ - 1 : 0;
  const double xr = clamp_lim(s_[rest].planned_deg[1]);
  const std::size_t step = grid_points(kWindowStepUs, grid_);
  for (std::size_t w = step; w < n_ - 1; w += step) {
    const std::size_t j = at_end ? n_ - 1 - w : w;  // where the profile meets the track
    const double T = at_end ? track_t_s(n_ - 1) - track_t_s(j) : track_t_s(j);
    const auto solved =
        at_end
            ? detail::solve_profile(s_[j].planned_deg[1], rate(j), xr, 0.0, T, vmax_[1], amax_[1])
            : detail::solve_profile(xr, 0.0, s_[j].planned_deg[1], rate(j), T, vmax_[1], amax_[1]);
    if (!solved) continue;
    const detail::Profile& p = *solved;
    const detail::ProfileRange range = detail::profile_range(p);
    if (range.min_x < a.min_deg || range.max_x > a.max_deg) continue;
    const std::size_t k0 = at_end ? j : 0, k1 = at_end ? n_ - 1 : j;
    double need = 0;
    for (std::size_t k = k0; k <= k1; ++k) {
      need = std::fmax(need, std::fabs(rate(k)));
      const double t = at_end ? track_t_s(k) - track_t_s(j) : track_t_s(k);
      s_[k].planned_deg[1] = detail::profile_state(p, t).x;
    }
    Deviation& d = add_deviation(at_end ? DeviationKind::kLeadOut : DeviationKind::kLeadIn, 1, k0,
                                 k1);
    d.needed_rate_deg_s = need;
    return {};
  }
  return fail(CatchUpFailure::kNoneFits);
}

// RewindPolicy::kOutsideEmission: the primary's range does not fit the soft limits with any
// k*360 shift. One 360 deg rewind, against the track's drift, over [ia, ib]: a bang-coast-bang
// profile from the track's state at ia to the state 360 deg back at ib (the shortest feasible
// duration), the track after ib shifted by that turn. Candidates every kRewindStepUs; one fits when
// the whole primary range (lead-in/out included) then fits some k*360 shift. Preferred: a rewind
// where emission is blocked anyway (target below the minimum elevation or the mask, in the
// Sun cone, or in a forbidden interval, checked kRewindBlockChecksPerStep times per candidate
// step); otherwise the latest that fits (emission is off during every rewind: kNotTracking). Works
// in degrees, before the shift.
Result<RewindRange, RewindFailure> Planner::plan_rewind(double pre0, double post0) {
  const AxisConfig& a = m_.axis(0);
  if (dev_count_ == kMaxDeviations || n_ < 4) return fail(RewindFailure::kNoRoom);
  const double drift = s_[n_ - 1].planned_deg[0] - s_[0].planned_deg[0];
  const double turn = drift >= 0 ? -360.0 : 360.0;  // the rewind's displacement vs the track
  auto rate = [&](std::size_t k) {
    const std::size_t lo = k > 0 ? k - 1 : 0, hi = k + 1 < n_ ? k + 1 : n_ - 1;
    return (s_[hi].planned_deg[0] - s_[lo].planned_deg[0]) / (track_t_s(hi) - track_t_s(lo));
  };
  const std::size_t step = grid_points(kRewindStepUs, grid_);
  const double span = a.max_deg - a.min_deg;
  double pre_lo = pre0, pre_hi = pre0;  // range of the primary before the candidate start
  bool found = false, found_blocked = false;
  std::size_t best_a = 0, best_b = 0;
  detail::Profile best_p{};
  for (std::size_t ia = 0; ia + 1 < n_; ++ia) {
    pre_lo = std::fmin(pre_lo, s_[ia].planned_deg[0]);
    pre_hi = std::fmax(pre_hi, s_[ia].planned_deg[0]);
    if (ia % step != 0) continue;
    // The shortest rewind from ia.
    detail::Profile p{};
    std::size_t ib = ia;
    bool ok = false;
    for (ib = ia + step; ib < n_; ib += step) {
      const auto solved = detail::solve_profile(s_[ia].planned_deg[0], rate(ia),
                                                s_[ib].planned_deg[0] + turn, rate(ib),
                                                track_t_s(ib) - track_t_s(ia), vmax_[0], amax_[0]);
      if (solved) {
        p = *solved;
        ok = true;
        break;
      }
    }
    if (!ok) break;  // later starts have even less time
    const detail::ProfileRange range = detail::profile_range(p);
    double lo = std::fmin(pre_lo, range.min_x);
    double hi = std::fmax(pre_hi, range.max_x);
    for (std::size_t k = ib; k < n_; ++k) {
      lo = std::fmin(lo, s_[k].planned_deg[0] + turn);
      hi = std::fmax(hi, s_[k].planned_deg[0] + turn);
    }
    lo = std::fmin(lo, post0 + turn);
    hi = std::fmax(hi, post0 + turn);
    if (hi - lo > span) continue;
    const TurnRange turns = fitting_turns(a, lo, hi);
    if (turns.lo > turns.hi) continue;
    bool blocked = true;
    for (std::size_t k = ia; k <= ib && blocked;
         k += step / kRewindBlockChecksPerStep > 0 ? step / kRewindBlockChecksPerStep : 1) {
      blocked = block_at(rq_.track_start + track_t_us(k), s_[k].enu, s_[k].enu, 0.0).block !=
                EmissionBlock::kNone;
    }
    if (found_blocked && !blocked) continue;
    found = true;
    found_blocked = found_blocked || blocked;
    best_a = ia;
    best_b = ib;
    best_p = p;
  }
  if (!found) return fail(RewindFailure::kNoneFits);
  double need = 0;
  for (std::size_t k = best_a; k < n_; ++k) {
    if (k <= best_b) {
      need = std::fmax(need, std::fabs(rate(k)));
      s_[k].planned_deg[0] = detail::profile_state(best_p, track_t_s(k) - track_t_s(best_a)).x;
    } else {
      s_[k].planned_deg[0] += turn;
    }
  }
  const double post = post0 + turn;
  double lo = pre0, hi = pre0;
  for (std::size_t k = 0; k < n_; ++k) {
    lo = std::fmin(lo, s_[k].planned_deg[0]);
    hi = std::fmax(hi, s_[k].planned_deg[0]);
  }
  Deviation& d = add_deviation(DeviationKind::kRewind, 0, best_a, best_b);
  d.needed_rate_deg_s = need;
  return RewindRange{post, std::fmin(lo, post), std::fmax(hi, post)};
}

}  // namespace lazo::planner_impl

namespace lazo {

const char* to_string(ShiftError e) {
  switch (e) {
    case ShiftError::kNoneFits: return "no k*360 shift fits the primary's range in its limits";
  }
  return "unknown shift error";
}

Result<std::int32_t, ShiftError> choose_primary_turns(const AxisConfig& primary, double lo_deg,
                                                      double hi_deg, double from_deg,
                                                      double park_deg) {
  const planner_impl::TurnRange fit = planner_impl::fitting_turns(primary, lo_deg, hi_deg);
  const auto k_lo = static_cast<std::int32_t>(fit.lo);
  const auto k_hi = static_cast<std::int32_t>(fit.hi);
  if (k_lo > k_hi) return fail(ShiftError::kNoneFits);
  std::int32_t best = k_lo;
  for (std::int32_t k = k_lo; k <= k_hi; ++k) {
    if (std::fabs(from_deg + 360.0 * k - park_deg) <
        std::fabs(from_deg + 360.0 * best - park_deg)) {
      best = k;
    }
  }
  return best;
}

}  // namespace lazo
