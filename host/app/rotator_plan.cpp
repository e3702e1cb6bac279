#include "lazo/host/app/rotator_plan.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "lazo/host/io/errors.hpp"

namespace lazo::app {

MountConfig rotator_mount(const host::RotatorLimits& l, double rate_deg_s, double accel_deg_s2,
                          double time_scale) {
  MountConfig m{};
  m.type = l.max_el_deg > 90.0 ? MountType::kAzElFlip : MountType::kAzEl;
  const double lim[2][2] = {{l.min_az_deg, l.max_az_deg},
                            {l.min_el_deg, std::min(l.max_el_deg, 180.0)}};
  for (int ax = 0; ax < 2; ++ax) {
    AxisConfig& c = m.axis[ax];
    c.full_steps_per_rev = 360000;
    c.microsteps = 1;
    c.gear_ratio = 1.0;
    c.direction = 1;
    c.min_deg = lim[ax][0];
    c.max_deg = lim[ax][1];
    c.max_rate_deg_s = rate_deg_s / time_scale;
    c.max_accel_deg_s2 = accel_deg_s2 / (time_scale * time_scale);
    c.backlash_deg = 0;
    c.home_deg = std::clamp(0.0, c.min_deg, c.max_deg);
  }
  return m;
}

AxisAngles RotatorPlan::axes_at(Instant t) const {
  const std::int64_t tp = std::clamp<std::int64_t>(t - plan.start, 0, plan.end_us);
  return keyframe_axis_deg(mount_model, storage.kf.data(), plan.keyframe_count, tp);
}

double RotatorPlan::slew_s(const AxisAngles& to) const {
  double worst = 0;
  for (int ax = 0; ax < 2; ++ax) {
    const double d = std::fabs(to.deg[ax] - rq.current_axis_deg[ax]);
    const double v = rq.mount.axis[ax].max_rate_deg_s, acc = rq.mount.axis[ax].max_accel_deg_s2;
    worst = std::max(worst, d <= v * v / acc ? 2.0 * std::sqrt(d / acc) : d / v + v / acc);
  }
  return worst;
}

void plan_rotator_pass(const RotatorPass& p, const MountConfig& mount, RotatorPlan* out) {
  const SkyTrack& sky = *p.sky;
  const host::RotatorLimits& lim = p.limits;
  PlanRequest& rq = out->rq;
  rq.mount = mount;
  rq.station_lat_deg = sky.frame.geodetic.lat_deg;
  auto fn = [&sky](Instant t) { return sky.enu(t); };
  rq.track = track_function(fn);  // fn lives until the planning below is done
  double& start_el = out->start_el_deg;
  start_el = std::max(p.threshold_deg, lim.min_el_deg);
  const auto span_for = [&](double el) {
    Instant t0 = p.pass.aos.t, t1 = p.track_end;
    if (el > p.threshold_deg) {
      t0 = crossing(sky, p.pass.aos.t, p.pass.tca.t, el);
      if (p.track_end >= p.pass.los.t) t1 = crossing(sky, p.pass.tca.t, p.pass.los.t, el);
    }
    if (!(t0 + 2 * kMicrosPerSecond < t1))
      throw host::InputError(fmt::format("the pass is above {} deg for less than 2 s", el));
    rq.track_start = t0;
    rq.track_end = t1;
  };
  span_for(start_el);
  rq.has_current_position = true;
  rq.current_axis_deg[0] = std::clamp(p.position.az_deg, lim.min_az_deg, lim.max_az_deg);
  rq.current_axis_deg[1] = std::clamp(p.position.el_deg, lim.min_el_deg, lim.max_el_deg);
  rq.safety.station = &sky.frame;
  rq.safety.dut1_s = sky.dut1_s;
  rq.safety.sun_exclusion_deg = 0;  // a radio rotator: no emission windows to guard
  rq.settings.compensate_backlash = false;
  const Result<PlanResult, PlanError> res =
      plan_pass_growing(rq, 4096, 40, &out->storage, [&](const PlanError& err) {
        if (err.code != PlanErrorCode::kPositionLimit || err.axis != 1 ||
            !(start_el < p.threshold_deg + 5.0) || !(start_el + 0.25 < p.pass.tca.el_geometric_deg))
          return false;
        span_for(start_el += 0.25);
        return true;
      });
  rq.track = TrackFunction{};  // fn ends here
  if (!res.has_value()) {
    char text[400];
    describe(res.error(), text, sizeof text);
    throw host::InputError(fmt::format("cannot plan this pass for {} (az {}..{}, el {}..{}): {}",
                                       p.rotator, lim.min_az_deg, lim.max_az_deg, lim.min_el_deg,
                                       lim.max_el_deg, text));
  }
  out->plan = *res;
  out->mount_model = *MountModel::create(rq.mount, rq.station_lat_deg);
}

std::optional<Instant> join_instant(const RotatorPlan& p, Instant from) {
  for (Instant t = std::max(from, p.plan.start); t <= p.plan.track_end; t = t + kMicrosPerSecond)
    if (from + static_cast<std::int64_t>(std::llround(p.slew_s(p.axes_at(t)) * 1e6)) <= t) return t;
  return std::nullopt;
}

}  // namespace lazo::app
