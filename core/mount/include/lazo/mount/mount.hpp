// Mounts: the axis model (degrees <-> microsteps, soft limits, rate/acceleration limits,
// backlash, home) and the kinematics of two-axis mounts (axis angles <-> pointing direction in
// the station's ENU frame), with the alignment of the mount base.
//
// Every mount lazo knows is a gimbal: a primary axis fixed to the base, a secondary axis carried
// by the primary and perpendicular to it, and a beam perpendicular to the secondary axis. In the
// base frame it is described by an orthonormal triad (P, U0, U90):
//
//   beam(a0, a1) = cos(a1) U(a0) + sin(a1) P,   U(a0) = cos(a0) U0 + sin(a0) U90
//
// a0 turns the beam about P, a1 lifts it from the plane perpendicular to P towards P. Inverse:
// a0 = atan2(d.U90, d.U0), a1 = atan2(d.P, |d - (d.P) P|). The only singular directions are
// +-P (a0 undefined there); the second solution of every direction is (a0 + 180, 180 - a1).
//
//   type           P (primary axis)        U0 (a0 = 0, a1 = 0)       U90 (a0 = 90)
//   kAzEl/Flip     up                      north                     east      (a0 = azimuth,
//                                                                              a1 = elevation)
//   kEquatorial    celestial pole          equator on the meridian   west      (a0 = hour angle,
//                  (0, cos lat, sin lat)   (0, -sin lat, cos lat)              a1 = declination)
//   kXyNorthSouth  north                   up                        east      (X tilts east,
//                                                                              Y tilts north)
//   kXyEastWest    east                    up                        north     (X tilts north,
//                                                                              Y tilts east)
//
// Singularities (docs/mounts.md): az-el at the zenith (keyhole: the azimuth rate grows like
// 1 / zenith distance), X-Y at the horizon along the primary axis, equatorial at the celestial
// poles (for a southern station the elevated pole is the south pole, a1 = -90).
//
// Alignment (below) rotates the base frame: d_enu = R d_base with
//   R = R_north(tilt_east) R_east(-tilt_north) R_up(-az_offset)
// i.e. the base is first turned in azimuth (its zero points at true azimuth az_offset_deg, east
// positive), then tilted so that its vertical leans towards north by tilt_north_deg and
// towards east by tilt_east_deg. The elevation index error el_index_deg is added to the
// secondary axis angle: true angle = axis angle + el_index_deg (every mount type).
//
// Freestanding: no heap, no exceptions, no I/O; errors are values with the axis and the value.
#pragma once

#include <cstddef>
#include <cstdint>

#include "lazo/base/math.hpp"
#include "lazo/base/result.hpp"
#include "lazo/mount/pointing.hpp"
#include "lazo/sky/frames.hpp"

namespace lazo {

// ---- Mount configuration (what a plan header and the board store) ---------------------------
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
  double home_deg = 0;  // axis angle at the home switch
  // Microsteps per axis revolution (reference mount: 400 * 16 * 1 = 6400 -> 0.05625 deg).
  [[nodiscard]] double microsteps_per_rev() const {
    return static_cast<double>(full_steps_per_rev) * static_cast<double>(microsteps) * gear_ratio;
  }
  [[nodiscard]] double deg_per_microstep() const { return 360.0 / microsteps_per_rev(); }
};

struct Alignment {
  double az_offset_deg = 0;   // mount azimuth zero relative to true north (east positive)
  double el_index_deg = 0;    // elevation encoder/home index error
  double tilt_north_deg = 0;  // base tilt: rotation of the base about the east axis
  double tilt_east_deg = 0;   // base tilt: rotation of the base about the north axis
};

struct MountConfig {
  MountType type = MountType::kAzEl;
  AxisConfig axis[2];  // [0] primary (az / HA / X), [1] secondary (el / dec / Y)
  Alignment alignment;
  // The fitted pointing model (pointing.hpp), applied on top of the alignment; empty by default.
  PointingModel model;
};

// Backlash (lost motion) between a motor and its load, in microsteps of the axis: the load
// stays put while the motor moves inside the play and is dragged along at its edges, so
// |motor - load| <= play / 2 always; after moving in direction d the load sits at
// motor - d play / 2. One model for the planner's compensation and replay (planner.hpp), the
// executor's approach move and the tests (docs/mounts.md, "Backlash").
struct BacklashLoad {
  double half_play = 0;
  double load = 0;
  // At rest with the motor at `motor`, last moved in direction last_dir (+1 / -1).
  static BacklashLoad engaged(double play_usteps, double motor, int last_dir) {
    return BacklashLoad{0.5 * play_usteps,
                        motor - static_cast<double>(last_dir) * 0.5 * play_usteps};
  }
  // The load after the motor moved (monotonically) to `motor`.
  double follow(double motor) {
    if (motor - load > half_play) load = motor - half_play;
    else if (load - motor > half_play) load = motor + half_play;
    return load;
  }
};

