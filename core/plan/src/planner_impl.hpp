// The host planner's internals (planner.hpp), shared by its step files:
//   planner.cpp           plan_pass, the order of the steps (Planner::run) and the PlanResult
//                         of their parts, the request checks, step 1 (sampling) and the
//                         reference rule's numbers
//   planner_keyholes.cpp  step 2: the direct track, keyhole corner cuts, flips, secondary
//                         smoothing
//   planner_shift.cpp     steps 3-4: lead-in/out, the secondary's catch-up, the k*360 shift,
//                         the rewind, the pre-position
//   planner_backlash.cpp  step 5: reversals, the backlash offset, the load replay
//   planner_keyframes.cpp steps 6-7: the virtual grid, keyframe placement, verification
//   planner_emission.cpp  step 8: replay, emission blocks and windows
// Private to core/src: not installed, not included by anything outside the planner.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "lazo/mount/mount.hpp"
#include "lazo/plan/planner.hpp"

namespace lazo::planner_impl {

inline constexpr std::size_t kNoIndex = static_cast<std::size_t>(-1);

// ---- Tuning constants (units in the names) ------------------------------------------------------

// Windows around a keyhole (corner cut, flip, secondary smoothing) and the secondary's
// catch-up junction move by this much per try: a tenth of a second of track changes the
// window's error by far less than the limits it fixes, and keeps a search to ~1,000 profiles.
inline constexpr std::int64_t kWindowStepUs = 100'000;
// At most this many window steps on each side of a keyhole (120 s at 0.1 s): a LEO keyhole
// lasts seconds; a window of minutes would no longer be a local correction.
inline constexpr std::size_t kMaxWindowSteps = 1200;
// After the first feasible window, this many wider ones (6 s at 0.1 s) are tried for a smaller
// error: the error falls while the profile gains time, then grows again as the window leaves
// the keyhole, so a few seconds past the first fit find the minimum.
inline constexpr std::size_t kExtraWindowSteps = 60;
// Violations of the planning limits closer than this join one keyhole interval (the rate peak
// and its acceleration shoulders on either side of a culmination are one keyhole).
inline constexpr std::int64_t kViolationJoinGapUs = 2'000'000;
// A flip's secondary must end on the other solution's track to within this (numerical noise
// of best_secondary_deg, far below a microstep).
inline constexpr double kFlipLandingToleranceDeg = 1e-6;
// Rewind candidates start every 0.5 s (a rewind takes tens of seconds at LEO limits) ...
inline constexpr std::int64_t kRewindStepUs = 500'000;
// ... and whether emission is blocked anyway during a candidate is checked this many times per
// candidate step (every 0.1 s).
inline constexpr std::size_t kRewindBlockChecksPerStep = 5;
// Slack of the k*360 fit against the soft limits (a range touching a limit fits).
inline constexpr double kTurnFitSlack = 1e-12;
// The reference design's keyframe rule: dt = (200 ms / 0.05 deg) * theta_mec, reported beside
// the plan for comparison (SamplingReport).
inline constexpr double kReferenceRuleDtS = 0.2;
inline constexpr double kReferenceRuleDthetaDeg = 0.05;
// The backlash take-up (smoothstep over a reversal) uses at most this fraction of each axis's
// planning rate and acceleration, leaving the rest to the track it is added to.
inline constexpr double kTakeUpLimitFraction = 0.5;
// Reversals of the load trajectory: a turn of less than this (microsteps) is noise.
inline constexpr double kReversalHysteresisUsteps = 0.25;
// At most this many reversals per axis get a take-up (a LEO pass has a handful).
inline constexpr std::size_t kMaxReversals = 32;
// The load replay follows the motor in steps of at most 1 ms: the play model needs the path
// where the motor turns, not only the end point.
inline constexpr std::int64_t kLoadFollowStepUs = 1'000;
// A knot whose rounding to the format's position grid uses more than half the error bound is
// moved back by up to this many grid points to one that rounds better (bounds < 1/128 ustep).
inline constexpr std::size_t kKnotRoundingSearchPoints = 24;

// ---- Small helpers ------------------------------------------------------------------------------

inline Vec3 unit(Vec3 v) {
  const double n = norm(v);
  return n > 0 ? (1.0 / n) * v : v;
}
inline double sep_deg(Vec3 a, Vec3 b) { return angle_between_rad(a, b) * kRadToDeg; }
inline double nearest_turn(double deg, double near_deg) {
  return deg + 360.0 * std::nearbyint((near_deg - deg) / 360.0);
}
inline double us_to_s(std::int64_t us) { return static_cast<double>(us) * 1e-6; }
// Grid points per `us` of track at grid step `grid_us`, at least 1.
inline std::size_t grid_points(std::int64_t us, std::int64_t grid_us) {
  return static_cast<std::size_t>(us / grid_us > 0 ? us / grid_us : 1);
}

inline PlanError error_of(PlanErrorCode c) {
  PlanError e{};
  e.code = c;
  return e;
}

// The k of every k*360 shift that puts [lo, hi] inside [min, max] of an axis (lo > hi: none).
struct TurnRange {
  double lo;
  double hi;
};
inline TurnRange fitting_turns(const AxisConfig& a, double lo_deg, double hi_deg) {
  return TurnRange{std::ceil((a.min_deg - lo_deg) / 360.0 - kTurnFitSlack),
                   std::floor((a.max_deg - hi_deg) / 360.0 + kTurnFitSlack)};
}

struct Cut {
  bool found = false;
  std::size_t ia = 0, ib = 0;
  bool flip = false;
  detail::Profile profile{};
  double max_error_deg = 0;
};

// Why a corner cut over [ia, ib] does not work: no primary profile joins the ends in the time,
// the secondary would exceed its rate or acceleration limit, or it would not land on the track.
enum class CutRejection : std::uint8_t { kNoProfile, kSecondaryRate, kSecondaryAccel, kLanding };
const char* to_string(CutRejection r);

// The primary's range after a rewind: its end position (post-track) and the whole range.
struct RewindRange {
  double post_deg;
  double lo_deg;
  double hi_deg;
};
// Why no rewind was planned: the deviation table is full or the track too short, or no
// candidate fits the soft limits.
enum class RewindFailure : std::uint8_t { kNoRoom, kNoneFits };
const char* to_string(RewindFailure f);
// Why the secondary cannot wait at rest and catch up with the track (catch_up): the deviation
// table is full or the track too short, or no profile stays inside the soft limits.
enum class CatchUpFailure : std::uint8_t { kNoRoom, kNoneFits };
const char* to_string(CatchUpFailure f);

// Where the direct track first needs more than the planning limits: [k1, k2] on `axis`, with
// the peaks it needs there.
struct Violation {
  std::size_t k1;
  std::size_t k2;
  int axis;
  double need_rate;
  double need_accel;
};

// Steps 3-4 in degrees: rates at the track's ends, the lead length, the planned ranges and the
// rest points before the lead-in and after the lead-out.
struct Leads {
  double v0[2];
  double v1[2];
  double T;
  double lo[2];
  double hi[2];
  double pre[2];
  double post[2];
};

// Step 3's choice: the k of the k*360 shift, the leads with the primary's range after a rewind,
// and how many rewinds that took (0 or 1).
struct Shift {
  Leads leads;
  std::int32_t turns;
  std::size_t rewind_count;
};

// Steps 3-5's part of the PlanResult: the shift and the rest point the plan starts from (the
// PlanResult fields of the same names, preposition_ dropped).
struct Preposition {
  std::int32_t turns;
  double primary_offset_deg;
  double deg[2];
  std::int32_t usteps[2];
  double move_deg[2];
  double slew_s;
  int approach[2];
  std::size_t rewind_count;
};

// Step 7's part: what the stored plan uses of each axis.
struct AxisUsages {
  AxisUsage axis[2];
};

// Steps 6-8's part: the reports of the keyframes, the axes and the emission windows.
struct Finished {
  SamplingReport sampling;
  AxisUsages usage;
  EmissionReport emission;
};

// The backlash offset of an axis at a plan time (microsteps) and its rate (microsteps/s).
struct BacklashOffset {
  double usteps;
  double rate;
};

class Planner {
 public:
  Planner(const PlanRequest& rq, const PlanBuffers& buf, const MountModel& m)
      : rq_(rq), buf_(buf), m_(m), set_(rq.settings) {}

