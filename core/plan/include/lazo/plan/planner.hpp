// From a pass to a plan: trajectory planning for a two-axis mount (docs/mounts.md).
//
// Input: a pointing track -- the ENU unit vector the beam must point along at each instant of
// [track_start, track_end] -- as any callable of time (TrackFunction; the host feeds SGP4 +
// frames + refraction + point-ahead) or as an array of samples (SampledTrack). Output: keyframes
// (absolute microsteps and microsteps/s, joined by cubic Hermite interpolation as in
// plan_format.hpp) in a caller buffer, emission windows, and a report of every decision.
//
// What the planner does, in order:
//  1. Samples the track on a dense grid (PlannerSettings::grid_step_us, default 10 ms) into the
//     caller's scratch buffer and solves the mount's inverse kinematics, unwrapping the primary
//     axis over the whole pass.
//  2. For each configuration the mount allows (normal / second solution = flip), finds where the
//     direct track needs more than the planning limits (rate_margin, accel_margin times each
//     axis limit) -- a keyhole -- and replaces that interval by the feasible trajectory of
//     smallest maximum pointing error it finds: a bang-coast-bang profile of the primary axis
//     between two states of the track (optionally ending on the other solution: the flip), with
//     the secondary axis at the angle that brings the beam closest to the target (the best a
//     mount can do with its primary held at a given angle). Where the secondary alone exceeds
//     its planning limits it is smoothed the same way on its own: the window around the
//     violation whose bang-coast-bang profile between the track's states is feasible and errs
//     least, the primary on the track (kAxisLimit, axis 1).
//  3. Chooses the k*360 shift of the primary that fits the soft limits and minimises the
//     pre-positioning move from the current (or home) position; when no shift fits, refuses
//     (RewindPolicy::kRefuse, default) or plans one 360 deg rewind -- where emission is blocked
//     anyway if such a time fits, else the latest that fits (just before the track crosses the
//     limit) -- and keeps emission off during it (kOutsideEmission; docs/mounts.md).
//  4. Adds a lead-in from rest at the pre-position point and a lead-out to rest (constant
//     acceleration, or -- secondary axis -- a catch-up inside the track where a lead-in would
//     leave the soft limits: kLeadIn / kLeadOut deviations, emission off).
//  5. Compensates backlash (motor offset of +-backlash/2 switched smoothly at each reversal).
//  6. Places keyframes: adaptive (default) so that the STORED plan -- positions and rates
//     rounded to the native format's 1/256-microstep grids -- stays within error_bound_usteps
//     (default 1/4 microstep) of the planned trajectory at every grid point, or at a fixed step.
//  7. Verifies the stored keyframes exactly (per-segment extrema of position, rate and
//     acceleration against the full axis limits): a plan that would violate is never returned.
//  8. Replays the stored keyframes (replay_step_us, default 1 ms) against the track and reports
//     the pointing error of every deviation, then computes the emission windows: emission is on
//     only where the beam and the target are outside the Sun exclusion cone, above the minimum
//     emission elevation and the horizon mask, outside the forbidden UTC intervals, and not in a
//     rewind or lead-in/out. Requested windows that violate any of this are refused.
//
// Freestanding: no heap, no exceptions, no I/O. Errors are values that say which axis, which
// instant, which limit and by how much.
#pragma once

#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "lazo/base/result.hpp"
#include "lazo/mount/mount.hpp"
#include "lazo/plan/plan.hpp"
#include "lazo/sky/frames.hpp"
#include "lazo/time/instant.hpp"

