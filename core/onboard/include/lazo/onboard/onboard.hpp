// On-board planning for the board's elements mode: from an element set, the station
// record and the mount record (element_record.hpp) and the current UTC, find the next pass above
// the minimum elevation, compute the Sun-cone emission windows and write a native v1 plan
// (plan_format.hpp) into a caller buffer -- the same bytes the executor runs for uploaded plans.
//
// Why not passes.hpp + planner.hpp: on the STM32F103 those two take 20.9 + 21.5 KiB of flash
// (docs/board-stm32f103.md). This file is a compact, dedicated version of what the board needs:
//
//  * Pass search: the (apparent, if refraction is on) elevation sampled at a coarse step derived
//    from the orbit (period / 100, clamped to 10..300 s; ISS: 55.6 s), AOS/LOS bisected to
//    OnboardSettings::edge_tolerance_us (default 10 ms), local maxima of the coarse samples
//    within 10 deg under the threshold refined by golden section so that short grazing passes
//    between two samples are not missed; TCA by golden section to ~10 ms. A pass already in
//    progress at `now` is skipped (as `lazo plan --next` does): it cannot be tracked from AOS.
//  * Track: keyframes at a fixed cadence (1..10 Hz) from AOS to LOS (the last segment ends at
//    LOS exactly), one SGP4 + frames + inverse kinematics per keyframe; rates by the 3-point
//    finite difference of the unwrapped axis angles at the neighbouring keyframes (one extra
//    sample before AOS and after LOS), i.e. the derivative of the parabola through them.
//  * Primary axis unwrapped over the pass; the k*360 shift is the one that fits the soft limits
//    and is closest to the park position (the current position if given, else home). No shift
//    fits: error kNoShiftFits.
//  * Keyhole: the direct track's rates and accelerations (finite differences at the keyframes)
//    are checked against rate_margin / accel_margin of each axis limit; a keyhole is refused
//    (kKeyhole: when, which axis, what it needs, the limit) on every mount type -- the second
//    solution has the same primary rate at the culmination, and the corner cut / flip transition
//    of the host planner is not on the board. The second (flipped) solution is used when the
//    primary range fits no k*360 in the soft limits and the mount allows it (kAzElFlip,
//    equatorial, X-Y): the whole pass on primary + 180, secondary mirrored over the top.
//  * Lead-in from rest and lead-out to rest: constant acceleration over
//    max(min_lead_in_us, |rate| / (accel_margin * max_accel)), one keyframe each, as the host
//    planner's lead-in (a Hermite segment with rates 0 and v and dp = v T / 2 is exactly that).
//  * The stored keyframes (whole microsteps, rates on the format's grid) are verified against the
//    full rate and acceleration limits per Hermite segment, as the host planner verifies its own:
//    kStoredLimit otherwise. Position rounding alone gives accelerations ~ 3 usteps / h^2, so on
//    the reference mount (20 deg/s^2 = 356 usteps/s^2) 10 Hz keyframes can fail where 1 Hz pass.
//  * Emission windows inside the tracked span: the target at or above the minimum elevation and
//    outside the Sun exclusion cone, both widened by a guard of (fastest axis rate) x
//    edge_tolerance_us (the host planner's rule with its grid step); edges bisected.
//  * The track starts (ends) at the first (last) keyframe from which a lead-in from rest (lead-out
//    to rest) stays inside the soft limits -- an elevation axis stopping at 0 deg with a 0 deg
//    threshold drops the first and last second or so.
//
// Freestanding: no heap, no exceptions, no I/O. Stack measured under QEMU on Cortex-M3: 6.9 KB
// for plan_onboard including the test harness's frames (tests/qemu, count mode). plan_onboard:
// caller buffers for the keyframes (pass duration / cadence + 3), windows and the encoded plan;
// plan_onboard_stream (the same computation): windows only, the plan goes to a sink.
#pragma once

#include <cstddef>
#include <cstdint>

#include "lazo/base/result.hpp"
#include "lazo/mount/mount.hpp"
#include "lazo/plan/plan.hpp"
#include "lazo/sgp4/sgp4.hpp"
#include "lazo/sky/frames.hpp"
#include "lazo/time/instant.hpp"
#include "lazo/wire/element_record.hpp"
#include "lazo/wire/plan_format.hpp"

