// Axis model and mount kinematics. See mount.hpp and docs/mounts.md.
#include "lazo/mount/mount.hpp"

#include <cmath>
#include <cstdint>

#include "lazo/base/range.hpp"
#include "lazo/base/text.hpp"

namespace lazo {

namespace {

constexpr double kInt32Max = 2147483647.0;
constexpr double kInt32Min = -2147483648.0;

Mat3 product(const Mat3& a, const Mat3& b) {
  Mat3 r{};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      double s = 0;
      for (int k = 0; k < 3; ++k) s += a.m[i][k] * b.m[k][j];
      r.m[i][j] = s;
    }
  }
  return r;
}

// Active right-handed rotations about the ENU axes.
Mat3 rot_east(double deg) {  // about x (east)
  const double c = std::cos(deg * kDegToRad);
  const double s = std::sin(deg * kDegToRad);
  return Mat3{{{1, 0, 0}, {0, c, -s}, {0, s, c}}};
}
Mat3 rot_north(double deg) {  // about y (north)
  const double c = std::cos(deg * kDegToRad);
  const double s = std::sin(deg * kDegToRad);
  return Mat3{{{c, 0, s}, {0, 1, 0}, {-s, 0, c}}};
}
Mat3 rot_up(double deg) {  // about z (up)
  const double c = std::cos(deg * kDegToRad);
  const double s = std::sin(deg * kDegToRad);
  return Mat3{{{c, -s, 0}, {s, c, 0}, {0, 0, 1}}};
}

Vec3 scaled_unit(Vec3 v) {
  const double n = norm(v);
  return n > 0 ? (1.0 / n) * v : v;
}

// Gravity pulls the beam down in its vertical plane by `droop_deg` (the flexure term); at the
// zenith and nadir the droop (value * cos(elevation)) is zero and there is no such plane.
Vec3 droop(Vec3 b, double tf_deg) {
  const double horiz = std::sqrt(b.x * b.x + b.y * b.y);
  if (!(horiz > 0)) return b;
  const double d = tf_deg * horiz * kDegToRad;  // value * cos(elevation), rad
  const Vec3 up_t = (1.0 / horiz) * Vec3{-b.z * b.x, -b.z * b.y, horiz * horiz};  // towards up
  return std::cos(d) * b - std::sin(d) * up_t;
}

// Newton's iterations of the model's inverse and of its best secondary angle: each converges
// in 3-5 steps from the ideal solution (the terms are small); the cap only bounds a direction
// out of reach (inside the cone the collimation leaves around a singular direction).
constexpr int kModelMaxIterations = 30;
constexpr double kModelStepDeg = 1e-4;  // finite-difference step of the Jacobian
// A step that moves the beam by less than this (rad, 6e-13 deg, a few rounding errors of a unit
// vector) ends the iteration; the readings are then as exact as the direction determines them.
constexpr double kModelConvergedRad = 1e-14;

}  // namespace

// ---- Axis model -------------------------------------------------------------------------------

const char* to_string(AxisErrorCode c) {
  switch (c) {
    case AxisErrorCode::kSteps: return "full steps per revolution and microsteps must be > 0";
    case AxisErrorCode::kGearRatio: return "gear ratio must be a finite number > 0";
    case AxisErrorCode::kDirection: return "direction must be +1 or -1";
    case AxisErrorCode::kLimits: return "soft limits must be finite with min < max";
    case AxisErrorCode::kRate: return "rate limit must be a finite number > 0";
    case AxisErrorCode::kAccel: return "acceleration limit must be a finite number > 0";
    case AxisErrorCode::kBacklash: return "backlash must be finite, 0..5 deg";
    case AxisErrorCode::kHome: return "home position must lie within the soft limits";
    case AxisErrorCode::kMicrostepRange: return "soft limit beyond the int32 microstep range";
  }
  return "unknown axis error";
}

std::size_t describe(const AxisError& e, char* out, std::size_t cap) {
  TextWriter w(out, cap);
  w.put_uint(e.axis).put(": ").put(to_string(e.code)).put(" (").put_fixed(e.value, 6).put(")");
  return w.size();
}

