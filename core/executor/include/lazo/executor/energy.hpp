// Battery use of one pass on the reference board: both stepper drivers are enabled (holding
// current) from the wake-up `lead_s` before the first keyframe to the end of the motion, and
// each motor draws up to 1.6 A (reference design, "The board"): charge = motors x current x
// time. Shared by the firmware status, `lazo plan-info` and `lazo board status`.
// Freestanding: no heap, no exceptions, no I/O.
#pragma once

#include <cstdint>

namespace lazo {

inline constexpr double kMotorCurrentA = 1.6;  // per motor, A4988 set to the reference's limit
inline constexpr int kMotorCount = 2;
inline constexpr double kDefaultLeadS = 60.0;  // wake-up before the pass (homing, positioning)
// Time the executor keeps running after the last keyframe (stop ramp + settle), bounded.
inline constexpr double kPassTailS = 2.0;

struct EnergyEstimate {
  double motor_on_s;  // drivers enabled
  double charge_mah;  // kMotorCount x kMotorCurrentA x motor_on_s, in mAh
};

// pass_s: first to last keyframe (or labosat word), lead_s: the wake-up lead.
constexpr EnergyEstimate estimate_pass_energy(double pass_s, double lead_s) {
  const double on_s = (pass_s > 0 ? pass_s : 0) + (lead_s > 0 ? lead_s : 0) + kPassTailS;
  return EnergyEstimate{on_s, on_s / 3600.0 * kMotorCount * kMotorCurrentA * 1000.0};
}

}  // namespace lazo