  Result<PlanResult, PlanError> run();

 private:
  // planner.cpp: checks and step 1.
  Result<void, PlanError> check_buffers_and_safety();
  Result<void, PlanError> sample_track();
  [[nodiscard]] SamplingReport reference_rule() const;
  [[nodiscard]] AxisUsages with_direct_peaks(AxisUsages u) const;
  Result<Finished, PlanError> finish(const SamplingReport& rule);
  [[nodiscard]] PlanResult result(int end_solution, const Preposition& pp, const Finished& f) const;
  // The instant of plan time 0 (the lead-in start; known after step 4).
  [[nodiscard]] Instant plan_start() const { return rq_.track_start - lead_in_us_; }
  // Track grid.
  [[nodiscard]] std::int64_t track_t_us(std::size_t k) const {
    const std::int64_t t = static_cast<std::int64_t>(k) * grid_;
    return t < dur_ ? t : dur_;
  }
  [[nodiscard]] double track_t_s(std::size_t k) const { return us_to_s(track_t_us(k)); }
  // A new deviation over track points [ka, kb] (track time; plan time added after the lead-in).
  Deviation& add_deviation(DeviationKind kind, int axis, std::size_t ka, std::size_t kb);
  // planner_keyholes.cpp: step 2.
  void unwrap_from(std::size_t k0, int branch, double first_primary_deg);
  [[nodiscard]] double ref_rate(std::size_t k, int axis) const;
  [[nodiscard]] double ref_accel(std::size_t k, int axis) const;
  [[nodiscard]] bool violates(std::size_t k, int axis) const;
  [[nodiscard]] Violation violation_at(std::size_t k1) const;
  [[nodiscard]] PlanError keyhole_error(const Violation& v) const;
  Result<int, PlanError> replace_keyholes(int branch);
  Result<std::size_t, PlanError> smooth_secondary(const Violation& v, std::size_t lo_allowed);
  Result<Cut, PlanError> cut_keyhole(const Violation& v, std::size_t lo_allowed, int branch);
  Cut search_cut(std::size_t lo_allowed, std::size_t k1, std::size_t k2, int branch, bool flip);
  Result<Cut, CutRejection> evaluate_cut(std::size_t ia, std::size_t ib, int branch, bool flip);
  void apply_cut(const Cut& c, int branch);
  // planner_shift.cpp: steps 3-4.
  Result<Preposition, PlanError> lead_and_shift();
  Leads size_leads();
  Result<Leads, PlanError> catch_up_secondary(Leads ld);
  Result<Shift, PlanError> choose_turns(Leads ld);
  Preposition apply_shift(const Shift& sh);
  Result<void, CatchUpFailure> catch_up(bool at_end);
  Result<RewindRange, RewindFailure> plan_rewind(double pre0, double post0);
  // planner_keyframes.cpp: virtual grid over lead-in, track and lead-out, in microsteps of
  // the shifted plan.
  [[nodiscard]] std::size_t grid_count() const { return n_in_ + n_ + n_out_; }
  [[nodiscard]] std::int64_t g_time_us(std::size_t g) const;
  [[nodiscard]] double g_pos_raw(std::size_t g, int axis) const;
  [[nodiscard]] double g_rate_raw(std::size_t g, int axis) const;
  // The planned motor trajectory: the load's (raw) plus the backlash offset.
  [[nodiscard]] double g_pos(std::size_t g, int axis) const {
    return g_pos_raw(g, axis) + backlash_offset(axis, g_time_us(g)).usteps;
  }
  [[nodiscard]] double g_rate(std::size_t g, int axis) const {
    return g_rate_raw(g, axis) + backlash_offset(axis, g_time_us(g)).rate;
  }
  // planner_backlash.cpp: step 5.
  void find_reversals();
  [[nodiscard]] Preposition compensate_preposition(Preposition pp) const;
  [[nodiscard]] BacklashOffset backlash_offset(int axis, std::int64_t t_us) const;
  // The load's axis angles at plan time t_us, replayed from the stored keyframes through the
  // backlash model; calls must come in increasing t_us (after reset_load()).
  void reset_load();
  AxisAngles load_deg(std::int64_t t_us);
  // planner_keyframes.cpp: steps 6-7.
  [[nodiscard]] bool segment_ok(std::size_t a, std::size_t b, double bound) const;
  [[nodiscard]] double knot_rounding(std::size_t g) const;
  [[nodiscard]] std::size_t next_adaptive_knot(std::size_t a, double bound) const;
  Result<SamplingReport, PlanError> place_keyframes(SamplingReport sr);
  Result<AxisUsages, PlanError> verify() const;
  // planner_emission.cpp: step 8.
  double replay();
  Result<EmissionReport, PlanError> emission();
  // What blocks emission at t (kNone: nothing) and the Sun's separation from the beam or the
  // target, whichever is nearer (180 when the Sun is not checked or a forbidden interval
  // decides first).
  struct BlockCheck {
    EmissionBlock block;
    double sun_sep_deg;
  };
  BlockCheck block_at(Instant t, Vec3 beam, Vec3 target, double guard_deg) const;