Result<void, AxisError> validate_axis(const AxisConfig& a, std::uint8_t axis) {
  if (a.full_steps_per_rev == 0 || a.microsteps == 0) {
    return fail(AxisError{AxisErrorCode::kSteps, axis,
                          static_cast<double>(a.full_steps_per_rev == 0 ? a.full_steps_per_rev
                                                                        : a.microsteps)});
  }
  if (!positive(a.gear_ratio)) {
    return fail(AxisError{AxisErrorCode::kGearRatio, axis, a.gear_ratio});
  }
  if (a.direction != 1 && a.direction != -1) {
    return fail(AxisError{AxisErrorCode::kDirection, axis, static_cast<double>(a.direction)});
  }
  if (!finite(a.min_deg) || !finite(a.max_deg) || !(a.min_deg < a.max_deg)) {
    return fail(AxisError{AxisErrorCode::kLimits, axis, finite(a.min_deg) ? a.max_deg : a.min_deg});
  }
  if (!positive(a.max_rate_deg_s)) {
    return fail(AxisError{AxisErrorCode::kRate, axis, a.max_rate_deg_s});
  }
  if (!positive(a.max_accel_deg_s2)) {
    return fail(AxisError{AxisErrorCode::kAccel, axis, a.max_accel_deg_s2});
  }
  if (!within(a.backlash_deg, 0.0, kMaxBacklashDeg)) {
    return fail(AxisError{AxisErrorCode::kBacklash, axis, a.backlash_deg});
  }
  if (!within(a.home_deg, a.min_deg, a.max_deg)) {
    return fail(AxisError{AxisErrorCode::kHome, axis, a.home_deg});
  }
  // Leave room for the backlash offset and rounding: |limit| + 10 deg must fit in int32.
  const double k = usteps_per_deg(a);
  const double reach = (std::fmax(std::fabs(a.min_deg), std::fabs(a.max_deg)) + 10.0) * k;
  if (!(reach < kInt32Max)) {
    return fail(AxisError{AxisErrorCode::kMicrostepRange, axis,
                          std::fabs(a.min_deg) > std::fabs(a.max_deg) ? a.min_deg : a.max_deg});
  }
  return {};
}

std::int32_t round_usteps(double usteps) {
  const double r = std::nearbyint(usteps);
  if (!(r > kInt32Min)) return INT32_MIN;  // also NaN
  if (!(r < kInt32Max)) return INT32_MAX;
  return static_cast<std::int32_t>(r);
}

const char* to_string(LimitKind k) {
  switch (k) {
    case LimitKind::kNone: return "within limits";
    case LimitKind::kBelowMin: return "below the soft limit";
    case LimitKind::kAboveMax: return "above the soft limit";
    case LimitKind::kRate: return "over the rate limit";
    case LimitKind::kAccel: return "over the acceleration limit";
  }
  return "unknown limit";
}

LimitCheck check_axis_position(const AxisConfig& a, double deg) {
  LimitCheck c;
  if (!(deg >= a.min_deg)) {  // NaN counts as below
    c.kind = LimitKind::kBelowMin;
    c.value = deg;
    c.limit = a.min_deg;
    c.excess = a.min_deg - deg;
  } else if (deg > a.max_deg) {
    c.kind = LimitKind::kAboveMax;
    c.value = deg;
    c.limit = a.max_deg;
    c.excess = deg - a.max_deg;
  }
  return c;
}

LimitCheck check_axis_motion(const AxisConfig& a, double rate_deg_s, double accel_deg_s2) {
  LimitCheck c;
  const double r = std::fabs(rate_deg_s);
  const double acc = std::fabs(accel_deg_s2);
  if (!(r <= a.max_rate_deg_s)) {
    c.kind = LimitKind::kRate;
    c.value = r;
    c.limit = a.max_rate_deg_s;
    c.excess = r - a.max_rate_deg_s;
  } else if (!(acc <= a.max_accel_deg_s2)) {
    c.kind = LimitKind::kAccel;
    c.value = acc;
    c.limit = a.max_accel_deg_s2;
    c.excess = acc - a.max_accel_deg_s2;
  }
  return c;
}

