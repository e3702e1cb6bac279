// What the planner tests share: buffers big enough for a pass, the test mount (the reference
// mount with room below the horizon for the lead-in), the reference ISS pass as a request,
// a synthetic great-circle pass, and the replayed pointing error of a plan.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "core/reference_iss.hpp"
#include "lazo/plan/planner.hpp"

namespace lazo::test {

inline Vec3 unit(Vec3 v) { return (1.0 / norm(v)) * v; }
inline double sep_deg(Vec3 a, Vec3 b) { return angle_between_rad(a, b) * kRadToDeg; }

struct Buffers {
  std::vector<Keyframe> kf = std::vector<Keyframe>(4000);
  std::vector<EmissionWindow> win = std::vector<EmissionWindow>(64);
  std::vector<PlanScratch> scratch = std::vector<PlanScratch>(200000);
  PlanBuffers view() {
    return PlanBuffers{kf.data(),  kf.size(),      win.data(),
                       win.size(), scratch.data(), scratch.size()};
  }
};

inline MountConfig test_mount() {
  MountConfig m = reference_mount_config();
  m.axis[1].min_deg = -5;  // room for the lead-in below the horizon
  return m;
}

// The reference ISS pass (AOS to LOS) on the test mount, the Sun cone from the station.
inline PlanRequest iss_request(IssTrack& iss) {
  PlanRequest rq{};
  rq.mount = test_mount();
  rq.track = track_function(iss);
  rq.track_start = iso("2022-08-22T19:39:58Z");
  rq.track_end = iso("2022-08-22T19:50:23Z");
  rq.safety.station = &iss.station;
  return rq;
}

// Max separation (deg) of the replayed keyframes, through the mount's own forward (its model
// included), from the track at 1 ms over [a_us, b_us) plan time.
inline double replay_error(const MountModel& mm, const PlanResult& r, const Keyframe* kf,
                           const TrackFunction& tr, std::int64_t a_us, std::int64_t b_us) {
  double worst = 0;
  for (std::int64_t t = a_us; t < b_us; t += 1000) {
    const auto d = tr(r.start + t);
    if (!d) continue;
    const AxisAngles a = keyframe_axis_deg(mm, kf, r.keyframe_count, t);
    worst = std::fmax(worst, sep_deg(mm.forward(a.deg[0], a.deg[1]), unit(*d)));
  }
  return worst;
}

// Synthetic pass along a great circle: culmination at elevation max_el_deg towards azimuth
// cul_az_deg, angular rate omega_deg_s, t = 0 at culmination.
struct GreatCircle {
  Instant t0;
  Vec3 a, c;  // a: horizontal, along the motion; c: culmination direction
  double omega_deg_s;
  Result<Vec3, TrackGap> operator()(Instant t) const {
    const double th = static_cast<double>(t - t0) * 1e-6 * omega_deg_s * kDegToRad;
    return std::sin(th) * a + std::cos(th) * c;
  }
};
inline GreatCircle great_circle(Instant t0, double cul_az_deg, double max_el_deg, double omega) {
  return GreatCircle{t0, enu_unit_from_az_el(cul_az_deg - 90.0, 0.0),
                     enu_unit_from_az_el(cul_az_deg, max_el_deg), omega};
}

}  // namespace lazo::test