  const PlanRequest& rq_;
  const PlanBuffers& buf_;
  MountModel m_;
  PlannerSettings set_;
  PlanScratch* s_ = nullptr;
  std::size_t n_ = 0;
  std::int64_t grid_ = 0;
  std::int64_t dur_ = 0;
  double vmax_[2]{}, amax_[2]{};  // planning limits (margins applied), deg/s, deg/s^2
  std::size_t n_in_ = 0, n_out_ = 0;
  std::int64_t lead_in_us_ = 0, lead_out_us_ = 0;
  double v_start_[2]{}, v_end_[2]{};  // usteps/s at the track start / end
  Deviation dev_[kMaxDeviations]{};
  std::size_t dev_count_ = 0;
  std::size_t kf_count_ = 0;  // keyframes stored in buf_.keyframes (step 6)
  StationFrame station_{};
  // Backlash: per axis the play (microsteps), the first direction of motion, and the
  // reversals of the load trajectory with the take-up transition that starts at each.
  struct Reversal {
    std::int64_t start_us;
    int dir;  // direction of motion after it
  };
  double play_[2]{};
  int dir0_[2] = {1, 1};
  bool compensate_[2]{};
  std::int64_t take_up_us_[2]{};
  Reversal rev_[2][kMaxReversals]{};
  std::size_t rev_count_[2]{};
  std::uint32_t reversals_seen_[2]{};
  BacklashLoad load_[2]{};
  std::int64_t load_t_us_ = 0;
};

}  // namespace lazo::planner_impl