MountConfig reference_mount_config() {
  MountConfig m;
  m.type = MountType::kAzEl;
  for (AxisConfig& a : m.axis) {
    a.full_steps_per_rev = 400;
    a.microsteps = 16;
    a.gear_ratio = 1.0;
    a.direction = 1;
    a.max_rate_deg_s = 30.0;
    a.max_accel_deg_s2 = 20.0;
    a.backlash_deg = 0.0;
    a.home_deg = 0.0;
  }
  m.axis[0].min_deg = -270.0;
  m.axis[0].max_deg = 270.0;
  m.axis[1].min_deg = 0.0;
  m.axis[1].max_deg = 90.0;
  m.alignment = Alignment{};
  return m;
}

// ---- Kinematics ---------------------------------------------------------------------------------

const char* to_string(MountType t) {
  switch (t) {
    case MountType::kAzEl: return "az-el";
    case MountType::kAzElFlip: return "az-el-flip";
    case MountType::kEquatorial: return "equatorial";
    case MountType::kXyNorthSouth: return "xy-ns";
    case MountType::kXyEastWest: return "xy-ew";
  }
  return "unknown";
}

const char* to_string(MountErrorCode c) {
  switch (c) {
    case MountErrorCode::kAxis: return "invalid axis";
    case MountErrorCode::kType: return "unknown mount type";
    case MountErrorCode::kAlignment: return "alignment terms must be finite, tilt/index <= 10 deg";
    case MountErrorCode::kLatitude: return "equatorial mount needs a latitude in -90..90 deg";
    case MountErrorCode::kModel:
      return "pointing-model terms must be finite, angles <= 10 deg, step scales <= 0.05";
  }
  return "unknown mount error";
}

std::size_t describe(const MountError& e, char* out, std::size_t cap) {
  TextWriter w(out, cap);
  w.put(to_string(e.code));
  if (e.code != MountErrorCode::kAxis) {
    w.put(" (").put_fixed(e.value, 6).put(")");
    return w.size();
  }
  w.put(" ");
  const std::size_t n = w.size();
  if (n + 1 < cap) return n + describe(e.axis_error, out + n, cap - n);
  return n;
}

double wrap180_deg(double deg) {
  double d = std::fmod(deg, 360.0);
  if (d > 180.0) d -= 360.0;
  if (d <= -180.0) d += 360.0;
  return d;
}

Mat3 alignment_rotation(const Alignment& al) {
  return product(rot_north(al.tilt_east_deg),
                 product(rot_east(-al.tilt_north_deg), rot_up(-al.az_offset_deg)));
}

