#include "lazo/host/app/sky_track.hpp"

#include <cmath>

#include "lazo/host/io/errors.hpp"

namespace lazo::app {

std::optional<SkyDirection> SkyTrack::direction(Instant t) const {
  const auto st = prop->propagate_at(t);
  if (!st) return std::nullopt;
  return sky_direction(frame, earth_rotation_at(t, dut1_s),
                       StateVector{vec3_from(st->r_km), vec3_from(st->v_km_s)}, refraction);
}

Result<Vec3, TrackGap> SkyTrack::enu(Instant t) const {
  const auto d = direction(t);
  if (!d) return fail(TrackGap::kUnavailable);
  return d->unit;
}

std::optional<AzElDeg> SkyTrack::az_el(Instant t) const {
  const auto d = direction(t);
  if (!d) return std::nullopt;
  return AzElDeg{azimuth_deg(d->enu_km.x, d->enu_km.y), d->el_deg};
}

Instant crossing(const SkyTrack& sky, Instant lo, Instant hi, double el_deg) {
  const auto elevation = [&sky](Instant t) {
    const auto ae = sky.az_el(t);
    if (!ae) throw host::RuntimeError("SGP4 failed inside the pass");
    return ae->el_deg;
  };
  const bool lo_below = elevation(lo) < el_deg;
  while (hi - lo > 1000) {
    const Instant mid = lo + (hi - lo) / 2;
    if ((elevation(mid) < el_deg) == lo_below) lo = mid;
    else hi = mid;
  }
  return lo_below ? hi : lo;
}

Result<PlanResult, PlanError> plan_pass_growing(
    PlanRequest& rq, std::size_t kf_cap, int attempts, PlanStorage* st,
    const std::function<bool(const PlanError&)>& retry) {
  std::size_t win_cap = 64;
  std::size_t scratch_cap =
      plan_scratch_count(rq.track_start, rq.track_end, rq.settings.grid_step_us) + 20000;
  Result<PlanResult, PlanError> res = fail(PlanError{});
  for (int attempt = 0; attempt < attempts; ++attempt) {
    st->kf.resize(kf_cap);
    st->win.resize(win_cap);
    st->scratch.resize(scratch_cap);
    res = plan_pass(rq, PlanBuffers{st->kf.data(), st->kf.size(), st->win.data(), st->win.size(),
                                    st->scratch.data(), st->scratch.size()});
    if (res.has_value()) break;
    const PlanError& err = res.error();
    if (err.code == PlanErrorCode::kKeyframeCapacity) kf_cap = err.needed + 16;
    else if (err.code == PlanErrorCode::kWindowCapacity) win_cap = err.needed + 4;
    else if (err.code == PlanErrorCode::kScratchCapacity) scratch_cap = err.needed + 16;
    else if (!retry || !retry(err)) break;
  }
  return res;
}

}  // namespace lazo::app
