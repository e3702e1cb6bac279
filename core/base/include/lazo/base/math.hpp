// The small math every module shares: angle constants, 3-vectors and 3x3 matrices.
// Freestanding: constexpr and inline arithmetic only.
#pragma once

#include <cmath>

namespace lazo {

// ---- Angles ------------------------------------------------------------------------------
inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kTwoPi = 2.0 * kPi;
inline constexpr double kDegToRad = kPi / 180.0;
inline constexpr double kRadToDeg = 180.0 / kPi;
inline constexpr double kArcsecToRad = kPi / (180.0 * 3600.0);
inline constexpr double kRadToArcsec = 180.0 * 3600.0 / kPi;

// ---- 3-vectors -------------------------------------------------------------------
struct Vec3 {
  double x = 0;
  double y = 0;
  double z = 0;
};
constexpr Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
constexpr Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
constexpr Vec3 operator*(double k, Vec3 a) { return {k * a.x, k * a.y, k * a.z}; }
constexpr double dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
constexpr Vec3 cross(Vec3 a, Vec3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double norm(Vec3 a) { return std::sqrt(dot(a, a)); }
// Angle between two non-zero vectors, radians in [0, pi]; atan2 form, accurate near 0 and pi.
inline double angle_between_rad(Vec3 a, Vec3 b) { return std::atan2(norm(cross(a, b)), dot(a, b)); }
// From the arrays SGP4 writes (sgp4::StateTeme::r_km / v_km_s).
constexpr Vec3 vec3_from(const double (&a)[3]) { return {a[0], a[1], a[2]}; }

// A 3x3 matrix, rows first (a rotation: d_enu = R d_base in mount.hpp).
struct Mat3 {
  double m[3][3];
};
inline Vec3 mul(const Mat3& r, Vec3 v) {
  return {r.m[0][0] * v.x + r.m[0][1] * v.y + r.m[0][2] * v.z,
          r.m[1][0] * v.x + r.m[1][1] * v.y + r.m[1][2] * v.z,
          r.m[2][0] * v.x + r.m[2][1] * v.y + r.m[2][2] * v.z};
}
inline Vec3 mul_transposed(const Mat3& r, Vec3 v) {
  return {r.m[0][0] * v.x + r.m[1][0] * v.y + r.m[2][0] * v.z,
          r.m[0][1] * v.x + r.m[1][1] * v.y + r.m[2][1] * v.z,
          r.m[0][2] * v.x + r.m[1][2] * v.y + r.m[2][2] * v.z};
}

}  // namespace lazo
