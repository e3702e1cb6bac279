// The planner proper (planner.hpp): the request checks, the order of the steps, step 1 (the
// track sampled on the grid) and the reference rule's numbers; the other steps are in
// planner_keyholes.cpp, planner_shift.cpp, planner_backlash.cpp, planner_keyframes.cpp and
// planner_emission.cpp (planner_impl.hpp lists them).
//
// Deliberate simplifications of this version:
//  - RewindPolicy::kOutsideEmission plans at most one rewind;
//  - the secondary axis is smoothed alone (primary on the track), not jointly with the
//    primary for the smallest pointing error.
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "lazo/plan/planner.hpp"
#include "planner_impl.hpp"

namespace lazo {

namespace planner_impl {

namespace {

// plan_pass: the grid step's range (the dense grid of every check, 1 ms .. 100 ms).
constexpr std::int64_t kMinGridStepUs = 1'000;
constexpr std::int64_t kMaxGridStepUs = 100'000;
// A plan whose stored keyframes fail verification (a profile corner rounded into a Hermite
// segment) is redone with the violated margin scaled by limit / value and this factor, at most
// this many times: the first retry fixes it in practice, five bound the work.
constexpr double kMarginRetryFactor = 0.97;
constexpr int kMaxMarginRetries = 5;
// The direct track starts on the mount's first solution (a flip may end it on the second).
constexpr int kStartSolution = 0;

}  // namespace

Deviation& Planner::add_deviation(DeviationKind kind, int axis, std::size_t ka, std::size_t kb) {
  Deviation& d = dev_[dev_count_++];
  d = Deviation{};
  d.kind = kind;
  d.axis = static_cast<std::uint8_t>(axis);
  d.start_us = track_t_us(ka);
  d.end_us = track_t_us(kb);
  d.start = rq_.track_start + d.start_us;
  d.end = rq_.track_start + d.end_us;
  return d;
}

Result<void, PlanError> Planner::check_buffers_and_safety() {
  if (n_ > buf_.scratch_capacity || s_ == nullptr) {
    PlanError e = error_of(PlanErrorCode::kScratchCapacity);
    e.needed = n_;
    return fail(e);
  }
  if (buf_.keyframes == nullptr || buf_.keyframe_capacity < 2) {
    PlanError e = error_of(PlanErrorCode::kKeyframeCapacity);
    e.needed = 2;
    return fail(e);
  }
  const SafetySettings& sf = rq_.safety;
  if (sf.sun_exclusion_deg > 0) {
    if (sf.station == nullptr) {
      PlanError e = error_of(PlanErrorCode::kInvalidSafety);
      e.value = sf.sun_exclusion_deg;
      return fail(e);
    }
    station_ = *sf.station;
  }
  for (std::size_t i = 0; i + 1 < sf.horizon.count; ++i) {
    if (!(sf.horizon.az_deg[i] < sf.horizon.az_deg[i + 1])) {
      PlanError e = error_of(PlanErrorCode::kInvalidSafety);
      e.value = sf.horizon.az_deg[i + 1];
      return fail(e);
    }
  }
  for (std::size_t i = 0; i < sf.forbidden_count; ++i) {
    if (!(sf.forbidden[i].start < sf.forbidden[i].end)) {
      PlanError e = error_of(PlanErrorCode::kInvalidSafety);
      e.at = sf.forbidden[i].start;
      return fail(e);
    }
  }
  return {};
}

// Step 1: the target direction at every grid point.
Result<void, PlanError> Planner::sample_track() {
  for (std::size_t k = 0; k < n_; ++k) {
    const Instant t = rq_.track_start + track_t_us(k);
    const auto v = rq_.track(t);
    if (!v || !(norm(*v) > 0)) {
      PlanError e = error_of(PlanErrorCode::kTrack);
      e.at = t;
      return fail(e);
    }
    s_[k].enu = unit(*v);
  }
  return {};
}

// The reference design's rule and the largest axis motion of the direct track between two
// grid points at its step and at compare_step_us (the rest of the report: steps 6 and 8).
SamplingReport Planner::reference_rule() const {
  SamplingReport sr{};
  for (int ax = 0; ax < 2; ++ax) sr.theta_mec_deg[ax] = m_.axis(ax).deg_per_microstep();
  const double theta = std::fmin(sr.theta_mec_deg[0], sr.theta_mec_deg[1]);
  sr.reference_rule_step_s = (kReferenceRuleDtS / kReferenceRuleDthetaDeg) * theta;
  sr.compare_step_s = us_to_s(set_.compare_step_us);
  const double steps_s[2] = {sr.reference_rule_step_s, sr.compare_step_s};
  double* outs[2] = {sr.reference_rule_dtheta_max_deg, sr.compare_dtheta_max_deg};
  for (int w = 0; w < 2; ++w) {
    auto lag = static_cast<std::size_t>(std::nearbyint(steps_s[w] / us_to_s(grid_)));
    if (lag == 0) lag = 1;
    for (int ax = 0; ax < 2; ++ax) {
      double mx = 0;
      for (std::size_t k = 0; k + lag < n_; ++k) {
        mx = std::fmax(mx, std::fabs(s_[k + lag].ref_deg[ax] - s_[k].ref_deg[ax]));
      }
      outs[w][ax] = mx;
    }
  }
  return sr;
}

// The axes' usage with what the direct track (of the solution it ends on) asks of each axis.
AxisUsages Planner::with_direct_peaks(AxisUsages u) const {
  for (std::size_t i = 0; i < 2; ++i) {
    double pr = 0, pa = 0;
    for (std::size_t j = 1; j + 1 < n_; ++j) {
      pr = std::fmax(pr, std::fabs(ref_rate(j, static_cast<int>(i))));
      pa = std::fmax(pa, std::fabs(ref_accel(j, static_cast<int>(i))));
    }
    u.axis[i].direct_peak_rate_deg_s = pr;
    u.axis[i].direct_peak_accel_deg_s2 = pa;
  }
  return u;
}

// Steps 6-8: keyframes, verification, replay, emission; `rule`: step 2's part of the sampling
// report.
Result<Finished, PlanError> Planner::finish(const SamplingReport& rule) {
  auto sampling = place_keyframes(rule);
  if (!sampling) return fail(sampling.error());
  auto usage = verify();
  if (!usage) {
    PlanError e = usage.error();
    e.at = plan_start();
    return fail(e);
  }
  Finished f{};
  f.usage = with_direct_peaks(*usage);
  f.sampling = *sampling;
  f.sampling.max_tracking_error_deg = replay();
  for (std::size_t d = 0; d < dev_count_; ++d) {
    if (dev_[d].max_error_deg > set_.max_keyhole_error_deg) {
      PlanError ke = error_of(PlanErrorCode::kKeyholeError);
      ke.value = dev_[d].max_error_deg;
      ke.limit = set_.max_keyhole_error_deg;
      ke.at = dev_[d].start;
      return fail(ke);
    }
  }
  const auto emission_report = emission();
  if (!emission_report) return fail(emission_report.error());
  f.emission = *emission_report;
  return f;
}

// The PlanResult of the steps' parts, the keyframes and the deviations the planner holds.
PlanResult Planner::result(int end_solution, const Preposition& pp, const Finished& f) const {
  PlanResult r{};
  r.start = plan_start();
  r.track_start = rq_.track_start;
  r.track_end = rq_.track_end;
  r.track_start_us = lead_in_us_;
  r.track_end_us = lead_in_us_ + dur_;
  r.end_us = buf_.keyframes[kf_count_ - 1].t_us;
  r.keyframe_count = kf_count_;
  r.window_count = f.emission.windows;
  r.start_solution = kStartSolution;
  r.end_solution = end_solution;
  r.turns = pp.turns;
  r.primary_offset_deg = pp.primary_offset_deg;
  for (std::size_t i = 0; i < 2; ++i) {
    r.preposition_deg[i] = pp.deg[i];
    r.preposition_usteps[i] = pp.usteps[i];
    r.preposition_move_deg[i] = pp.move_deg[i];
    r.preposition_approach[i] = pp.approach[i];
    r.axis[i] = f.usage.axis[i];
  }
  r.preposition_slew_s = pp.slew_s;
  r.deviation_count = dev_count_;
  for (std::size_t d = 0; d < dev_count_; ++d) r.deviations[d] = dev_[d];
  r.rewind_count = pp.rewind_count;
  r.sampling = f.sampling;
  r.emission = f.emission;
  return r;
}

Result<PlanResult, PlanError> Planner::run() {
  grid_ = set_.grid_step_us;
  dur_ = rq_.track_end - rq_.track_start;
  s_ = buf_.scratch;
  n_ = plan_scratch_count(rq_.track_start, rq_.track_end, grid_);
  if (auto ok = check_buffers_and_safety(); !ok) return fail(ok.error());
  for (int ax = 0; ax < 2; ++ax) {
    const auto i = static_cast<std::size_t>(ax);
    vmax_[i] = m_.axis(ax).max_rate_deg_s * set_.rate_margin;
    amax_[i] = m_.axis(ax).max_accel_deg_s2 * set_.accel_margin;
  }
  // 1. Sample the track.
  if (auto ok = sample_track(); !ok) return fail(ok.error());
  // 2. The direct track on the first solution (the reference rule's numbers from it), then
  // its keyholes replaced; the solution the track ends on.
  unwrap_from(0, kStartSolution, m_.inverse(s_[0].enu, kStartSolution).deg[0]);
  const SamplingReport rule = reference_rule();
  const auto end_solution = replace_keyholes(kStartSolution);
  if (!end_solution) return fail(end_solution.error());
  // 3-4. Lead-in / lead-out from and to rest, the k*360 shift of the primary, microsteps.
  const auto shifted = lead_and_shift();
  if (!shifted) return fail(shifted.error());
  // 5. Backlash: the take-up at every reversal (the pre-position moves by the first offset).
  find_reversals();
  const Preposition pp = compensate_preposition(*shifted);
  // 6-8. Keyframes, verification, replay, emission.
  const auto finished = finish(rule);
  if (!finished) return fail(finished.error());
  return result(*end_solution, pp, *finished);
}

}  // namespace planner_impl

Result<PlanResult, PlanError> plan_pass(const PlanRequest& request, const PlanBuffers& buffers) {
  using planner_impl::error_of;
  using planner_impl::us_to_s;
  const PlannerSettings& s = request.settings;
  auto bad_setting = [](double v) {
    PlanError e = error_of(PlanErrorCode::kInvalidSettings);
    e.value = v;
    return e;
  };
  if (s.grid_step_us < planner_impl::kMinGridStepUs ||
      s.grid_step_us > planner_impl::kMaxGridStepUs) {
    return fail(bad_setting(static_cast<double>(s.grid_step_us)));
  }
  if (!(s.rate_margin >= 0.5 && s.rate_margin <= 1.0)) return fail(bad_setting(s.rate_margin));
  if (!(s.accel_margin >= 0.5 && s.accel_margin <= 1.0)) return fail(bad_setting(s.accel_margin));
  if (!(s.error_bound_usteps > 0 && s.error_bound_usteps <= 100)) {
    return fail(bad_setting(s.error_bound_usteps));
  }
  if (s.fixed_step_us < s.grid_step_us || s.max_keyframe_step_us < s.grid_step_us) {
    return fail(bad_setting(static_cast<double>(s.fixed_step_us)));
  }
  if (s.replay_step_us <= 0 || s.compare_step_us <= 0 || s.min_lead_in_us < 0) {
    return fail(bad_setting(static_cast<double>(s.replay_step_us)));
  }
  if (request.track.fn == nullptr || request.track_end - request.track_start < 2 * s.grid_step_us) {
    PlanError e = error_of(PlanErrorCode::kInvalidRequest);
    e.value = us_to_s(request.track_end - request.track_start);
    return fail(e);
  }
  const auto m = MountModel::create(request.mount, request.station_lat_deg);
  if (!m) {
    PlanError e = error_of(PlanErrorCode::kInvalidMount);
    e.mount = m.error();
    return fail(e);
  }
  // The stored (Hermite) plan can exceed the planning limits where the planned trajectory
  // switches acceleration (profile corners); verification catches it and the plan is redone
  // with tighter planning margins. A violating plan is never returned.
  PlanRequest rq = request;
  for (int attempt = 0;; ++attempt) {
    planner_impl::Planner p(rq, buffers, *m);
    auto r = p.run();
    if (r || r.error().code != PlanErrorCode::kVerification ||
        attempt == planner_impl::kMaxMarginRetries ||
        (r.error().limit_kind != LimitKind::kAccel && r.error().limit_kind != LimitKind::kRate)) {
      return r;
    }
    const double f = r.error().limit / r.error().value * planner_impl::kMarginRetryFactor;
    if (r.error().limit_kind == LimitKind::kAccel) {
      rq.settings.accel_margin *= f;
    } else {
      rq.settings.rate_margin *= f;
    }
  }
}

}  // namespace lazo
