// The satellite seen from the station, as the CLI's planning commands (plan, track) need it:
// the ENU direction at an instant (apparent when refraction is on) and the instant an
// elevation is crossed. One definition for every command that plans a pass.
#pragma once

#include <cstddef>
#include <functional>
#include <optional>
#include <vector>

#include "lazo/plan/planner.hpp"
#include "lazo/sgp4/sgp4.hpp"
#include "lazo/sky/frames.hpp"
#include "lazo/sky/refraction.hpp"
#include "lazo/time/instant.hpp"

namespace lazo::app {

struct AzElDeg {
  double az_deg;  // 0..360
  double el_deg;
};

struct SkyTrack {
  const sgp4::Propagator* prop;
  StationFrame frame;
  double dut1_s;
  RefractionSettings refraction;
  // What the station sees at t (lazo::sky_direction); none when SGP4 fails there.
  std::optional<SkyDirection> direction(Instant t) const;
  // The unit ENU direction at t (apparent elevation when refraction is on): the planner's track.
  Result<Vec3, TrackGap> enu(Instant t) const;
  // Azimuth and elevation (deg) of that direction.
  std::optional<AzElDeg> az_el(Instant t) const;
};

// The instant between lo and hi (elevation on opposite sides of el_deg at the two ends) where
// the elevation crosses el_deg, to 1 ms. RuntimeError if SGP4 fails inside.
Instant crossing(const SkyTrack& sky, Instant lo, Instant hi, double el_deg);

// The buffers a plan_pass() call writes into, grown to what it asks for.
struct PlanStorage {
  std::vector<Keyframe> kf;
  std::vector<EmissionWindow> win;
  std::vector<PlanScratch> scratch;
};
// plan_pass(rq) with buffers that start at kf_cap keyframes (64 windows, the scratch the
// request's grid needs) and grow whenever plan_pass reports a capacity error, at most
// `attempts` calls. Any other error goes to `retry` (if given), which may change the request
// and return true to try again; otherwise that error is the result.
Result<PlanResult, PlanError> plan_pass_growing(
    PlanRequest& rq, std::size_t kf_cap, int attempts, PlanStorage* st,
    const std::function<bool(const PlanError&)>& retry = {});

}  // namespace lazo::app