Result<MountModel, MountError> MountModel::create(const MountConfig& config,
                                                  double station_lat_deg) {
  for (std::uint8_t i = 0; i < 2; ++i) {
    const auto ok = validate_axis(config.axis[i], i);
    if (!ok) return fail(MountError{MountErrorCode::kAxis, ok.error(), config.axis[i].min_deg});
  }
  const Alignment& al = config.alignment;
  const double terms[4] = {al.az_offset_deg, al.el_index_deg, al.tilt_north_deg, al.tilt_east_deg};
  for (double t : terms) {
    if (!finite(t)) return fail(MountError{MountErrorCode::kAlignment, {}, t});
  }
  for (int k = 1; k < 4; ++k) {  // the azimuth offset is any angle, the tilts are small
    if (!within(terms[k], -kMaxTiltDeg, kMaxTiltDeg)) {
      return fail(MountError{MountErrorCode::kAlignment, {}, terms[k]});
    }
  }

  const PointingModel& pm = config.model;
  for (int i = 0; i < kPointingTermCount; ++i) {
    const auto t = static_cast<PointingTerm>(i);
    if (!pm.has(t)) continue;
    const double v = pm.get(t);
    const bool scale = t == PointingTerm::kScale0 || t == PointingTerm::kScale1;
    // The bound as the model stores it (float): a term set to the bound is accepted.
    const double bound = static_cast<float>(scale ? kMaxModelScale : kMaxModelAngleDeg);
    if (!within(v, -bound, bound)) {
      return fail(MountError{MountErrorCode::kModel, {}, v});
    }
  }

  // The triad in the base frame (ENU of a perfectly aligned base).
  Vec3 p{}, u0{}, u90{};
  switch (config.type) {
    case MountType::kAzEl:
    case MountType::kAzElFlip:
      p = {0, 0, 1};
      u0 = {0, 1, 0};
      u90 = {1, 0, 0};
      break;
    case MountType::kEquatorial: {
      if (!within(station_lat_deg, -90.0, 90.0)) {
        return fail(MountError{MountErrorCode::kLatitude, {}, station_lat_deg});
      }
      const double sl = std::sin(station_lat_deg * kDegToRad);
      const double cl = std::cos(station_lat_deg * kDegToRad);
      p = {0, cl, sl};    // north celestial pole
      u0 = {0, -sl, cl};  // the celestial equator on the upper meridian
      u90 = {-1, 0, 0};   // west: hour angle grows westwards
      break;
    }
    case MountType::kXyNorthSouth:
      p = {0, 1, 0};
      u0 = {0, 0, 1};
      u90 = {1, 0, 0};
      break;
    case MountType::kXyEastWest:
      p = {1, 0, 0};
      u0 = {0, 0, 1};
      u90 = {0, 1, 0};
      break;
    default: return fail(MountError{MountErrorCode::kType, {}, static_cast<double>(config.type)});
  }
  const Mat3 r = alignment_rotation(al);
  MountModel m;
  m.cfg_ = config;
  m.p_ = mul(r, p);
  m.u0_ = mul(r, u0);
  m.u90_ = mul(r, u90);
  m.index_deg_ = al.el_index_deg;
  // The model's tilts of the primary axis: towards U0 (about U90), then towards U90 (about U0).
  if (pm.has(PointingTerm::kTilt0)) {
    const double t = pm.get(PointingTerm::kTilt0) * kDegToRad;
    const Vec3 p0 = m.p_;
    m.p_ = std::cos(t) * p0 + std::sin(t) * m.u0_;
    m.u0_ = std::cos(t) * m.u0_ - std::sin(t) * p0;
  }
  if (pm.has(PointingTerm::kTilt1)) {
    const double t = pm.get(PointingTerm::kTilt1) * kDegToRad;
    const Vec3 p0 = m.p_;
    m.p_ = std::cos(t) * p0 + std::sin(t) * m.u90_;
    m.u90_ = std::cos(t) * m.u90_ - std::sin(t) * p0;
  }
  return m;
}

Vec3 MountModel::forward(double a0_deg, double a1_deg) const {
  if (!cfg_.model.empty()) return forward_model(a0_deg, a1_deg);
  const double a0 = a0_deg * kDegToRad;
  const double a1 = (a1_deg + index_deg_) * kDegToRad;
  const double c0 = std::cos(a0);
  const double s0 = std::sin(a0);
  const double c1 = std::cos(a1);
  const double s1 = std::sin(a1);
  return {c1 * (c0 * u0_.x + s0 * u90_.x) + s1 * p_.x, c1 * (c0 * u0_.y + s0 * u90_.y) + s1 * p_.y,
          c1 * (c0 * u0_.z + s0 * u90_.z) + s1 * p_.z};
}

AxisAngles MountModel::inverse(Vec3 enu, int branch) const {
  if (!cfg_.model.empty()) return inverse_model(enu, branch);
  return inverse_ideal(enu, branch);
}

AxisAngles MountModel::inverse_ideal(Vec3 enu, int branch) const {
  const double du0 = dot(enu, u0_);
  const double du90 = dot(enu, u90_);
  const double dp = dot(enu, p_);
  const double a0 = std::atan2(du90, du0) * kRadToDeg;
  const double a1_true = std::atan2(dp, std::sqrt(du0 * du0 + du90 * du90)) * kRadToDeg;
  if (branch == 0) return AxisAngles{{a0, a1_true - index_deg_}};
  return AxisAngles{{wrap180_deg(a0 + 180.0), 180.0 - a1_true - index_deg_}};
}

