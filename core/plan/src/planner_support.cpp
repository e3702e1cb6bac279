// Planner support: sampled tracks, horizon masks, keyframe replay, names and error text.
#include <cmath>
#include <cstdint>

#include "lazo/base/text.hpp"
#include "lazo/plan/planner.hpp"

namespace lazo {

namespace {

Vec3 unit(Vec3 v) {
  const double n = norm(v);
  return n > 0 ? (1.0 / n) * v : v;
}

Vec3 sample_vec(const SampledTrack& s, std::size_t k) {
  if (s.enu != nullptr) return unit(s.enu[k]);
  return enu_unit_from_az_el(s.az_deg[k], s.el_deg[k]);
}

double seconds_between(Instant a, Instant b) { return static_cast<double>(b - a) * 1e-6; }

// Tangent (per second) at sample k from its neighbours (three-point, non-uniform).
Vec3 tangent(const SampledTrack& s, std::size_t k) {
  const std::size_t n = s.count;
  if (n < 2) return Vec3{};
  if (n == 2)
    return (1.0 / seconds_between(s.t[0], s.t[1])) * (sample_vec(s, 1) - sample_vec(s, 0));
  std::size_t i0 = k == 0 ? 0 : (k == n - 1 ? n - 3 : k - 1);
  const Vec3 f0 = sample_vec(s, i0);
  const Vec3 f1 = sample_vec(s, i0 + 1);
  const Vec3 f2 = sample_vec(s, i0 + 2);
  const double h1 = seconds_between(s.t[i0], s.t[i0 + 1]);
  const double h2 = seconds_between(s.t[i0 + 1], s.t[i0 + 2]);
  double c0, c1, c2;
  if (k == i0) {  // first point of the stencil
    c0 = -(2 * h1 + h2) / (h1 * (h1 + h2));
    c1 = (h1 + h2) / (h1 * h2);
    c2 = -h1 / (h2 * (h1 + h2));
  } else if (k == i0 + 1) {  // middle
    c0 = -h2 / (h1 * (h1 + h2));
    c1 = (h2 - h1) / (h1 * h2);
    c2 = h1 / (h2 * (h1 + h2));
  } else {  // last
    c0 = h2 / (h1 * (h1 + h2));
    c1 = -(h1 + h2) / (h1 * h2);
    c2 = (2 * h2 + h1) / (h2 * (h1 + h2));
  }
  return c0 * f0 + c1 * f1 + c2 * f2;
}

}  // namespace

Result<Vec3, TrackGap> SampledTrack::operator()(Instant at) const {
  if (t == nullptr || count == 0 || (enu == nullptr && (az_deg == nullptr || el_deg == nullptr))) {
    return fail(TrackGap::kUnavailable);
  }
  if (at < t[0] || at > t[count - 1]) return fail(TrackGap::kOutside);
  if (count == 1) return sample_vec(*this, 0);
  // The interval [t[k], t[k+1]] holding `at`.
  std::size_t lo = 0;
  std::size_t hi = count - 1;
  while (hi - lo > 1) {
    const std::size_t mid = lo + (hi - lo) / 2;
    if (t[mid] <= at) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  const double h = seconds_between(t[lo], t[lo + 1]);
  if (!(h > 0)) return fail(TrackGap::kUnavailable);
  const double s = seconds_between(t[lo], at) / h;
  const double s2 = s * s;
  const double s3 = s2 * s;
  const double h00 = 2 * s3 - 3 * s2 + 1;
  const double h10 = s3 - 2 * s2 + s;
  const double h01 = -2 * s3 + 3 * s2;
  const double h11 = s3 - s2;
  const Vec3 p = h00 * sample_vec(*this, lo) + (h10 * h) * tangent(*this, lo) +
                 h01 * sample_vec(*this, lo + 1) + (h11 * h) * tangent(*this, lo + 1);
  if (!(norm(p) > 0)) return fail(TrackGap::kUnavailable);
  return unit(p);
}

const char* to_string(TrackGap g) {
  switch (g) {
    case TrackGap::kOutside: return "outside the track's span";
    case TrackGap::kUnavailable: return "no direction there";
  }
  return "unknown track gap";
}

double horizon_mask_elevation_deg(const HorizonMask& mask, double az_deg) {
  if (mask.count == 0 || mask.az_deg == nullptr || mask.el_deg == nullptr) return -90.0;
  if (mask.count == 1) return mask.el_deg[0];
  double az = std::fmod(az_deg, 360.0);
  if (az < 0) az += 360.0;
  const std::size_t n = mask.count;
  // Between the last and the first point the mask wraps through 360.
  std::size_t k = n - 1;
  for (std::size_t i = 0; i < n; ++i) {
    if (mask.az_deg[i] <= az) {
      k = i;
    } else {
      break;
    }
  }
  const bool before_first = az < mask.az_deg[0];
  const std::size_t a = before_first ? n - 1 : k;
  const std::size_t b = (a + 1) % n;
  double az_a = mask.az_deg[a];
  double az_b = mask.az_deg[b];
  double x = az;
  if (az_b <= az_a) az_b += 360.0;  // wrapping interval
  if (x < az_a) x += 360.0;
  const double span = az_b - az_a;
  const double f = span > 0 ? (x - az_a) / span : 0.0;
  return mask.el_deg[a] + f * (mask.el_deg[b] - mask.el_deg[a]);
}

std::size_t plan_scratch_count(Instant track_start, Instant track_end, std::int64_t grid_step_us) {
  const std::int64_t dur = track_end - track_start;
  if (dur <= 0 || grid_step_us <= 0) return 0;
  const std::int64_t n = dur / grid_step_us + 1 + (dur % grid_step_us != 0 ? 1 : 0);
  return static_cast<std::size_t>(n);
}

PlanView make_plan_view(const PlanResult& result, const PlanBuffers& buffers, PlanHeader header) {
  header.start = result.start;
  PlanView v{};
  v.header = header;
  v.keyframes = buffers.keyframes;
  v.keyframe_count = result.keyframe_count;
  v.windows = buffers.windows;
  v.window_count = result.window_count;
  return v;
}

KeyframeState keyframe_state(const Keyframe* kf, std::size_t n, int axis, std::int64_t t_us) {
  if (n == 0) return {0, 0};
  const auto ax = static_cast<std::size_t>(axis);
  if (t_us <= kf[0].t_us) return {kf[0].pos_usteps[ax], 0.0};
  if (t_us >= kf[n - 1].t_us) return {kf[n - 1].pos_usteps[ax], 0.0};
  const std::size_t lo = find_keyframe_segment(kf, n, t_us);  // < n - 1: t < t_last
  const Keyframe& a = kf[lo];
  const Keyframe& b = kf[lo + 1];
  const double h = static_cast<double>(b.t_us - a.t_us) * 1e-6;
  const double s = static_cast<double>(t_us - a.t_us) / static_cast<double>(b.t_us - a.t_us);
  const double p0 = a.pos_usteps[ax];
  const double dp = b.pos_usteps[ax] - p0;
  const double r0 = static_cast<double>(a.rate_usteps_s[ax]);
  const double r1 = static_cast<double>(b.rate_usteps_s[ax]);
  const double c1 = h * r0;
  const double c2 = 3 * dp - 2 * h * r0 - h * r1;
  const double c3 = -2 * dp + h * r0 + h * r1;
  return {p0 + s * (c1 + s * (c2 + s * c3)), (c1 + s * (2 * c2 + s * 3 * c3)) / h};
}

AxisAngles keyframe_axis_deg(const MountModel& mount, const Keyframe* kf, std::size_t n,
                             std::int64_t t_us) {
  AxisAngles a{};
  for (int i = 0; i < 2; ++i) {
    a.deg[i] = deg_from_usteps(mount.axis(i), keyframe_state(kf, n, i, t_us).pos_usteps);
  }
  return a;
}

// ---- Names and text
// -------------------------------------------------------------------------------

const char* to_string(DeviationKind k) {
  switch (k) {
    case DeviationKind::kKeyhole: return "keyhole";
    case DeviationKind::kAxisLimit: return "axis-limit";
    case DeviationKind::kRewind: return "rewind";
    case DeviationKind::kLeadIn: return "lead-in";
    case DeviationKind::kLeadOut: return "lead-out";
  }
  return "unknown";
}

const char* to_string(EmissionBlock b) {
  switch (b) {
    case EmissionBlock::kNone: return "allowed";
    case EmissionBlock::kSun: return "inside the Sun exclusion cone";
    case EmissionBlock::kElevation: return "below the minimum emission elevation";
    case EmissionBlock::kHorizonMask: return "below the horizon mask";
    case EmissionBlock::kForbidden: return "inside a forbidden time window";
    case EmissionBlock::kPointingError: return "pointing error above the emission limit";
    case EmissionBlock::kNotTracking: return "not tracking (rewind or lead-in/out)";
    case EmissionBlock::kOutsideTrack: return "outside the track";
  }
  return "unknown";
}

const char* to_string(PlanErrorCode c) {
  switch (c) {
    case PlanErrorCode::kInvalidMount: return "invalid mount";
    case PlanErrorCode::kInvalidRequest: return "invalid request";
    case PlanErrorCode::kInvalidSettings: return "planner setting out of range";
    case PlanErrorCode::kInvalidSafety: return "invalid safety settings";
    case PlanErrorCode::kTrack: return "track not available";
    case PlanErrorCode::kScratchCapacity: return "scratch buffer too small";
    case PlanErrorCode::kKeyframeCapacity: return "keyframe buffer too small";
    case PlanErrorCode::kWindowCapacity: return "window buffer too small";
    case PlanErrorCode::kPositionLimit: return "soft limit exceeded";
    case PlanErrorCode::kNoShiftFits: return "no k*360 shift fits the soft limits (rewind needed)";
    case PlanErrorCode::kKeyhole: return "keyhole: track exceeds the axis limits";
    case PlanErrorCode::kKeyholeError: return "keyhole: pointing error above the allowed maximum";
    case PlanErrorCode::kInfeasible: return "no feasible trajectory";
    case PlanErrorCode::kEmissionUnsafe: return "requested emission window is not safe";
    case PlanErrorCode::kVerification: return "stored plan fails verification";
    case PlanErrorCode::kTooManyDeviations: return "too many keyholes/rewinds in one pass";
  }
  return "unknown plan error";
}

std::size_t describe(const PlanError& e, char* out, std::size_t cap) {
  TextWriter w(out, cap);
  w.put(to_string(e.code));
  switch (e.code) {
    case PlanErrorCode::kInvalidMount: {
      w.put(": ");
      const std::size_t n = w.size();
      return n + 1 < cap ? n + describe(e.mount, out + n, cap - n) : n;
    }
    case PlanErrorCode::kInvalidSettings:
    case PlanErrorCode::kInvalidSafety:
    case PlanErrorCode::kInvalidRequest:
      w.put(" (value ");
      w.put_fixed(e.value, 6);
      w.put(")");
      break;
    case PlanErrorCode::kTrack:
      w.put(" at ");
      put_iso8601(w, e.at, 3);
      break;
    case PlanErrorCode::kScratchCapacity:
    case PlanErrorCode::kKeyframeCapacity:
    case PlanErrorCode::kWindowCapacity:
      w.put(": ").put_uint(e.needed).put(" entries needed");
      break;
    case PlanErrorCode::kPositionLimit:
      w.put(": axis ").put_uint(e.axis).put(" reaches ");
      w.put_fixed(e.value, 4);
      w.put(" deg at ");
      put_iso8601(w, e.at, 3);
      w.put(", ").put(to_string(e.limit_kind)).put(" ");
      w.put_fixed(e.limit, 4);
      w.put(" deg by ");
      w.put_fixed(std::fabs(e.value - e.limit), 4);
      w.put(" deg");
      break;
    case PlanErrorCode::kNoShiftFits:
      w.put(": the primary axis spans ");
      w.put_fixed(e.value, 3);
      w.put(" .. ");
      w.put_fixed(e.value2, 3);
      w.put(" deg, soft limits allow ");
      w.put_fixed(e.limit, 3);
      w.put(" deg of travel; the track crosses the limit at ");
      put_iso8601(w, e.at, 3);
      break;
    case PlanErrorCode::kKeyhole:
    case PlanErrorCode::kInfeasible:
      w.put(": axis ").put_uint(e.axis).put(" needs ");
      w.put_fixed(e.value, 3);
      w.put(e.limit_kind == LimitKind::kAccel ? " deg/s^2" : " deg/s");
      w.put(" (limit ");
      w.put_fixed(e.limit, 3);
      w.put(") at ");
      put_iso8601(w, e.at, 3);
      break;
    case PlanErrorCode::kKeyholeError:
      w.put(": ");
      w.put_fixed(e.value, 4);
      w.put(" deg > ");
      w.put_fixed(e.limit, 4);
      w.put(" deg around ");
      put_iso8601(w, e.at, 3);
      break;
    case PlanErrorCode::kEmissionUnsafe:
      w.put(": ").put(to_string(e.block)).put(" at ");
      put_iso8601(w, e.at, 3);
      if (e.block == EmissionBlock::kSun) {
        w.put(" (beam ");
        w.put_fixed(e.value, 3);
        w.put(" deg from the Sun, cone ");
        w.put_fixed(e.limit, 3);
        w.put(" deg)");
      } else if (e.block == EmissionBlock::kElevation || e.block == EmissionBlock::kHorizonMask) {
        w.put(" (elevation ");
        w.put_fixed(e.value, 3);
        w.put(" deg, limit ");
        w.put_fixed(e.limit, 3);
        w.put(" deg)");
      }
      break;
    case PlanErrorCode::kVerification:
      w.put(": axis ").put_uint(e.axis).put(" ").put(to_string(e.limit_kind)).put(": ");
      w.put_fixed(e.value, 4);
      w.put(" vs ");
      w.put_fixed(e.limit, 4);
      w.put(" at ");
      put_iso8601(w, e.at, 3);
      break;
    case PlanErrorCode::kTooManyDeviations: break;
  }
  return w.size();
}

}  // namespace lazo