namespace lazo {

// ---- Tracks -----------------------------------------------------------------------------------

// Why a track has no direction at an instant.
enum class TrackGap : std::uint8_t {
  kOutside,  // outside the track's span (a SampledTrack before its first or after its last sample)
  kUnavailable,  // the source has none there (SGP4 failed; a degenerate sample)
};
const char* to_string(TrackGap g);

// The direction to point at instant t, as an ENU vector (any length > 0), or why there is none.
struct TrackFunction {
  Result<Vec3, TrackGap> (*fn)(void* ctx, Instant t) = nullptr;
  void* ctx = nullptr;
  Result<Vec3, TrackGap> operator()(Instant t) const {
    if (fn == nullptr) return fail(TrackGap::kUnavailable);
    return fn(ctx, t);
  }
};

// Wraps any callable Result<Vec3, TrackGap>(Instant) (which must outlive the TrackFunction).
// (clang-format 14 would join the requires-clause and the declaration into one line.)
// clang-format off
template <class F>
  requires std::is_invocable_r_v<Result<Vec3, TrackGap>, F&, Instant>
TrackFunction track_function(F& f) {
  // clang-format on
  return TrackFunction{[](void* ctx, Instant t) -> Result<Vec3, TrackGap> {
                         return (*static_cast<F*>(ctx))(t);
                       },
                       static_cast<void*>(&f)};
}

// A track given as samples at strictly increasing instants, as ENU vectors (enu != nullptr) or
// as azimuth/elevation in degrees. Between samples: cubic Hermite interpolation of the unit
// vector with three-point tangents, renormalised (for LEO samples 1 s apart the interpolation
// error is ~1e-6 deg). Outside [t[0], t[count-1]] the track is not available.
struct SampledTrack {
  const Instant* t = nullptr;
  const Vec3* enu = nullptr;
  const double* az_deg = nullptr;
  const double* el_deg = nullptr;
  std::size_t count = 0;
  Result<Vec3, TrackGap> operator()(Instant at) const;
};

// ---- Settings -----------------------------------------------------------------------------------

enum class SamplingMode : std::uint8_t {
  kAdaptive,  // keyframes where needed for error_bound_usteps
  kFixed,     // a keyframe every fixed_step_us (and at the ends)
};
enum class RewindPolicy : std::uint8_t {
  kRefuse,           // no k*360 shift fits the soft limits: error kNoShiftFits
  kOutsideEmission,  // plan one rewind (where emission is off anyway if possible), emission off
};

struct PlannerSettings {
  SamplingMode sampling = SamplingMode::kAdaptive;
  double error_bound_usteps = 0.25;                 // stored plan vs planned trajectory, per axis
  std::int64_t fixed_step_us = 1'000'000;           // kFixed
  std::int64_t max_keyframe_step_us = 120'000'000;  // longest keyframe segment (kAdaptive)
  std::int64_t grid_step_us = 10'000;               // dense grid of every check, 1 ms .. 100 ms
  std::int64_t replay_step_us = 1'000;              // the planner's own replay of its keyframes
  double rate_margin = 0.95;             // plan within this fraction of each rate limit (0.5 .. 1)
  double accel_margin = 0.90;            // ... and of each acceleration limit (0.5 .. 1)
  bool allow_flip = true;                // use the second solution where the mount type allows it
  bool allow_corner_cut = true;          // false: a keyhole is refused (kKeyhole) instead of cut
  double max_keyhole_error_deg = 180.0;  // refuse plans whose keyhole error is larger
  RewindPolicy rewind = RewindPolicy::kRefuse;
  std::int64_t min_lead_in_us = 1'000'000;  // lead-in from rest / lead-out to rest, at least
  bool compensate_backlash = true;
  std::int64_t compare_step_us = 1'000'000;  // report the reference design's dtheta_max at this dt
};

// Horizon mask: elevation (deg) below which emission is blocked, as a function of azimuth,
// given at `count` azimuths strictly increasing in [0, 360); linear in between, cyclic.
struct HorizonMask {
  const double* az_deg = nullptr;
  const double* el_deg = nullptr;
  std::size_t count = 0;
};
double horizon_mask_elevation_deg(const HorizonMask& mask, double az_deg);  // -90 if empty

// A UTC interval [start, end).
struct TimeInterval {
  Instant start;
  Instant end;
};

struct SafetySettings {
  const StationFrame* station = nullptr;  // where the Sun is computed; required if the cone > 0
  double dut1_s = 0.0;
  double sun_exclusion_deg = 30.0;  // half-angle of the cone around the Sun; 0 disables
  double min_emission_elevation_deg = 0.0;
  HorizonMask horizon{};
  const TimeInterval* forbidden = nullptr;  // emission never inside these
  std::size_t forbidden_count = 0;
  // null: emit wherever allowed. Otherwise exactly these windows, each of which must be
  // allowed everywhere -- or the plan is refused with kEmissionUnsafe.
  const TimeInterval* requested = nullptr;
  std::size_t requested_count = 0;
  double max_emission_error_deg = 180.0;  // no emission where the replayed error is larger
  std::int64_t min_window_us = 0;         // drop automatic windows shorter than this
};

// ---- Request, buffers ---------------------------------------------------------------------------

struct PlanRequest {
  MountConfig mount;
  double station_lat_deg = 0.0;  // kEquatorial: the polar axis elevation
  TrackFunction track;
  Instant track_start;
  Instant track_end;
  bool has_current_position = false;  // false: the axes are at home
  double current_axis_deg[2] = {0.0, 0.0};
  PlannerSettings settings{};
  SafetySettings safety{};
};

// One grid sample of the planner's scratch: the target direction and derived values.
struct PlanScratch {
  Vec3 enu;                  // target, unit vector
  double ref_deg[2];         // direct track of the current solution, primary unwrapped
  double planned_deg[2];     // the planned axis angles (keyholes replaced), before the k*360 shift
  double planned_usteps[2];  // the same after the shift, in microsteps (without backlash offset)
};
// Scratch entries needed for a track span at a grid step.
std::size_t plan_scratch_count(Instant track_start, Instant track_end, std::int64_t grid_step_us);

struct PlanBuffers {
  Keyframe* keyframes = nullptr;
  std::size_t keyframe_capacity = 0;
  EmissionWindow* windows = nullptr;
  std::size_t window_capacity = 0;
  PlanScratch* scratch = nullptr;
  std::size_t scratch_capacity = 0;
};

// ---- Result -------------------------------------------------------------------------------------

enum class DeviationKind : std::uint8_t {
  kKeyhole,    // the primary axis cannot follow: replaced (corner cut or flip)
  kAxisLimit,  // the secondary axis cannot follow: smoothed
  kRewind,     // 360 deg rewind of the primary (emission off)
  kLeadIn,     // catch-up from rest at the track start (a lead-in would leave the limits)
  kLeadOut,    // slow-down to rest before the track end
};
const char* to_string(DeviationKind k);

// An interval where the plan deliberately does not follow the direct track.
struct Deviation {
  DeviationKind kind;
  std::uint8_t axis;
  bool switches_solution;  // ends on the other solution (a flip)
  std::int64_t start_us;   // plan time
  std::int64_t end_us;
  Instant start;
  Instant end;
  double max_error_deg;  // beam vs target, replayed from the stored keyframes
  std::int64_t max_error_at_us;
  double needed_rate_deg_s;  // what the direct track asked for in the interval (peak)
  double needed_accel_deg_s2;
};
inline constexpr std::size_t kMaxDeviations = 12;

struct AxisUsage {
  double max_rate_deg_s;  // of the stored plan (exact per-segment maxima)
  double rate_limit_deg_s;
  double max_accel_deg_s2;
  double accel_limit_deg_s2;
  double min_deg;  // range of axis angles of the stored plan
  double max_deg;
  double min_limit_deg;
  double max_limit_deg;
  double direct_peak_rate_deg_s;  // what the direct track (chosen solution) asks for
  double direct_peak_accel_deg_s2;
  std::uint32_t backlash_reversals;
};

struct SamplingReport {
  SamplingMode mode;
  std::size_t keyframes;
  double bound_usteps;
  double spacing_min_s;
  double spacing_median_s;
  double spacing_max_s;
  double max_error_usteps[2];    // stored plan vs planned trajectory, on the grid
  std::size_t knots_over_bound;  // knots whose rounding alone exceeds bound / 2
  double theta_mec_deg[2];       // the axis step (deg per microstep)
  // The reference design's rule dt = (200 ms / 0.05 deg) * theta_mec and the largest axis
  // motion between two points at that dt, and at compare_step_us.
  double reference_rule_step_s;
  double reference_rule_dtheta_max_deg[2];
  double compare_step_s;
  double compare_dtheta_max_deg[2];
  double max_tracking_error_deg;  // beam vs target outside deviations (replay)
};

enum class EmissionBlock : std::uint8_t {
  kNone,
  kSun,            // beam or target inside the Sun exclusion cone
  kElevation,      // beam or target below the minimum emission elevation
  kHorizonMask,    // beam or target below the horizon mask
  kForbidden,      // inside a forbidden UTC interval
  kPointingError,  // replayed pointing error above max_emission_error_deg
  kNotTracking,    // rewind, lead-in/out
  kOutsideTrack,   // before the track start or after its end
};
const char* to_string(EmissionBlock b);
inline constexpr std::size_t kEmissionBlockCount = 8;

struct EmissionReport {
  std::size_t windows;
  double emission_s;
  double min_sun_separation_deg;          // beam, inside the windows (180 if no Sun check)
  double min_elevation_deg;               // beam, inside the windows
  double max_error_deg;                   // beam vs target, inside the windows
  double blocked_s[kEmissionBlockCount];  // time of the track blocked, by first reason
};

struct PlanResult {
  Instant start;  // the instant of keyframe time 0 (lead-in start)
  Instant track_start;
  Instant track_end;
  std::int64_t track_start_us;  // plan time of track_start (the lead-in length)
  std::int64_t track_end_us;
  std::int64_t end_us;  // plan time of the last keyframe
  std::size_t keyframe_count;
  std::size_t window_count;
  int start_solution;  // 0 first solution, 1 second (flip) at the track start
  int end_solution;
  std::int32_t turns;         // k of the k*360 shift of the primary
  double primary_offset_deg;  // total offset of the primary vs the first solution at start
  double preposition_deg[2];  // axis angles at plan time 0 (at rest)
  std::int32_t preposition_usteps[2];
  double preposition_move_deg[2];  // from the current (or home) position
  double preposition_slew_s;       // estimated duration of that move at the axis limits
  int preposition_approach[2];     // +1/-1: finish the pre-positioning move moving this way
  AxisUsage axis[2];
  std::size_t deviation_count;
  Deviation deviations[kMaxDeviations];
  std::size_t rewind_count;
  SamplingReport sampling;
  EmissionReport emission;
};

// ---- Errors -------------------------------------------------------------------------------------

enum class PlanErrorCode : std::uint8_t {
  kInvalidMount,       // mount error in `mount`
  kInvalidRequest,     // track span empty / shorter than 2 grid steps / no track function
  kInvalidSettings,    // a setting out of its range (value)
  kInvalidSafety,      // safety settings malformed (mask order, interval order, no station)
  kTrack,              // the track function failed at `at`
  kScratchCapacity,    // scratch too small: `needed` entries
  kKeyframeCapacity,   // keyframe buffer too small: `needed` keyframes
  kWindowCapacity,     // window buffer too small: `needed` windows
  kPositionLimit,      // axis reaches `value` at `at`, beyond `limit`
  kNoShiftFits,        // primary range [value, value2] fits no k*360 in the limits (rewind)
  kKeyhole,            // the track needs `value` (rate or accel, limit_kind) > `limit` at `at`,
                       // and corner cutting is off
  kKeyholeError,       // the best feasible trajectory errs by `value` deg > `limit`
  kInfeasible,         // no feasible trajectory found around `at`
  kEmissionUnsafe,     // a requested window is blocked (`block`) at `at`; value = separation
  kVerification,       // internal: the stored plan would violate a limit (never expected)
  kTooManyDeviations,  // more than kMaxDeviations keyholes/rewinds
};
const char* to_string(PlanErrorCode c);

struct PlanError {
  PlanErrorCode code;
  std::uint8_t axis = 0;
  Instant at{};
  double value = 0;
  double value2 = 0;
  double limit = 0;
  std::size_t needed = 0;
  LimitKind limit_kind = LimitKind::kNone;
  EmissionBlock block = EmissionBlock::kNone;
  MountError mount{};
};
// One line of text, NUL-terminated; returns its length (truncated to cap - 1).
std::size_t describe(const PlanError& e, char* out, std::size_t cap);

// ---- Planning -----------------------------------------------------------------------------------

Result<PlanResult, PlanError> plan_pass(const PlanRequest& request, const PlanBuffers& buffers);

// The k*360 shift of the primary that keeps its range [lo_deg, hi_deg] inside the axis's soft
// limits and brings from_deg + 360 k nearest park_deg (the lowest such k on a tie), or kNoneFits.
// The planner's step 3 and the on-board planner (onboard.hpp) both choose with it.
enum class ShiftError : std::uint8_t { kNoneFits };
const char* to_string(ShiftError e);
Result<std::int32_t, ShiftError> choose_primary_turns(const AxisConfig& primary, double lo_deg,
                                                      double hi_deg, double from_deg,
                                                      double park_deg);

// The plan for the formats and the executor: header fields of the result (start, mount) over
// the caller's other header fields.
PlanView make_plan_view(const PlanResult& result, const PlanBuffers& buffers, PlanHeader header);

// ---- Replay helpers (tests, executor, simulator) ------------------------------------------------

// Position (microsteps, real) and rate (microsteps/s) of one axis of stored keyframes at plan
// time t_us (cubic Hermite; held outside the keyframes).
struct KeyframeState {
  double pos_usteps;
  double rate_usteps_s;
};
KeyframeState keyframe_state(const Keyframe* kf, std::size_t n, int axis, std::int64_t t_us);
// The axis angles (deg) and the beam of stored keyframes at plan time t_us (no backlash model).
AxisAngles keyframe_axis_deg(const MountModel& mount, const Keyframe* kf, std::size_t n,
                             std::int64_t t_us);

// ---- Internals, exposed for tests
// -----------------------------------------------------------------
namespace detail {

// One axis from (x0, v0) at t = 0 to (x1, v1) at t = duration_s: acceleration a1 for ta, coast
// at vc for tc, acceleration a2 for td (ta + tc + td = duration).
struct Profile {
  double duration_s;
  double x0, v0;
  double a1, ta;
  double vc, tc;
  double a2, td;
};
struct ProfileState {
  double x, v, a;
};
// Why no profile of this family joins the two states in the time.
enum class ProfileError : std::uint8_t {
  kInvalidArgument,  // duration, vmax or amax not > 0, or a state not finite
  kEndRate,          // |v0| or |v1| above vmax (beyond rounding), so no coast rate is left
  kRateChange,       // |v1 - v0| > amax * duration: the rate cannot change that much in the time
  kDistance,         // x1 - x0 outside the distances the profiles of the duration cover
};
const char* to_string(ProfileError e);
// The profile with |v| <= vmax, |a| <= amax reaching (x1, v1) exactly at duration_s, if one of
// this family exists.
Result<Profile, ProfileError> solve_profile(double x0, double v0, double x1, double v1,
                                            double duration_s, double vmax, double amax);
// State at t seconds (before 0 / after the end: the first / last phase extended).
ProfileState profile_state(const Profile& p, double t_s);
// Range of positions over [0, duration].
struct ProfileRange {
  double min_x, max_x;
};
ProfileRange profile_range(const Profile& p);

// The rate the native plan format stores (round to 1/256 microstep/s, as a float).
float quantise_rate(double rate_usteps_s);

}  // namespace detail

}  // namespace lazo