// ---- Axis model -------------------------------------------------------------------------------

enum class AxisErrorCode : std::uint8_t {
  kSteps,           // full_steps_per_rev or microsteps is 0
  kGearRatio,       // gear_ratio not finite or <= 0
  kDirection,       // direction is not +1 or -1
  kLimits,          // soft limits not finite, or min_deg >= max_deg
  kRate,            // max_rate_deg_s not finite or <= 0
  kAccel,           // max_accel_deg_s2 not finite or <= 0
  kBacklash,        // backlash_deg not finite, < 0 or > kMaxBacklashDeg
  kHome,            // home_deg not finite or outside the soft limits
  kMicrostepRange,  // a soft limit is beyond the int32 microstep range
};
const char* to_string(AxisErrorCode c);

struct AxisError {
  AxisErrorCode code;
  std::uint8_t axis;  // 0 primary, 1 secondary
  double value;       // the offending value (in the field's own unit)
};
// "1: direction must be +1 or -1 (0.000000)": the axis, the phrase, the value.
std::size_t describe(const AxisError& e, char* out, std::size_t cap);

inline constexpr double kMaxBacklashDeg = 5.0;

// Checks one axis; `axis` only labels the error.
Result<void, AxisError> validate_axis(const AxisConfig& a, std::uint8_t axis);

// Microsteps per degree of axis angle (reference mount: 6400 / 360 = 17.78).
inline double usteps_per_deg(const AxisConfig& a) { return a.microsteps_per_rev() / 360.0; }
// Axis angle (deg) -> microsteps from the axis zero (real-valued; direction applied), and back.
// Rates and accelerations convert with the same factor (no zero offset).
inline double usteps_from_deg(const AxisConfig& a, double deg) {
  return static_cast<double>(a.direction) * deg * usteps_per_deg(a);
}
inline double deg_from_usteps(const AxisConfig& a, double usteps) {
  return static_cast<double>(a.direction) * usteps / usteps_per_deg(a);
}
// The nearest whole microstep of an angle (saturating at the int32 range; validate_axis keeps
// every angle inside the soft limits far from it).
std::int32_t round_usteps(double usteps);
// The home position (the axis angle at the home switch) in microsteps.
inline std::int32_t home_usteps(const AxisConfig& a) {
  return round_usteps(usteps_from_deg(a, a.home_deg));
}

// What a limit check found: nothing, or which limit is exceeded and by how much.
enum class LimitKind : std::uint8_t { kNone, kBelowMin, kAboveMax, kRate, kAccel };
const char* to_string(LimitKind k);
struct LimitCheck {
  LimitKind kind = LimitKind::kNone;
  double value = 0;   // the position (deg), |rate| (deg/s) or |accel| (deg/s^2)
  double limit = 0;   // the limit it exceeds
  double excess = 0;  // by how much (>= 0, same unit)
  [[nodiscard]] bool ok() const { return kind == LimitKind::kNone; }
};
LimitCheck check_axis_position(const AxisConfig& a, double deg);
LimitCheck check_axis_motion(const AxisConfig& a, double rate_deg_s, double accel_deg_s2);

// ---- The reference mount (docs/reference.md "The mount")
// ------------------------------------------ 0.9 deg motors (400 steps/rev), 1/16 microstepping,
// direct drive: 6400 microsteps/rev = 0.05625 deg per microstep on both axes. Azimuth aligned to
// north by hand (home 0), elevation homed on a switch at 0 deg. Soft limits: azimuth -270..270 (a
// 540 deg cable wrap), elevation 0..90. Rate 30 deg/s (533 microsteps/s), acceleration 20 deg/s^2.
MountConfig reference_mount_config();

// ---- Kinematics ---------------------------------------------------------------------------------

enum class MountErrorCode : std::uint8_t {
  kAxis,       // an axis is invalid (axis_error says which and why)
  kType,       // unknown MountType
  kAlignment,  // alignment terms not finite or too large (|tilt|, |index| > 10 deg)
  kLatitude,   // kEquatorial: station latitude not finite or outside -90..90
  kModel,      // a present pointing-model term not finite or too large (kMaxModel*)
};
const char* to_string(MountErrorCode c);

struct MountError {
  MountErrorCode code;
  AxisError axis_error;  // for kAxis
  double value;          // the offending alignment term / latitude
};
// "invalid axis 1: direction must be +1 or -1 (0.000000)", "unknown mount type (3.000000)".
std::size_t describe(const MountError& e, char* out, std::size_t cap);