double MountModel::best_secondary_deg(double a0_deg, Vec3 enu, double* residual_deg) const {
  if (!cfg_.model.empty()) return best_secondary_model(a0_deg, enu, residual_deg);
  return best_secondary_ideal(a0_deg, enu, residual_deg);
}

double MountModel::best_secondary_ideal(double a0_deg, Vec3 enu, double* residual_deg) const {
  const double a0 = a0_deg * kDegToRad;
  const double c0 = std::cos(a0);
  const double s0 = std::sin(a0);
  const Vec3 u = c0 * u0_ + s0 * u90_;
  const Vec3 n = (-s0) * u0_ + c0 * u90_;  // the secondary axis: normal of the swept circle
  const double du = dot(enu, u);
  const double dp = dot(enu, p_);
  if (residual_deg != nullptr) {
    *residual_deg = std::atan2(std::fabs(dot(enu, n)), std::sqrt(du * du + dp * dp)) * kRadToDeg;
  }
  return std::atan2(dp, du) * kRadToDeg - index_deg_;
}

// ---- The pointing model (pointing.hpp) --------------------------------------------------------

AxisAngles MountModel::true_angles(double r0_deg, double r1_deg) const {
  const PointingModel& pm = cfg_.model;
  using T = PointingTerm;
  double h0 = 0, h1 = 0;
  if (pm.has(T::kHarm0Sin2) || pm.has(T::kHarm0Cos2) || pm.has(T::kHarm1Sin2) ||
      pm.has(T::kHarm1Cos2)) {
    const double s2 = std::sin(2.0 * r0_deg * kDegToRad);
    const double c2 = std::cos(2.0 * r0_deg * kDegToRad);
    h0 = pm.get(T::kHarm0Sin2) * s2 + pm.get(T::kHarm0Cos2) * c2;
    h1 = pm.get(T::kHarm1Sin2) * s2 + pm.get(T::kHarm1Cos2) * c2;
  }
  return AxisAngles{{r0_deg * (1.0 + pm.get(T::kScale0)) + pm.get(T::kIndex0) + h0,
                     r1_deg * (1.0 + pm.get(T::kScale1)) + pm.get(T::kIndex1) + index_deg_ + h1}};
}

Vec3 MountModel::forward_model(double a0_deg, double a1_deg) const {
  const PointingModel& pm = cfg_.model;
  const AxisAngles t = true_angles(a0_deg, a1_deg);
  const double t0 = t.deg[0];
  const double t1 = t.deg[1];
  const double c0 = std::cos(t0 * kDegToRad);
  const double s0 = std::sin(t0 * kDegToRad);
  const Vec3 u = c0 * u0_ + s0 * u90_;
  Vec3 axis = (-s0) * u0_ + c0 * u90_;  // the secondary axis
  Vec3 lift = p_;                       // where the secondary lifts the beam to (a1 = 90)
  if (pm.has(PointingTerm::kNonPerp)) {
    // The secondary axis tilted towards P -- its end on the side of decreasing a0, so that a
    // positive value moves the beam towards increasing a0 by value * tan(a1), TPOINT's sense
    // for NP (docs/pointing-model.md) -- and the beam's circle perpendicular to it.
    const double np = pm.get(PointingTerm::kNonPerp) * kDegToRad;
    const Vec3 n = axis;
    axis = std::cos(np) * n - std::sin(np) * p_;
    lift = std::cos(np) * p_ + std::sin(np) * n;
  }
  Vec3 b = std::cos(t1 * kDegToRad) * u + std::sin(t1 * kDegToRad) * lift;
  if (pm.has(PointingTerm::kCollimation)) {
    // Towards the secondary axis's end on the side of increasing a0: value * sec(a1) in a0.
    const double c = pm.get(PointingTerm::kCollimation) * kDegToRad;
    b = std::cos(c) * b + std::sin(c) * axis;
  }
  if (pm.has(PointingTerm::kFlexure)) b = droop(b, pm.get(PointingTerm::kFlexure));
  return b;
}

