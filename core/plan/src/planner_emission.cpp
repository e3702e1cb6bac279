// Planner step 8 (planner.hpp): the stored keyframes replayed against the track (the pointing
// error of every deviation), and the emission windows -- on only where the beam and the target
// are outside the Sun cone, above the minimum elevation and the horizon mask, outside the
// forbidden intervals and not in a rewind or lead-in/out; requested windows are checked.
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "lazo/sky/sun.hpp"
#include "planner_impl.hpp"

namespace lazo::planner_impl {

// The deviations' replayed errors (kept in the planner); returns the largest error outside them.
double Planner::replay() {
  const std::int64_t step = set_.replay_step_us;
  double outside = 0;
  for (std::size_t d = 0; d < dev_count_; ++d) dev_[d].max_error_deg = 0;
  reset_load();
  for (std::int64_t t = 0; t <= dur_; t += step) {
    const std::int64_t pt = lead_in_us_ + t;
    const AxisAngles a = load_deg(pt);
    const auto target = rq_.track(rq_.track_start + t);
    if (!target) continue;
    const double e = sep_deg(m_.forward(a.deg[0], a.deg[1]), unit(*target));
    bool in_dev = false;
    for (std::size_t d = 0; d < dev_count_; ++d) {
      if (pt >= dev_[d].start_us && pt <= dev_[d].end_us) {
        in_dev = true;
        if (e > dev_[d].max_error_deg) {
          dev_[d].max_error_deg = e;
          dev_[d].max_error_at_us = pt;
        }
      }
    }
    if (!in_dev) outside = std::fmax(outside, e);
  }
  return outside;
}

Planner::BlockCheck Planner::block_at(Instant t, Vec3 beam, Vec3 target, double guard_deg) const {
  const SafetySettings& sf = rq_.safety;
  for (std::size_t i = 0; i < sf.forbidden_count; ++i) {
    if (t >= sf.forbidden[i].start && t < sf.forbidden[i].end)
      return {EmissionBlock::kForbidden, 180.0};
  }
  double sun_sep_deg = 180.0;
  if (sf.sun_exclusion_deg > 0) {
    const SunPosition sun = sun_position_at(t);
    const EarthRotation rot = earth_rotation_at(t, sf.dut1_s);
    const Vec3 sun_enu = unit(pef_to_enu(station_, teme_to_pef(rot, sun.teme_unit)));
    sun_sep_deg = std::fmin(sep_deg(beam, sun_enu), sep_deg(target, sun_enu));
    if (sun_sep_deg < sf.sun_exclusion_deg + guard_deg) return {EmissionBlock::kSun, sun_sep_deg};
  }
  const double el_beam = std::asin(std::fmax(-1.0, std::fmin(1.0, beam.z))) * kRadToDeg;
  const double el_tgt = std::asin(std::fmax(-1.0, std::fmin(1.0, target.z))) * kRadToDeg;
  if (std::fmin(el_beam, el_tgt) < sf.min_emission_elevation_deg + guard_deg) {
    return {EmissionBlock::kElevation, sun_sep_deg};
  }
  if (sf.horizon.count > 0) {
    double az = 0, el = 0;
    az_el_of_enu(beam, &az, &el);
    if (el < horizon_mask_elevation_deg(sf.horizon, az) + guard_deg) {
      return {EmissionBlock::kHorizonMask, sun_sep_deg};
    }
    az_el_of_enu(target, &az, &el);
    if (el < horizon_mask_elevation_deg(sf.horizon, az) + guard_deg) {
      return {EmissionBlock::kHorizonMask, sun_sep_deg};
    }
  }
  if (sep_deg(beam, target) > sf.max_emission_error_deg)
    return {EmissionBlock::kPointingError, sun_sep_deg};
  return {EmissionBlock::kNone, sun_sep_deg};
}

// The emission windows in buf_.windows and their report.
Result<EmissionReport, PlanError> Planner::emission() {
  const SafetySettings& sf = rq_.safety;
  EmissionReport er{};
  er.min_sun_separation_deg = 180.0;
  er.min_elevation_deg = 90.0;
  // Guard: how far the beam can move between two checks (the faster axis at its full rate).
  const double guard = std::fmax(m_.axis(0).max_rate_deg_s, m_.axis(1).max_rate_deg_s) *
                       us_to_s(grid_);
  std::size_t count = 0;
  bool open = false;
  std::int64_t open_at = 0, last_ok = 0;
  auto close = [&](std::int64_t end_us) {
    if (end_us - open_at >= sf.min_window_us && end_us > open_at) {
      if (count < buf_.window_capacity) buf_.windows[count] = EmissionWindow{open_at, end_us};
      ++count;
      er.emission_s += us_to_s(end_us - open_at);
    }
    open = false;
  };
  auto in_requested = [&](Instant t) {
    if (sf.requested == nullptr) return true;
    for (std::size_t i = 0; i < sf.requested_count; ++i) {
      if (t >= sf.requested[i].start && t < sf.requested[i].end) return true;
    }
    return false;
  };
  reset_load();
  for (std::size_t k = 0; k < n_; ++k) {
    const Instant t = rq_.track_start + track_t_us(k);
    const std::int64_t pt = lead_in_us_ + track_t_us(k);
    const AxisAngles a = load_deg(pt);
    const Vec3 beam = m_.forward(a.deg[0], a.deg[1]);
    const BlockCheck check = block_at(t, beam, s_[k].enu, guard);
    const double sun_sep = check.sun_sep_deg;
    EmissionBlock b = check.block;
    if (b == EmissionBlock::kNone) {
      for (std::size_t d = 0; d < dev_count_; ++d) {
        const DeviationKind kd = dev_[d].kind;
        if ((kd == DeviationKind::kLeadIn || kd == DeviationKind::kLeadOut ||
             kd == DeviationKind::kRewind) &&
            pt >= dev_[d].start_us && pt <= dev_[d].end_us) {
          b = EmissionBlock::kNotTracking;
        }
      }
    }
    const bool want = in_requested(t);
    if (b != EmissionBlock::kNone) {
      const double h = k + 1 < n_ ? us_to_s(track_t_us(k + 1) - track_t_us(k)) : 0.0;
      er.blocked_s[static_cast<std::size_t>(b)] += h;
      if (want && sf.requested != nullptr) {
        PlanError e = error_of(PlanErrorCode::kEmissionUnsafe);
        e.block = b;
        e.at = t;
        e.value = b == EmissionBlock::kSun ? sun_sep : beam.z;
        e.limit = b == EmissionBlock::kSun ? sf.sun_exclusion_deg : sf.min_emission_elevation_deg;
        if (b == EmissionBlock::kElevation || b == EmissionBlock::kHorizonMask) {
          e.value = std::asin(std::fmax(-1.0, std::fmin(1.0, beam.z))) * kRadToDeg;
        }
        return fail(e);
      }
    }
    const bool ok = want && b == EmissionBlock::kNone;
    if (ok) {
      if (!open) {
        open = true;
        open_at = pt;
      }
      last_ok = pt;
      er.min_sun_separation_deg = std::fmin(er.min_sun_separation_deg, sun_sep);
      er.min_elevation_deg = std::fmin(
          er.min_elevation_deg, std::asin(std::fmax(-1.0, std::fmin(1.0, beam.z))) * kRadToDeg);
      er.max_error_deg = std::fmax(er.max_error_deg, sep_deg(beam, s_[k].enu));
    } else if (open) {
      close(last_ok);
    }
  }
  if (open) close(last_ok);
  // Requested windows must lie inside the track.
  if (sf.requested != nullptr) {
    for (std::size_t i = 0; i < sf.requested_count; ++i) {
      if (sf.requested[i].start < rq_.track_start || sf.requested[i].end > rq_.track_end) {
        PlanError e = error_of(PlanErrorCode::kEmissionUnsafe);
        e.block = EmissionBlock::kOutsideTrack;
        e.at = sf.requested[i].start < rq_.track_start ? sf.requested[i].start
                                                       : sf.requested[i].end;
        return fail(e);
      }
    }
  }
  if (count > buf_.window_capacity) {
    PlanError e = error_of(PlanErrorCode::kWindowCapacity);
    e.needed = count;
    return fail(e);
  }
  er.windows = count;
  return er;
}

}  // namespace lazo::planner_impl