inline constexpr double kMaxTiltDeg = 10.0;
// Bounds of a present pointing-model term: every angle term (index, tilt, collimation,
// non-perpendicularity, flexure, harmonics) |value| <= kMaxModelAngleDeg, the step scales
// |value| <= kMaxModelScale (a 5 % gear-ratio error is a wrong configuration, not a model term).
// The model is a correction of small errors: its inverse starts from the ideal one.
inline constexpr double kMaxModelAngleDeg = 10.0;
inline constexpr double kMaxModelScale = 0.05;

struct AxisAngles {
  double deg[2];  // [0] primary (az / HA / X), [1] secondary (el / dec / Y), axis angles
};

// A mount with everything precomputed: the base triad rotated into ENU by the alignment (and
// tilted by the pointing model's kTilt0/kTilt1). With a pointing model (config.model, not
// empty) the angles in and out of forward/inverse/best_secondary_deg are the axis READINGS (what
// the step counts say); forward applies every present term exactly as pointing.hpp defines it,
// inverse and best_secondary_deg solve it by iteration from the ideal solution (to ~1e-10 deg).
// An empty model takes the closed-form path of a gimbal without one, bit for bit.
class MountModel {
 public:
  MountModel() = default;
  // station_lat_deg places the polar axis of kEquatorial; other types ignore it.
  static Result<MountModel, MountError> create(const MountConfig& config,
                                               double station_lat_deg = 0.0);

  // Axis angles (deg) -> unit pointing vector in ENU.
  [[nodiscard]] Vec3 forward(double a0_deg, double a1_deg) const;
  // ENU direction (any length > 0) -> axis angles. branch 0: a0 in (-180, 180], the secondary's
  // true angle in [-90, 90]; branch 1: (a0 + 180, 180 - a1), a0 again in (-180, 180].
  // With a model: the readings whose forward is the direction, near that ideal solution (a0 is
  // not wrapped when kScale0 is present: the reading is then not periodic in 360 deg). Within
  // about the collimation/non-perpendicularity of the singular directions a direction may be
  // out of reach; the result is then the readings that point closest to it.
  [[nodiscard]] AxisAngles inverse(Vec3 enu, int branch = 0) const;

  // For a fixed primary angle the beam sweeps a great circle; the secondary angle that brings
  // the beam closest to `enu` (a1 in (-180 - idx, 180 - idx]) and the angle (deg) left between
  // them (0 when the direction is on the circle). This is what a mount can do best while its
  // primary axis is held at a0 -- the basis of keyhole corner cutting.
  [[nodiscard]] double best_secondary_deg(double a0_deg, Vec3 enu, double* residual_deg) const;

  // The primary axis (ENU unit vector) and the angle (deg, 0..90) between a direction and the
  // nearest singular direction (+-primary axis).
  [[nodiscard]] Vec3 primary_axis() const { return p_; }
  [[nodiscard]] double singularity_distance_deg(Vec3 enu) const;
  // Whether the second solution is a legal configuration of this type (kAzEl: no, its
  // elevation axis stops at 90; the others: yes, subject to the soft limits).
  [[nodiscard]] bool second_branch_allowed() const;

  [[nodiscard]] const MountConfig& config() const { return cfg_; }
  [[nodiscard]] const AxisConfig& axis(int i) const { return cfg_.axis[i]; }

 private:
  MountConfig cfg_{};
  Vec3 p_{0, 0, 1};    // primary axis, ENU
  Vec3 u0_{0, 1, 0};   // beam at a0 = 0, true a1 = 0
  Vec3 u90_{1, 0, 0};  // beam at a0 = 90, true a1 = 0
  double index_deg_ = 0;

  // The pointing-model paths (config.model not empty).
  [[nodiscard]] AxisAngles true_angles(double r0_deg, double r1_deg) const;
  [[nodiscard]] Vec3 forward_model(double a0_deg, double a1_deg) const;
  [[nodiscard]] AxisAngles inverse_ideal(Vec3 enu, int branch) const;
  [[nodiscard]] AxisAngles inverse_model(Vec3 enu, int branch) const;
  [[nodiscard]] double best_secondary_ideal(double t0_deg, Vec3 enu, double* residual_deg) const;
  [[nodiscard]] double best_secondary_model(double a0_deg, Vec3 enu, double* residual_deg) const;
};

// The base rotation R (rows: ENU components) of an alignment: d_enu = R d_base.
Mat3 alignment_rotation(const Alignment& al);

// Angle (-180, 180] equivalent to deg.
double wrap180_deg(double deg);

}  // namespace lazo