AxisAngles MountModel::inverse_model(Vec3 enu, int branch) const {
  const PointingModel& pm = cfg_.model;
  using T = PointingTerm;
  const Vec3 d = scaled_unit(enu);
  // Start: the ideal gimbal (tilted triad, index terms) read back through index and scale.
  const AxisAngles ideal = inverse_ideal(d, branch);
  double r0 = (ideal.deg[0] - pm.get(T::kIndex0)) / (1.0 + pm.get(T::kScale0));
  double r1 = (ideal.deg[1] - pm.get(T::kIndex1)) / (1.0 + pm.get(T::kScale1));
  // Gauss-Newton on |d - forward(r0, r1)|^2 with a forward-difference Jacobian.
  for (int it = 0; it < kModelMaxIterations; ++it) {
    const Vec3 f = forward_model(r0, r1);
    const Vec3 e = d - f;
    const Vec3 j0 = (1.0 / kModelStepDeg) * (forward_model(r0 + kModelStepDeg, r1) - f);
    const Vec3 j1 = (1.0 / kModelStepDeg) * (forward_model(r0, r1 + kModelStepDeg) - f);
    const double a00 = dot(j0, j0);
    const double a01 = dot(j0, j1);
    const double a11 = dot(j1, j1);
    const double det = a00 * a11 - a01 * a01;
    if (!(det > 1e-20 * a00 * a11)) break;  // at a singular direction: keep the last
    const double b0 = dot(j0, e);
    const double b1 = dot(j1, e);
    const double d0 = (a11 * b0 - a01 * b1) / det;
    const double d1 = (a00 * b1 - a01 * b0) / det;
    if (!finite(d0) || !finite(d1)) break;
    r0 += d0;
    r1 += d1;
    if (std::fabs(d0) * std::sqrt(a00) + std::fabs(d1) * std::sqrt(a11) < kModelConvergedRad) break;
  }
  if (!pm.has(T::kScale0)) r0 = wrap180_deg(r0);
  return AxisAngles{{r0, r1}};
}

double MountModel::best_secondary_model(double a0_deg, Vec3 enu, double* residual_deg) const {
  const PointingModel& pm = cfg_.model;
  using T = PointingTerm;
  const Vec3 d = scaled_unit(enu);
  // The true primary angle (it does not depend on the secondary) and the secondary's at 0.
  const AxisAngles t_of_zero = true_angles(a0_deg, 0.0);
  const double t0 = t_of_zero.deg[0];
  const double t1_of_zero = t_of_zero.deg[1];
  // Start: the ideal gimbal's best true angle at t0, read back through index and scale.
  const double ideal = best_secondary_ideal(t0, d, nullptr) + index_deg_;
  double r1 = (ideal - t1_of_zero) / (1.0 + pm.get(T::kScale1));
  // Newton along the beam's (nearly great) circle: the step is the angle from the beam to the
  // direction's projection on the circle's tangent, over the beam's angular rate.
  Vec3 f = forward_model(a0_deg, r1);
  for (int it = 0; it < kModelMaxIterations; ++it) {
    const Vec3 j = (0.5 / kModelStepDeg) * (forward_model(a0_deg, r1 + kModelStepDeg) -
                                            forward_model(a0_deg, r1 - kModelStepDeg));
    const Vec3 jt = j - dot(j, f) * f;
    const double rate = norm(jt);  // rad of beam per deg of reading
    if (!(rate > 0)) break;
    const double step = std::atan2(dot((1.0 / rate) * jt, d), dot(f, d)) / rate;
    if (!finite(step)) break;
    r1 += step;
    f = forward_model(a0_deg, r1);
    if (std::fabs(step) * rate < kModelConvergedRad) break;
  }
  if (residual_deg != nullptr) *residual_deg = angle_between_rad(f, d) * kRadToDeg;
  return r1;
}

double MountModel::singularity_distance_deg(Vec3 enu) const {
  return std::atan2(norm(cross(enu, p_)), std::fabs(dot(enu, p_))) * kRadToDeg;
}

bool MountModel::second_branch_allowed() const { return cfg_.type != MountType::kAzEl; }

}  // namespace lazo
