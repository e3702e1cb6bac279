// The plan: what a two-axis mount does during one pass. Shared data model of the planner
// (core/plan/src/), the plan formats (labosat-v1, lazo native v2), the executor, the
// firmware and the simulator. Axis positions are absolute, in microsteps of each axis from
// its zero; times are microseconds after the plan's start instant.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "lazo/base/result.hpp"
#include "lazo/mount/mount.hpp"
#include "lazo/sky/frames.hpp"
#include "lazo/sky/refraction.hpp"
#include "lazo/time/instant.hpp"

namespace lazo {

// ---- The plan's grids (the native format stores them exactly: lazo/wire/plan_format.hpp) ----
// Rate grid: R = round(rate * 256); |R| <= 2^30 (|rate| <= 4,194,304 microsteps/s).
inline constexpr std::int64_t kPlanRateUnitsPerUstepS = 256;
inline constexpr std::int64_t kPlanMaxRateUnits = std::int64_t{1} << 30;
// Position grid: P = round(pos * 256); |P| <= 2^39 (|pos| <= 2^31 microsteps).
inline constexpr std::int64_t kPlanPosUnitsPerUstep = 256;
inline constexpr std::int64_t kPlanMaxPosUnits = std::int64_t{1} << 39;
// Rate and position on their grids (kOffGrid when not finite or beyond the grid's range) and
// back.
enum class GridError : std::uint8_t { kOffGrid };
const char* to_string(GridError e);
// A value scaled to its grid (rate * 256, pos * 256), and its grid units: round half away from
// zero, for a value inside the grid's range (plan_rate_units / plan_pos_units check that; the
// plan writer uses these two directly on keyframes it has validated).
inline double plan_rate_scaled(float rate) {
  return static_cast<double>(rate) * static_cast<double>(kPlanRateUnitsPerUstepS);
}
inline double plan_pos_scaled(double pos) {
  return pos * static_cast<double>(kPlanPosUnitsPerUstep);
}
inline std::int64_t plan_round_units(double scaled) {
  const double r = scaled >= 0.0 ? std::floor(scaled + 0.5) : -std::floor(-scaled + 0.5);
  return static_cast<std::int64_t>(r);
}
// R = round(rate * 256), |R| <= 2^30.
inline Result<std::int64_t, GridError> plan_rate_units(float rate) {
  const double v = plan_rate_scaled(rate);
  if (!std::isfinite(v) || std::fabs(v) > static_cast<double>(kPlanMaxRateUnits))
    return fail(GridError::kOffGrid);
  return plan_round_units(v);
}
// P = round(pos * 256), |P| <= 2^39.
inline Result<std::int64_t, GridError> plan_pos_units(double pos) {
  const double v = plan_pos_scaled(pos);
  if (!std::isfinite(v) || std::fabs(v) > static_cast<double>(kPlanMaxPosUnits))
    return fail(GridError::kOffGrid);
  return plan_round_units(v);
}
inline double plan_pos_from_units(std::int64_t units) {
  return static_cast<double>(units) / static_cast<double>(kPlanPosUnitsPerUstep);
}
inline float plan_rate_from_units(std::int64_t units) {
  return static_cast<float>(static_cast<double>(units) /
                            static_cast<double>(kPlanRateUnitsPerUstepS));
}
// The rate a stored plan holds for r (microsteps/s): round(r * 256) / 256 as a float, i.e. what
// decode_plan() returns for it. Planners can apply it themselves to make the round trip exact.
float plan_quantise_rate(float rate_usteps_s);
// Likewise for a position (microsteps): round(p * 256) / 256, what decode_plan() returns.
double plan_quantise_position(double pos_usteps);

// One keyframe: absolute axis positions (microsteps) and rates (microsteps/s) at t_us after
// the plan start; consecutive keyframes are joined by cubic Hermite interpolation. Positions
// are sub-microstep: the native format (v2) stores them on a grid of 1/256 microstep
// (plan_quantise_position), so that the stored plan reproduces the planned trajectory to
// 1/512 microstep at the keyframes; |pos_usteps| <= 2^31.
struct Keyframe {
  std::int64_t t_us;
  double pos_usteps[2];
  float rate_usteps_s[2];
};

// Index k of the segment [t_k, t_{k+1}) containing t (binary search over times that increase
// strictly); 0 before the first keyframe, n - 1 at or after the last. The one keyframe search
// of the planner, the plan decoder and the executor.
std::size_t find_keyframe_segment(const Keyframe* kf, std::size_t n, std::int64_t t_us);

// Exact extrema of one axis of the stored plan over the Hermite segment from keyframe a to b:
// positions (microsteps) at the ends or the cubic's critical points, the peak |rate|
// (microsteps/s) at the ends or the vertex, the peak |acceleration| (microsteps/s^2, linear in
// the segment: at an end). What the host planner and the on-board planner verify their stored
// keyframes with.
struct SegmentExtrema {
  double min_pos;
  double max_pos;
  double peak_rate;
  double peak_accel;
};
SegmentExtrema segment_extrema(const Keyframe& a, const Keyframe& b, int axis);

// Emission (the light source may be on) during [start_us, end_us) after the plan start.
struct EmissionWindow {
  std::int64_t start_us;
  std::int64_t end_us;
};

struct PlanHeader {
  Instant start;  // instant of keyframe t_us = 0 (UTC)
  std::uint32_t norad_id;
  Instant elements_epoch;
  Geodetic station;
  MountConfig mount;
  RefractionSettings refraction;
  double dut1_s;
  double time_bias_s;  // added to the clock when executing (calibration)
};

// A plan refers to caller-owned storage: the core never allocates.
struct PlanView {
  PlanHeader header;
  const Keyframe* keyframes;
  std::size_t keyframe_count;
  const EmissionWindow* windows;
  std::size_t window_count;
};

}  // namespace lazo
