// The plan: what a two-axis mount does during one pass. Shared data model of the planner
// (core/src/plan_*.cpp), the plan formats (labosat-v1, lazo native v2), the executor, the
// firmware and the simulator. Axis positions are absolute, in microsteps of each axis from
// its zero; times are microseconds after the plan's start instant.
#pragma once

#include <cstddef>
#include <cstdint>

#include "lazo/frames.hpp"
#include "lazo/instant.hpp"
#include "lazo/refraction.hpp"

namespace lazo {

enum class MountType : std::uint8_t {
  kAzEl = 0,          // axis 0 azimuth (from north through east), axis 1 elevation 0..90
  kAzElFlip = 1,      // az-el whose elevation axis may pass 90 up to 180 (over the top)
  kEquatorial = 2,    // axis 0 hour angle, axis 1 declination; polar axis at the station latitude
  kXyNorthSouth = 3,  // X-Y (alt-alt), primary axis horizontal along north-south
  kXyEastWest = 4,    // X-Y, primary axis horizontal along east-west
};
const char* to_string(MountType t);

struct AxisConfig {
  std::uint32_t full_steps_per_rev = 400;  // motor: 0.9 deg -> 400
  std::uint32_t microsteps = 16;           // driver microstepping
  double gear_ratio = 1.0;                 // axis turns = motor turns / gear_ratio
  std::int8_t direction = 1;               // +1: positive steps increase the axis angle
  double min_deg = -270;                   // soft limits of the axis angle
  double max_deg = 270;
  double max_rate_deg_s = 30;
  double max_accel_deg_s2 = 20;
  double backlash_deg = 0;
  double home_deg = 0;                     // axis angle at the home switch
  // Microsteps per axis revolution (reference mount: 400 * 16 * 1 = 6400 -> 0.05625 deg).
  [[nodiscard]] double microsteps_per_rev() const {
    return static_cast<double>(full_steps_per_rev) * static_cast<double>(microsteps) * gear_ratio;
  }
  [[nodiscard]] double deg_per_microstep() const { return 360.0 / microsteps_per_rev(); }
};

struct Alignment {
  double az_offset_deg = 0;    // mount azimuth zero relative to true north (east positive)
  double el_index_deg = 0;     // elevation encoder/home index error
  double tilt_north_deg = 0;   // base tilt: rotation of the base about the east axis
  double tilt_east_deg = 0;    // base tilt: rotation of the base about the north axis
};

struct MountConfig {
  MountType type = MountType::kAzEl;
  AxisConfig axis[2];          // [0] primary (az / HA / X), [1] secondary (el / dec / Y)
  Alignment alignment;
};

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

// Emission (the light source may be on) during [start_us, end_us) after the plan start.
struct EmissionWindow {
  std::int64_t start_us;
  std::int64_t end_us;
};

struct PlanHeader {
  Instant start;                  // instant of keyframe t_us = 0 (UTC)
  std::uint32_t norad_id;
  Instant elements_epoch;
  Geodetic station;
  MountConfig mount;
  RefractionSettings refraction;
  double dut1_s;
  double time_bias_s;             // added to the clock when executing (calibration)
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