namespace lazo {

struct OnboardSettings {
  std::int64_t keyframe_step_us = 1'000'000;  // 100 ms .. 1 s (10 .. 1 Hz)
  std::int64_t coarse_step_us = 0;            // pass search step; 0: period / 100 (10..300 s)
  std::int64_t edge_tolerance_us = 10'000;    // AOS, LOS, window edges; 1 ms .. 100 ms
  std::int64_t search_span_us = 2 * 86'400'000'000LL;  // look this far ahead of now
  double rate_margin = 0.95;                           // fractions of each axis limit (0.5 .. 1)
  double accel_margin = 0.90;
  std::int64_t min_lead_in_us = 1'000'000;
  bool allow_flip = true;
  bool has_current_position = false;  // false: park = home
  double current_axis_deg[2] = {0.0, 0.0};
};

struct OnboardPass {
  Instant aos;
  Instant tca;
  Instant los;
  double max_elevation_deg;  // apparent when refraction is on
};

struct OnboardResult {
  OnboardPass pass;
  Instant start;                // plan time 0 (lead-in start)
  std::int64_t track_start_us;  // plan time of AOS
  std::int64_t track_end_us;    // plan time of LOS
  std::int64_t end_us;          // plan time of the last keyframe (at rest)
  std::size_t keyframe_count;
  std::size_t window_count;
  int solution;               // 0 direct, 1 second (flipped) solution
  std::int32_t turns;         // k of the k*360 shift of the primary
  double peak_rate_deg_s[2];  // of the track (finite differences at the keyframes)
  double peak_accel_deg_s2[2];
  std::size_t plan_bytes;     // bytes written to OnboardBuffers::plan
  std::uint32_t evaluations;  // SGP4 propagations spent (search + track + windows)
};

enum class OnboardErrorCode : std::uint8_t {
  kElements,          // SGP4 cannot initialise from the elements (init_error)
  kStation,           // station geometry invalid (station_error)
  kMount,             // mount invalid (mount_error)
  kSettings,          // a setting out of range (value)
  kPropagation,       // SGP4 failed at `at` (status)
  kNoPass,            // no complete pass above the threshold within search_span_us
  kKeyhole,           // the track needs `value` (deg/s, or deg/s^2 if accel) > `limit` at `at`
  kStoredLimit,       // the stored (rounded) keyframes exceed the full rate or acceleration
                      // limit of `axis` (value > limit; accel says which) at `at`: use a lower
                      // keyframe rate (see onboard.cpp: rounding noise grows as 1 / h^2)
  kPositionLimit,     // axis reaches `value` deg at `at`, outside [limit, limit2]
  kNoShiftFits,       // primary range [value, value2] fits no k*360 in the soft limits
  kKeyframeCapacity,  // needs `needed` keyframes
  kWindowCapacity,    // needs more than `needed` windows
  kEncode,            // the plan encoder refused (format_error), e.g. the plan buffer is small
};
const char* to_string(OnboardErrorCode c);

struct OnboardError {
  OnboardErrorCode code;
  std::uint8_t axis = 0;
  bool accel = false;  // kKeyhole: the acceleration (not the rate) is exceeded
  Instant at{};
  double value = 0;
  double value2 = 0;
  double limit = 0;
  double limit2 = 0;
  std::size_t needed = 0;
  sgp4::Status status = sgp4::Status::kOk;
  sgp4::InitError init_error{};
  StationError station_error{};
  MountError mount_error{};
  PlanFormatError format_error{};
};
// One line of text, NUL-terminated; returns its length.
std::size_t describe(const OnboardError& e, char* out, std::size_t cap);

struct OnboardBuffers {
  Keyframe* keyframes = nullptr;
  std::size_t keyframe_capacity = 0;
  EmissionWindow* windows = nullptr;
  std::size_t window_capacity = 0;
  std::uint8_t* plan = nullptr;
  std::size_t plan_capacity = 0;
};

// The next pass that rises after `now` (AOS > now) above station.min_elevation_deg.
Result<OnboardPass, OnboardError> onboard_next_pass(const sgp4::Propagator& sat,
                                                    const StationFrame& frame,
                                                    const StationRecord& station, Instant now,
                                                    const OnboardSettings& settings,
                                                    std::uint32_t* evaluations = nullptr);

// Everything: pass, keyframes, windows, encoded plan (buffers.plan). The same computation as
// plan_onboard_stream() (the bytes go through its PlanEncoder into buffers.plan, the keyframes
// are also copied into buffers.keyframes).
Result<OnboardResult, OnboardError> plan_onboard(const ElementSet& elements,
                                                 const StationRecord& station,
                                                 const MountConfig& mount, Instant now,
                                                 const OnboardSettings& settings,
                                                 const OnboardBuffers& buffers);

// Streaming: no keyframe array and no plan buffer -- the plan's bytes go to `sink` in
// order as the keyframes are generated (PlanEncoder, 64-byte writes), so RAM does not grow
// with the pass. The track is generated three times (ranges and the k*360 shift; where the
// track can start and end; the stored keyframes), which costs two extra SGP4 calls per keyframe
// over a one-pass array. After success the caller must write patches[0..1] over the zeros the
// sink received at their offsets (the plan's total length and the KEYS length), e.g. by
// rewriting those bytes of the EEPROM page; on failure the sink holds a partial plan that must
// not be committed.
struct OnboardStreamOutput {
  PlanSink sink;
  EmissionWindow* windows = nullptr;
  std::size_t window_capacity = 0;
  PlanPatch patches[2] = {};
};
Result<OnboardResult, OnboardError> plan_onboard_stream(const ElementSet& elements,
                                                        const StationRecord& station,
                                                        const MountConfig& mount, Instant now,
                                                        const OnboardSettings& settings,
                                                        OnboardStreamOutput* out);

}  // namespace lazo
