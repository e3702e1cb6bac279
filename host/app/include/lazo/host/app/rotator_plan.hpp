// One pass planned for a Hamlib rotator (`lazo track`): the rotator as a mount for the core
// planner (its soft limits, a fine virtual resolution, its slew limits in the time of the run),
// the pass planned as `lazo plan` plans it, and where a late start gets onto the plan.
#pragma once

#include <optional>
#include <string>

#include "lazo/host/app/sky_track.hpp"
#include "lazo/host/rotators/rotator.hpp"
#include "lazo/mount/mount.hpp"
#include "lazo/passes/passes.hpp"
#include "lazo/plan/planner.hpp"

namespace lazo::app {

// An az-el gimbal (az-el-flip when the elevation goes past 90) with the rotator's soft limits, a
// 0.001 deg virtual resolution and its slew limits as the run sees them: a run at time scale X
// sees the rotator X times slower.
MountConfig rotator_mount(const host::RotatorLimits& l, double rate_deg_s, double accel_deg_s2,
                          double time_scale);

struct RotatorPlan {
  PlanRequest rq{};
  PlanStorage storage;
  PlanResult plan{};
  MountModel mount_model;
  double start_el_deg =
      0;  // where the track starts: the threshold, or raised (see plan_rotator_pass)

  // The planned axes at t (clamped to the plan: before it, the pre-position).
  [[nodiscard]] AxisAngles axes_at(Instant t) const;
  // Seconds the rotator needs from where it stood at the start (rq.current_axis_deg) to `to`,
  // at its slew limits, the slower axis.
  [[nodiscard]] double slew_s(const AxisAngles& to) const;
  [[nodiscard]] Instant end() const { return plan.start + plan.end_us; }
};

// What the plan starts from.
struct RotatorPass {
  const SkyTrack* sky;
  Pass pass;
  Instant track_end;     // LOS, or --to when earlier
  double threshold_deg;  // --min-el (default 0)
  host::RotatorLimits limits;
  host::RotatorPosition position;  // the rotator at the start
  std::string rotator;             // its description, for the refusal
};

// The track starts where the pass rises through start_el: at AOS, or -- as lazo plan does --
// raised 0.25 deg at a time (up to 5 deg) while the lead-in from rest would leave the rotator's
// elevation limits. InputError when the pass cannot be planned (naming the rotator and its
// limits) or is above the start elevation for less than 2 s.
void plan_rotator_pass(const RotatorPass& p, const MountConfig& mount, RotatorPlan* out);

// A pass in progress at `from` (or one whose start the rotator cannot reach in time): the
// first whole second of the plan (from max(from, plan start) to the track's end) at which
// the plan's point is within a slew from where the rotator stood at `from`; nullopt when none.
std::optional<Instant> join_instant(const RotatorPlan& p, Instant from);

}  // namespace lazo::app
