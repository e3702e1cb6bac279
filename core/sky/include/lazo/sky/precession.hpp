// TEME <-> J2000 (EME2000): the rotation between the frame SGP4 outputs and the mean equator and
// equinox of J2000.0 that operator ephemerides (CCSDS OEM REF_FRAME EME2000, SpaceX MEME) use.
//
//   r_j2000 = P^T N^T R3(-eqe) r_teme            (Vallado et al. 2006, AIAA 2006-6753, sec. C;
//                                                 Vallado, Fundamentals, 4th ed., teme2eci)
//   P    IAU 1976 precession (Lieske et al. 1977): J2000 -> mean of date,
//        P = R3(-z) R2(theta) R3(-zeta), zeta/z/theta cubic in TT centuries from J2000.
//   N    IAU 1980 nutation (Seidelmann 1982, all 106 terms; table regenerated and checked by
//        scripts/gen_nut80_table.py): mean of date -> true of date,
//        N = R1(-(eps + deps)) R3(-dpsi) R1(eps), eps the IAU 1980 mean obliquity.
//   eqe  the equation of the equinoxes as TEME defines it: dpsi cos(eps), WITHOUT the 1994
//        "kinematic" terms (0.00264" sin Om + 0.000063" sin 2 Om): TEME's x axis is the mean
//        equinox projected on the true equator, and GMST82 (frames.hpp) turns it to PEF.
// No EOP corrections to nutation (ddpsi, ddeps): < 0.05" since 1990, i.e. < 1.7 m at 7000 km.
// Velocity: the same matrix. The matrix turns at ~1e-11 rad/s (precession) and ~4e-12 rad/s
// (nutation), which changes a LEO velocity by < 1e-7 km/s: neglected and documented.
//
// Agreement (tests/core/sky/test_precession.cpp): with ERFA's pmat76/nut80/obl80/numat to ~1e-15
// rad; with Skyfield's TEME -> GCRS (IAU 2000A/2006, frame bias, GAST94 complementary terms) to
// ~3e-7 rad in 2022 -- the IAU 2000 precession-rate correction (-0.30"/century) and the frame bias
// (0.023") make GCRS and EME2000 differ by that much, ~2 m at LEO radius.
//
// Freestanding: no heap, no exceptions, no I/O.
#pragma once

#include "lazo/base/math.hpp"  // Mat3, mul, mul_transposed
#include "lazo/sky/frames.hpp"
#include "lazo/time/instant.hpp"

namespace lazo {

// TT Julian centuries since J2000.0 (2000-01-01T12:00:00 TT).
double tt_centuries_j2000(Instant t);

// IAU 1976 precession matrix J2000 -> mean of date: r_mod = P r_j2000.
Mat3 precession76(double tt_centuries);

struct Nutation80 {
  double dpsi_rad;      // nutation in longitude
  double deps_rad;      // nutation in obliquity
  double eps_mean_rad;  // IAU 1980 mean obliquity of date
};
Nutation80 nutation80(double tt_centuries);
// Mean of date -> true of date: r_tod = N r_mod.
Mat3 nutation_matrix(const Nutation80& n);
// dpsi cos(eps_mean): the TEME equation of the equinoxes (no kinematic terms), rad.
inline double teme_equation_of_equinoxes_rad(const Nutation80& n) {
  return n.dpsi_rad * std::cos(n.eps_mean_rad);
}

// The whole rotation at instant t: r_j2000 = M r_teme (M orthonormal; its transpose goes back).
Mat3 teme_to_j2000_matrix(Instant t);
inline Vec3 teme_to_j2000(const Mat3& m, Vec3 r) { return mul(m, r); }
inline Vec3 j2000_to_teme(const Mat3& m, Vec3 r) { return mul_transposed(m, r); }
inline StateVector teme_to_j2000(const Mat3& m, const StateVector& s) {
  return {mul(m, s.r_km), mul(m, s.v_km_s)};
}
inline StateVector j2000_to_teme(const Mat3& m, const StateVector& s) {
  return {mul_transposed(m, s.r_km), mul_transposed(m, s.v_km_s)};
}

// Matrix helpers (row-major, rows = components of the result).
Mat3 mat_mul(const Mat3& a, const Mat3& b);
Mat3 mat_transpose(const Mat3& a);
// Coordinate rotations about x, y, z by angle (rad): the frame turns by +angle.
Mat3 rot1(double angle_rad);
Mat3 rot2(double angle_rad);
Mat3 rot3(double angle_rad);

}  // namespace lazo
