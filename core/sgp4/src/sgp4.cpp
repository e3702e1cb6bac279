// SGP4: initialisation, the near-earth propagation and the parts shared with deep space
// (Kepler's equation, short-period periodics, orientation). Deep-space terms: sgp4_deep.cpp.
//
// Equations are from Hoots & Roehrich, Spacetrack Report #3 (1980), section 6 (SGP4) and
// section 10 (DEEP), with the corrections of Vallado, Crawford, Hujsak & Kelso, AIAA 2006-6753
// (the "improved" reference). Each intermediate is one named constant; its STR#3 symbol is in
// the comment (docs/sgp4.md has the full table). Operation order inside each expression
// follows the reference so that results agree to the last bits where the libm agrees.
#include "lazo/sgp4/sgp4.hpp"

#include <cmath>
#include <cstdint>
#include <limits>

#include <type_traits>

#include "lazo/base/range.hpp"
#include "lazo/base/text.hpp"
#include "sgp4_math.hpp"

namespace lazo::sgp4 {
namespace {

// 1.5e-12: the reference's guard against 1 + cos(i) = 0 (i = 180 deg) in xlcof.
constexpr double kRetrogradeGuard = 1.5e-12;

// JD of 1949-12-31 00:00 UTC.
constexpr double kJdSgp4Origin = 2433281.5;

constexpr double pow4(double x) { return x * x * x * x; }

// A failed propagation: its code, and quiet NaNs for the state.
// LAZO-DEVIATION: a failed propagation (any code but kDecayed) carries NaNs, where the C++
// reference leaves its output untouched (python-sgp4 also returns NaNs).
Result<StateTeme, PropagationError> failure(Status code) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  return fail(PropagationError{code, StateTeme{{nan, nan, nan}, {nan, nan, nan}}});
}

double epoch_days_1950(Instant epoch) {
  const std::int64_t us = epoch.utc_us;
  const std::int64_t days = (us >= 0 ? us : us - (kMicrosPerDay - 1)) / kMicrosPerDay;  // floor
  const std::int64_t us_of_day = us - days * kMicrosPerDay;
  const double jd_whole = kJulianDateUnixEpoch + static_cast<double>(days);  // exact
  const double jd_fraction = static_cast<double>(us_of_day) / static_cast<double>(kMicrosPerDay);
  const double jd = jd_whole + jd_fraction;
  return jd - kJdSgp4Origin;  // exact: both on the same binary grid
}

// Greenwich mean sidereal time at the epoch (rad, [0, 2pi)).
// Improved mode: the IAU-82 GMST polynomial of Vallado (2004) eq. 3-45 in UT1 ~ UTC.
// AFSPC mode: the 1970-based formula of the operational code.
double gmst_epoch(double epoch_days_1950, OpsMode ops) {
  if (ops == OpsMode::kAfspc) {
    const double ts70 = epoch_days_1950 - 7305.0;     // days since 1970-01-01 00:00
    const double ds70 = m_floor(ts70 + 1.0e-8);       // whole days
    const double tfrac = ts70 - ds70;                 // fraction of the day
    constexpr double c1 = 1.72027916940703639e-2;     // rad/day of the mean sun
    constexpr double thgr70 = 1.7321343856509374;     // GMST at 1970-01-01 00:00
    constexpr double fk5r = 5.07551419432269442e-15;  // rad/day^2
    constexpr double c1p2p = c1 + kTwoPi;
    const double gst = m_fmod(thgr70 + c1 * ds70 + c1p2p * tfrac + ts70 * ts70 * fk5r, kTwoPi);
    return gst < 0.0 ? gst + kTwoPi : gst;
  }
  // Vallado's gstime(jdut1) with jdut1 = epoch + 2433281.5 (UT1 taken as UTC).
  const double jd = epoch_days_1950 + kJdSgp4Origin;
  const double tut1 = (jd - 2451545.0) / 36525.0;  // Julian centuries from J2000
  constexpr double deg2rad = kPi / 180.0;
  const double gmst_s = -6.2e-6 * tut1 * tut1 * tut1 + 0.093104 * tut1 * tut1 +
                        (876600.0 * 3600 + 8640184.812866) * tut1 + 67310.54841;
  const double gst = m_fmod(gmst_s * deg2rad / 240.0, kTwoPi);  // 360 deg / 86400 s
  return gst < 0.0 ? gst + kTwoPi : gst;
}

// Kozai -> Brouwer mean motion (STR#3 eqs. for a1, delta1, a0, delta0, n0'', a0'').
// cos2_i0 = cos^2 i0, beta0 = sqrt(1 - e0^2), beta0_sq = 1 - e0^2.
UnKozai un_kozai_terms(double n0_kozai, double cos2_i0, double beta0, double beta0_sq, double xke,
                       double j2) {
  const double a1 = m_pow(xke / n0_kozai, kTwoThirds);
  // d1 = (3/2) k2 (3 cos^2 i0 - 1) / beta0^3, with k2 = J2 / 2 (earth radii units)
  const double d1 = 0.75 * j2 * (3.0 * cos2_i0 - 1.0) / (beta0 * beta0_sq);
  const double delta1 = d1 / (a1 * a1);
  const double a0 = a1 *
                    (1.0 - delta1 * delta1 - delta1 * (1.0 / 3.0 + 134.0 * delta1 * delta1 / 81.0));
  const double delta0 = d1 / (a0 * a0);
  const double n0pp = n0_kozai / (1.0 + delta0);
  // Vallado 2006: a0'' from n0'' via Kepler's third law instead of a0 / (1 - delta0).
  const double a0pp = m_pow(xke / n0pp, kTwoThirds);
  return UnKozai{n0pp, a0pp};
}

struct Earth {
  double radius_km, inv_xke, j2, vkmpersec;
};

// ---- Lanes ------------------------------------------------------------------------------------
// The propagation-time code below is written once, for a value type T that is either double
// (one propagation) or Lanes<N> (N propagations of one satellite in the lanes of a GCC vector;
// Propagator::propagate_many). Every lane performs exactly the operations, in exactly the
// order, of the scalar code, so a lane's result is bit-identical to propagate() of the same
// time (tests/core/sgp4/test_sgp4_vallado.cpp checks it on the verification set). Where the
// scalar code branches on a value, the vector code evaluates every branch some lane takes and
// selects per lane; where the scalar code returns an error status or falls back to libm, the
// vector code reports that some lane needs it and the caller redoes that group of times with
// the scalar code. -ffp-contract=off keeps every lane's arithmetic unfused, so the SSE2 (2
// lanes) and AVX2 (4 lanes) builds give the same bits as the scalar code.
// The lanes are internal (always inlined, never passed across an ABI boundary): GCC's note
// that a 32-byte vector argument's ABI differs without AVX does not apply.
#pragma GCC diagnostic ignored "-Wpsabi"
// (Spelled per width: GCC drops a vector_size attribute that depends on a template argument.)
template <int N>
struct LaneTypes;
template <>
struct LaneTypes<2> {
  using D = double __attribute__((vector_size(16)));
};
template <>
struct LaneTypes<4> {
  using D = double __attribute__((vector_size(32)));
};
template <int N>
using Lanes = typename LaneTypes<N>::D;

template <class T>
using MaskOf = decltype(T{} < T{});  // bool for double, a vector of int64 for Lanes<N>
template <class T>
constexpr bool kScalar = std::is_same_v<T, double> || std::is_same_v<T, bool>;
template <class T>
constexpr int kLanesOf = static_cast<int>(sizeof(T) / sizeof(double));

template <class M>
[[gnu::always_inline]] inline bool any(M m) {
  if constexpr (kScalar<M>) {
    return m;
  } else {
    std::int64_t r = 0;
    for (int l = 0; l < kLanesOf<M>; ++l) r |= m[l];
    return r != 0;
  }
}
template <class M>
[[gnu::always_inline]] inline bool all(M m) {
  if constexpr (kScalar<M>) {
    return m;
  } else {
    std::int64_t r = -1;
    for (int l = 0; l < kLanesOf<M>; ++l) r &= m[l];
    return r != 0;
  }
}
template <class M>
[[gnu::always_inline]] inline M land(M a, M b) {
  if constexpr (kScalar<M>) {
    return a && b;
  } else {
    return a & b;
  }
}
template <class M>
[[gnu::always_inline]] inline M lnot(M a) {
  if constexpr (kScalar<M>) {
    return !a;
  } else {
    return ~a;
  }
}
template <class M, class T>
[[gnu::always_inline]] inline T sel(M m, T a, T b) {
  return m ? a : b;
}
template <class T>
[[gnu::always_inline]] inline T splat(double x) {
  if constexpr (kScalar<T>) {
    return x;
  } else {
    T v;
    for (int l = 0; l < kLanesOf<T>; ++l) v[l] = x;
    return v;
  }
}
template <class T>
[[gnu::always_inline]] inline T vabs(T x) {
  if constexpr (kScalar<T>) {
    return m_fabs(x);
  } else {
    constexpr std::int64_t kNoSign = 0x7fffffffffffffff;
    return __builtin_bit_cast(T, __builtin_bit_cast(MaskOf<T>, x) & kNoSign);
  }
}
template <class T>
[[gnu::always_inline]] inline T vsqrt(T x) {
  if constexpr (kScalar<T>) {
    return m_sqrt(x);
  } else {
    T r = x;
    for (int l = 0; l < kLanesOf<T>; ++l) r[l] = m_sqrt(x[l]);
    return r;
  }
}
template <class T>
[[gnu::always_inline]] inline MaskOf<T> all_lanes() {
  if constexpr (kScalar<T>) {
    return true;
  } else {
    return splat<T>(0.0) == splat<T>(0.0);
  }
}

// What a vector evaluation needs from its caller: set when some lane left the range the
// inlined kernels serve (the scalar code calls libm there).
struct LaneFallback {
  bool needed = false;
};

template <class T>
struct SinCosT {
  T s, c;
};
using SinCos = SinCosT<double>;
template <class T, class M>
[[gnu::always_inline]] inline SinCosT<T> sel(M m, SinCosT<T> a, SinCosT<T> b) {
  return SinCosT<T>{sel(m, a.s, b.s), sel(m, a.c, b.c)};
}

// sin and cos of one argument, for the propagation-time angles.
// LAZO-DEVIATION: for |x| <= 1e5 rad this is lazo's own kernel instead of libm's sin/cos:
// Cody-Waite reduction by pi/2 in three parts (33 + 33 + 53 bits, products exact for
// |k| < 2^20), then polynomials of degree 13 (sin) and 14 (cos) on |r| <= pi/4, evaluated
// in Estrin form. Max error 2.2e-16 absolute against glibc over 2.4e7 random arguments in
// six ranges up to 1e5 (the sgp4_kernel unit test asserts <= 2.3e-16 on 2.4e6); inlined, it
// avoids a libm call (and the caller-saved register spills) per angle, which halved the
// near-earth time. Larger or non-finite x go to libm.
constexpr double kTwoOverPi = 0.6366197723675814;
constexpr double kPio2Hi = 1.5707963267341256;      // pi/2, first 33 bits
constexpr double kPio2Mid = 6.077100506303966e-11;  // next 33 bits
constexpr double kPio2Lo = 2.0222662487959506e-21;  // the rest, rounded
constexpr double kRoundToInt = 6755399441055744.0;  // 1.5 * 2^52: x + it - it rounds to integer
constexpr double kKernelTrigLimit = 1.0e5;

// Quadrant q = k mod 4: (sin, cos) = (sr, cr), (cr, -sr), (-sr, -cr), (-cr, sr), as
// sin = a sr + b cr, cos = a cr - b sr with (a, b) one of (1, 0), (0, 1), (-1, 0), (0, -1):
// exact, and branch-free (a branch on q is mispredicted for most arguments).
[[gnu::always_inline]] inline void quadrant_factors(double k, double* a, double* b) {
  static constexpr double kA[4] = {1.0, 0.0, -1.0, 0.0};
  static constexpr double kB[4] = {0.0, 1.0, 0.0, -1.0};
  const unsigned q = static_cast<unsigned>(static_cast<std::int64_t>(k)) & 3u;
  *a = kA[q];
  *b = kB[q];
}
template <class T>
[[gnu::always_inline]] inline void quadrant_factors(T k, T* a, T* b) {
  const MaskOf<T> q = __builtin_convertvector(k, MaskOf<T>) & 3;
  const T one = splat<T>(1.0);
  const T zero = splat<T>(0.0);
  *a = q == 0 ? one : (q == 2 ? -one : zero);
  *b = q == 1 ? one : (q == 3 ? -one : zero);
}

// The kernel proper, |x| <= kKernelTrigLimit.
template <class T>
[[gnu::always_inline]] inline SinCosT<T> sin_cos_kernel(T x) {
  const T k = (x * kTwoOverPi + kRoundToInt) - kRoundToInt;  // nearest quadrant
  const T r = ((x - k * kPio2Hi) - k * kPio2Mid) - k * kPio2Lo;
  const T z = r * r;
  const T z2 = z * z;
  const T z4 = z2 * z2;
  // sin r = r + r z S(z), cos r = 1 - z/2 + z^2 C(z), z = r^2, with S and C of degree 5:
  // Chebyshev fits on 0 <= z <= (pi/4)^2 computed for lazo with mpmath (200-bit,
  // mpmath.chebyfit of (sin(r)/r - 1)/z and (cos r - 1 + z/2)/z^2); approximation error
  // 1e-17 in sin and 5e-19 in cos, below half an ulp.
  constexpr double s0 = -0.16666666666666666, s1 = 0.008333333333330948;
  constexpr double s2 = -0.00019841269836758574, s3 = 2.755731610255244e-06;
  constexpr double s4 = -2.5051131845003624e-08, s5 = 1.5918129294866608e-10;
  constexpr double c0 = 0.041666666666666664, c1 = -0.0013888888888887398;
  constexpr double c2 = 2.480158729876569e-05, c3 = -2.7557317271729793e-07;
  constexpr double c4 = 2.08761462684032e-09, c5 = -1.1382632425521717e-11;
  const T sp = ((s0 + s1 * z) + z2 * (s2 + s3 * z)) + z4 * (s4 + s5 * z);
  const T cp = ((c0 + c1 * z) + z2 * (c2 + c3 * z)) + z4 * (c4 + c5 * z);
  const T sr = r + r * z * sp;
  const T cr = 1.0 - 0.5 * z + z2 * cp;
  T a;
  T b;
  quadrant_factors(k, &a, &b);
  return SinCosT<T>{a * sr + b * cr, a * cr - b * sr};
}

[[gnu::always_inline]] inline SinCos sin_cos(double x, LaneFallback& /*unused*/) {
  if (!(m_fabs(x) <= kKernelTrigLimit)) return SinCos{m_sin(x), m_cos(x)};
  return sin_cos_kernel(x);
}
template <class T>
[[gnu::always_inline]] inline SinCosT<T> sin_cos(T x, LaneFallback& fb) {
  const MaskOf<T> in_range = vabs(x) <= kKernelTrigLimit;
  if (!all(in_range)) {
    fb.needed = true;
    x = in_range ? x : splat<T>(0.0);
  }
  return sin_cos_kernel(x);
}
[[gnu::always_inline]] inline SinCos sin_cos(double x) {
  LaneFallback unused;
  return sin_cos(x, unused);
}

// x - 2 pi k with k the nearest integer to x / (2 pi), for |x| <= 1e5 (the same three-part
// reduction as sin_cos, by 2 pi = 4 (pi/2)); larger or non-finite x: fmod.
template <class T>
[[gnu::always_inline]] inline T reduce_two_pi_kernel(T x) {
  const T k = (x * (0.25 * kTwoOverPi) + kRoundToInt) - kRoundToInt;
  return ((x - k * (4.0 * kPio2Hi)) - k * (4.0 * kPio2Mid)) - k * (4.0 * kPio2Lo);
}
[[gnu::always_inline]] inline double reduce_two_pi(double x, LaneFallback& /*unused*/) {
  if (!(m_fabs(x) <= kKernelTrigLimit)) return m_fmod(x, kTwoPi);
  return reduce_two_pi_kernel(x);
}
template <class T>
[[gnu::always_inline]] inline T reduce_two_pi(T x, LaneFallback& fb) {
  if (!all(vabs(x) <= kKernelTrigLimit)) fb.needed = true;
  return reduce_two_pi_kernel(x);
}
inline double reduce_two_pi(double x) {
  LaneFallback unused;
  return reduce_two_pi(x, unused);
}

// (sin, cos) of x + d from (sin x, cos x): the angle-addition formulas, with sin d and cos d
// from their Taylor series when |d| < 1e-2 (truncation below 3e-24, far under an ulp; fewer
// terms below 1e-4).
template <class T>
[[gnu::always_inline]] inline SinCosT<T> rotate(SinCosT<T> x, T d, LaneFallback& fb) {
  using M = MaskOf<T>;
  const T ad = vabs(d);
  const T d2 = d * d;
  const M tiny = ad < 1.0e-4;  // truncation below d^5/120 < 1e-22 and d^4/24 < 5e-18
  const M small = ad < 1.0e-2;
  T sd = splat<T>(0.0);
  T cd = splat<T>(0.0);
  if (any(tiny)) {
    sd = sel(tiny, d - d * d2 * (1.0 / 6.0), sd);
    cd = sel(tiny, 1.0 - 0.5 * d2, cd);
  }
  const M mid = land(small, lnot(tiny));
  if (any(mid)) {
    sd = sel(mid, d + d * d2 * (-1.0 / 6.0 + d2 * (1.0 / 120.0 + d2 * (-1.0 / 5040.0))), sd);
    cd = sel(mid,
             1.0 - 0.5 * d2 + d2 * d2 * (1.0 / 24.0 + d2 * (-1.0 / 720.0 + d2 * (1.0 / 40320.0))),
             cd);
  }
  const M large = lnot(small);
  if (any(large)) {
    const SinCosT<T> dsc = sin_cos(sel(large, d, splat<T>(0.0)), fb);
    sd = sel(large, dsc.s, sd);
    cd = sel(large, dsc.c, cd);
  }
  return SinCosT<T>{x.s * cd + x.c * sd, x.c * cd - x.s * sd};
}
// A TEME state of one propagation (StateTeme) or of a group of them in lanes.
template <class T>
struct LaneState {
  T r_km[3];
  T v_km_s[3];
};
// What the kernels below return: one propagation's state or its PropagationError; for lanes,
// every lane's state or the Status some lane has (the caller then redoes the group one by
// one, so a failed group keeps no state).
template <class T>
struct StateOf {
  using type = LaneState<T>;
  using error = Status;
};
template <>
struct StateOf<double> {
  using type = StateTeme;
  using error = PropagationError;
};
template <class T>
using StateT = typename StateOf<T>::type;
template <class T>
using KernelResult = Result<StateT<T>, typename StateOf<T>::error>;

// A reference error status of the kernels (the state: NaNs, or none for lanes).
template <class T>
[[gnu::always_inline]] inline KernelResult<T> failed(Status code) {
  if constexpr (kScalar<T>) {
    return failure(code);
  } else {
    return fail(code);
  }
}

// x^2 + y^2 + z^2 of one vector, or of a vector in every lane.
template <class T>
[[gnu::always_inline]] inline T norm2(const T (&x)[3]) {
  return x[0] * x[0] + x[1] * x[1] + x[2] * x[2];
}

// lazo's checks after the reference's: every component finite, radius plausible. The Status
// of the first check a state fails, kOk if none.
Status sanity(const StateTeme& s) {
  const double r2 = norm2(s.r_km);
  const double v2 = norm2(s.v_km_s);
  // A sum of squares is finite exactly when every term is, unless it overflowed (a component
  // beyond 1e154): the slow path below tells those apart.
  if (finite(r2 + v2)) {
    return r2 > kMaxRadiusKm * kMaxRadiusKm ? Status::kRadiusTooLarge : Status::kOk;
  }
  for (int k = 0; k < 3; ++k) {
    if (!finite(s.r_km[k]) || !finite(s.v_km_s[k])) return Status::kNonFinite;
  }
  return finite(r2) ? Status::kNonFinite : Status::kRadiusTooLarge;  // |v| overflowed: absurd
}

// LAZO-DEVIATION: statuses 10..12 are lazo's own, checked only after the reference's checks
// passed: a state the reference accepts, as propagate() reports it. Out of line on the
// vector hosts, where inlining it into short_period_state() slows the near-earth call
// (bench_sgp4 measures it); inlined on the Cortex-M3, where that is the smaller code.
#if defined(__x86_64__) || defined(__aarch64__)
[[gnu::noinline]]
#endif
Result<StateTeme, PropagationError>
checked(const StateTeme& s) {
  const Status st = sanity(s);
  if (st != Status::kOk) return failure(st);
  return s;
}

// Kepler's equation, short-period periodics and the TEME state (STR#3 eqs. after "solve
// Kepler's equation"). Shared by both regimes; `it` holds the inclination terms at i.
// The angles need not be reduced to [0, 2pi): every use below is periodic. With lanes an
// error means "some lane has it": the caller redoes the lanes one by one.
template <class T>
[[gnu::always_inline]] inline KernelResult<T> short_period_state(T a, T sqrt_a, T n, T e, T omega,
                                                                 T node, T m,
                                                                 const detail::InclinationTerms& it,
                                                                 const Earth& k, LaneFallback& fb) {
  using M = MaskOf<T>;
  // Long-period periodics (a_xN, a_yNL, L_T)
  const SinCosT<T> omega_sc = sin_cos(omega, fb);
  const T axn = e * omega_sc.c;
  const T one_over_a_beta2 = 1.0 / (a * (1.0 - e * e));
  const T ayn = e * omega_sc.s + one_over_a_beta2 * it.aycof;
  // LAZO-DEVIATION: U = L_T - Omega is formed as M + omega + dL reduced to [-pi, pi] by
  // reduce_two_pi() instead of fmod((M + omega + Omega + dL) - Omega, 2pi): the same angle up
  // to rounding (Kepler's equation is periodic in it), and it lets the near-earth path skip
  // the reference's four fmod reductions of M, omega, Omega and L.
  const T dl = one_over_a_beta2 * it.xlcof * axn;
  const T u = reduce_two_pi(m + omega + dl, fb);

  // Kepler's equation for E + omega: Newton steps limited to 0.95 rad, at most 10 of them,
  // until a step is below 1e-12. As in the reference, sin/cos are those of the last point
  // at which a step was computed.
  // LAZO-DEVIATION: after the first point, sin/cos of the next point come from rotating the
  // previous ones by the step (rotate()) instead of new sin/cos calls: equal to ~1 ulp, and
  // most of the cost of the iteration.
  T epw = u;
  SinCosT<T> epw_sc = sin_cos(epw, fb);
  M active = all_lanes<T>();  // every lane iterates until its own step is small
  for (int iter = 1;; ++iter) {
    const T denom = 1.0 - epw_sc.c * axn - epw_sc.s * ayn;
    const T newton = (u - ayn * epw_sc.c + axn * epw_sc.s - epw) / denom;
    const T step = sel(vabs(newton) >= 0.95, sel(newton > 0.0, splat<T>(0.95), splat<T>(-0.95)),
                       newton);
    epw = sel(active, epw + step, epw);
    active = land(active, vabs(step) >= 1.0e-12);
    if (!any(active) || iter >= 10) break;
    epw_sc = sel(active, rotate(epw_sc, sel(active, step, splat<T>(0.0)), fb), epw_sc);
  }
  const T sin_epw = epw_sc.s;
  const T cos_epw = epw_sc.c;

  // Preliminary quantities for the short-period periodics
  const T ecose = axn * cos_epw + ayn * sin_epw;
  const T esine = axn * sin_epw - ayn * cos_epw;
  const T e_l2 = axn * axn + ayn * ayn;
  const T p_l = a * (1.0 - e_l2);
  if (any(p_l < 0.0)) return failed<T>(Status::kSemiLatusRectum);
  const T r = a * (1.0 - ecose);
  // LAZO-DEVIATION: one reciprocal 1/r for rdot, r fdot and a/r (and 1/ke precomputed
  // below) instead of four divisions; equal to about an ulp.
  const T inv_r = 1.0 / r;
  const T r_dot = sqrt_a * esine * inv_r;
  const T r_fdot = vsqrt(p_l) * inv_r;
  const T beta_l = vsqrt(1.0 - e_l2);
  const T esine_over_1pbeta = esine / (1.0 + beta_l);
  const T a_over_r = a * inv_r;
  const T sin_u = a_over_r * (sin_epw - ayn - axn * esine_over_1pbeta);
  const T cos_u = a_over_r * (cos_epw - axn + ayn * esine_over_1pbeta);
  const T sin_2u = (cos_u + cos_u) * sin_u;
  const T cos_2u = 1.0 - 2.0 * sin_u * sin_u;
  const T one_over_pl = 1.0 / p_l;
  const T k2_over_pl = 0.5 * k.j2 * one_over_pl;   // k2 / p_L   (k2 = J2 / 2)
  const T k2_over_pl2 = k2_over_pl * one_over_pl;  // k2 / p_L^2

  // Short-period periodics: r_k, u_k = u + du, Omega_k, i_k = i + di, rdot_k, r fdot_k
  const T r_k = r * (1.0 - 1.5 * k2_over_pl2 * beta_l * it.con41) +
                0.5 * k2_over_pl * it.x1mth2 * cos_2u;
  const T du = -0.25 * k2_over_pl2 * it.x7thm1 * sin_2u;
  const T node_k = node + 1.5 * k2_over_pl2 * it.cos_i * sin_2u;
  const T di = 1.5 * k2_over_pl2 * it.cos_i * it.sin_i * cos_2u;
  const T n_over_ke = n * k.inv_xke;
  const T r_dot_k = r_dot - n_over_ke * k2_over_pl * it.x1mth2 * sin_2u;
  const T r_fdot_k = r_fdot + n_over_ke * k2_over_pl * (it.x1mth2 * cos_2u + 1.5 * it.con41);

  // Orientation: unit vectors U (position) and V (in-plane normal to U)
  // LAZO-DEVIATION: sin/cos(u_k) and sin/cos(i_k) are (sin u, cos u) and (sin i, cos i)
  // rotated by du and di, instead of u = atan2(sin u, cos u) and i + di passed to sin/cos:
  // the same numbers up to a few ulp, without an atan2 and two sincos.
  const SinCosT<T> uk = rotate(SinCosT<T>{sin_u, cos_u}, du, fb);
  const SinCosT<T> ik = rotate(SinCosT<T>{splat<T>(it.sin_i), splat<T>(it.cos_i)}, di, fb);
  const SinCosT<T> nodek = sin_cos(node_k, fb);
  const T sin_nodek = nodek.s;
  const T cos_nodek = nodek.c;
  const T mx = -sin_nodek * ik.c;
  const T my = cos_nodek * ik.c;
  const T ux = mx * uk.s + cos_nodek * uk.c;
  const T uy = my * uk.s + sin_nodek * uk.c;
  const T uz = ik.s * uk.s;
  const T vx = mx * uk.c - cos_nodek * uk.s;
  const T vy = my * uk.c - sin_nodek * uk.s;
  const T vz = ik.s * uk.c;

  const T r_km = r_k * k.radius_km;
  const StateT<T> state{{r_km * ux, r_km * uy, r_km * uz},
                        {(r_dot_k * ux + r_fdot_k * vx) * k.vkmpersec,
                         (r_dot_k * uy + r_fdot_k * vy) * k.vkmpersec,
                         (r_dot_k * uz + r_fdot_k * vz) * k.vkmpersec}};
  if constexpr (kScalar<T>) {
    // kDecayed keeps the state, as the reference writes it.
    if (r_k < 1.0) return fail(PropagationError{Status::kDecayed, state});
    return checked(state);
  } else {
    // sanity()'s checks in every lane, with its operations; a lane that fails one fails the
    // group (its redo finds each lane's status).
    const T r2 = norm2(state.r_km);
    const T v2 = norm2(state.v_km_s);
    const M plausible = land(vabs(r2 + v2) <= std::numeric_limits<double>::max(),
                             r2 <= kMaxRadiusKm * kMaxRadiusKm);
    if (any(r_k < 1.0)) return fail(Status::kDecayed);
    if (!all(plausible)) return fail(Status::kNonFinite);
    return state;
  }
}

// The scalar instance out of line: one copy serves near earth and deep space (on a Cortex-M3
// the soft-float body is ~8 KiB; the lanes inline their own).
[[gnu::noinline]] Result<StateTeme, PropagationError> short_period_state(
    double a, double sqrt_a, double n, double e, double omega, double node, double m,
    const detail::InclinationTerms& it, const Earth& k, LaneFallback& fb) {
  return short_period_state<double>(a, sqrt_a, n, e, omega, node, m, it, k, fb);
}

// Near earth (SGP4 proper) at tsince t: the secular part, then short_period_state(). One
// source for one propagation (T = double) and for a group of them in lanes. `fd` is null for
// Drag::kSimplified.
template <class T>
[[gnu::always_inline]] inline KernelResult<T> near_earth_state(
    T t, const detail::EpochElements& el, const detail::Secular& sec, const detail::FullDrag* fd,
    const detail::InclinationTerms& incl, double xke, const Earth& k, LaneFallback& fb) {
  // Secular gravity and atmospheric drag: M_DF, omega_DF, Omega_DF, Omega
  const T m_df = el.m0_rad + sec.mdot * t;
  const T omega_df = el.omega0_rad + sec.argpdot * t;
  const T node_df = el.node0_rad + sec.nodedot * t;
  const T t2 = t * t;
  const T node = node_df + sec.nodecf * t2;

  T m_p = m_df;        // M_p
  T omega = omega_df;  // omega
  T tempa = 1.0 - sec.cc1 * t;
  T tempe = el.bstar * sec.cc4 * t;
  T templ = sec.t2cof * t2;
  if (fd != nullptr) {
    const T delta_omega = fd->omgcof * t;
    const SinCosT<T> m_df_sc = sin_cos(m_df, fb);
    const T one_plus_eta_cos = 1.0 + fd->eta * m_df_sc.c;
    const T delta_m = fd->xmcof *
                      (one_plus_eta_cos * one_plus_eta_cos * one_plus_eta_cos - fd->delmo);
    const T delta = delta_omega + delta_m;
    m_p = m_df + delta;
    omega = omega_df - delta;
    const T t3 = t2 * t;
    const T t4 = t3 * t;
    tempa = tempa - fd->d2 * t2 - fd->d3 * t3 - fd->d4 * t4;
    // LAZO-DEVIATION: sin(M_p) as sin(M_DF) rotated by delta (one sincos for cos(M_DF) and
    // sin(M_p) instead of two calls); equal to about an ulp.
    tempe = tempe + el.bstar * fd->cc5 * (rotate(m_df_sc, delta, fb).s - fd->sinmao);
    templ = templ + fd->t3cof * t3 + t4 * (fd->t4cof + t * fd->t5cof);
  }

  // a = a0'' (1 - C1 t - ...)^2 ; (ke/n0'')^(2/3) is a0'' itself, computed at create().
  const T a = el.a0_er * tempa * tempa;
  // LAZO-DEVIATION: n = ke / (a sqrt(a)) instead of ke / pow(a, 1.5): equal to about an ulp,
  // a quarter of the cost (the square root is needed again for rdot).
  const T sqrt_a = vsqrt(a);
  const T n = xke / (a * sqrt_a);
  const T e_drag = el.e0 - tempe;
  if (any(e_drag >= 1.0) || any(e_drag < -0.001)) return failed<T>(Status::kMeanEccentricity);
  const T e = sel(e_drag < 1.0e-6, splat<T>(1.0e-6), e_drag);
  const T m_l = m_p + el.n0_rad_min * templ;
  // LAZO-DEVIATION: near earth, Omega, omega, L and M are not reduced to [0, 2pi) (the
  // reference's fmod calls): nothing on this path uses them other than through sin/cos or
  // through U, which is reduced; the results agree to rounding.
  return short_period_state(a, sqrt_a, n, e, omega, node, m_l, incl, k, fb);
}

detail::InclinationTerms inclination_terms(double sin_i, double cos_i, double j3oj2) {
  detail::InclinationTerms t{};
  const double cos2 = cos_i * cos_i;
  t.sin_i = sin_i;
  t.cos_i = cos_i;
  t.aycof = -0.5 * j3oj2 * sin_i;
  // sgp4fix (Vallado 2006): avoid the division by zero at i = 180 deg
  const double one_plus_cos = m_fabs(cos_i + 1.0) > kRetrogradeGuard ? 1.0 + cos_i
                                                                     : kRetrogradeGuard;
  t.xlcof = -0.25 * j3oj2 * sin_i * (3.0 + 5.0 * cos_i) / one_plus_cos;
  t.con41 = 3.0 * cos2 - 1.0;
  t.x1mth2 = 1.0 - cos2;
  t.x7thm1 = 7.0 * cos2 - 1.0;
  return t;
}

}  // namespace

void detail::kernel_sin_cos(double x, double* sin_x, double* cos_x) {
  const SinCos sc = sin_cos(x);
  *sin_x = sc.s;
  *cos_x = sc.c;
}

double detail::kernel_reduce_two_pi(double x) { return reduce_two_pi(x); }

GravityModel gravity_model(Gravity g) {
  GravityModel m{};
  switch (g) {
    case Gravity::kWgs72Old:
      m.mu_km3_s2 = 398600.79964;
      m.radius_km = 6378.135;
      m.xke_per_min = 0.0743669161;
      m.j2 = 0.001082616;
      m.j3 = -0.00000253881;
      m.j4 = -0.00000165597;
      break;
    case Gravity::kWgs84:
      m.mu_km3_s2 = 398600.5;
      m.radius_km = 6378.137;
      m.xke_per_min = 60.0 / m_sqrt(m.radius_km * m.radius_km * m.radius_km / m.mu_km3_s2);
      m.j2 = 0.00108262998905;
      m.j3 = -0.00000253215306;
      m.j4 = -0.00000161098761;
      break;
    case Gravity::kWgs72:
    default:
      m.mu_km3_s2 = 398600.8;
      m.radius_km = 6378.135;
      m.xke_per_min = 60.0 / m_sqrt(m.radius_km * m.radius_km * m.radius_km / m.mu_km3_s2);
      m.j2 = 0.001082616;
      m.j3 = -0.00000253881;
      m.j4 = -0.00000165597;
      break;
  }
  m.tumin_min = 1.0 / m.xke_per_min;
  m.j3_over_j2 = m.j3 / m.j2;
  return m;
}

double mean_motion_rad_min(double rev_per_day) {
  constexpr double xpdotp = 1440.0 / (2.0 * kPi);  // rev/day per rad/min
  return rev_per_day / xpdotp;
}

double deg_to_rad(double deg) {
  constexpr double deg2rad = kPi / 180.0;
  return deg * deg2rad;
}

UnKozai un_kozai(double n0_kozai_rad_min, double e0, double i0_rad, Gravity gravity) {
  if (!(n0_kozai_rad_min > 0.0) || !(e0 >= 0.0 && e0 < 1.0) || !finite(i0_rad)) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    return UnKozai{nan, nan};
  }
  const GravityModel g = gravity_model(gravity);
  const double cos_i0 = m_cos(i0_rad);
  const double beta0_sq = 1.0 - e0 * e0;
  return un_kozai_terms(n0_kozai_rad_min, cos_i0 * cos_i0, m_sqrt(beta0_sq), beta0_sq,
                        g.xke_per_min, g.j2);
}

Result<Propagator, InitError> Propagator::create(const ElementSet& es, OpsMode ops,
                                                 Gravity gravity) {
  // ---- Element checks ----
  // LAZO-DEVIATION: the reference initialises any numbers and fails (or returns NaN) only
  // when propagating; lazo refuses elements for which the initialisation is undefined
  // (InitErrorCode). The 16,400-object catalog and the verification set pass all of them.
  struct Check {
    ElementField field;
    double value;
  };
  const Check checks[] = {
      {ElementField::kMeanMotion, es.mean_motion_rev_day},
      {ElementField::kEccentricity, es.eccentricity},
      {ElementField::kInclination, es.inclination_deg},
      {ElementField::kRaan, es.raan_deg},
      {ElementField::kArgPerigee, es.arg_perigee_deg},
      {ElementField::kMeanAnomaly, es.mean_anomaly_deg},
      {ElementField::kBstar, es.bstar_per_earth_radii},
  };
  for (const Check& c : checks) {
    if (!finite(c.value)) return fail(InitError{InitErrorCode::kNonFinite, c.field, c.value});
  }
  if (es.ephemeris_type == 4) {
    return fail(InitError{InitErrorCode::kEphemerisType, ElementField::kEphemerisType,
                          static_cast<double>(es.ephemeris_type)});
  }
  if (!(es.mean_motion_rev_day > 0.0)) {
    return fail(
        InitError{InitErrorCode::kMeanMotion, ElementField::kMeanMotion, es.mean_motion_rev_day});
  }
  if (!(es.eccentricity >= 0.0 && es.eccentricity < 1.0)) {
    return fail(
        InitError{InitErrorCode::kEccentricity, ElementField::kEccentricity, es.eccentricity});
  }

  Propagator p;
  p.ops_ = ops;
  p.gravity_ = gravity;
  p.epoch_ = es.epoch;
  const GravityModel g = gravity_model(gravity);
  const double R = g.radius_km;
  const double xke = g.xke_per_min;
  const double j2 = g.j2;
  const double j4 = g.j4;
  const double j3oj2 = g.j3_over_j2;
  p.radius_km_ = R;
  p.xke_ = xke;
  p.inv_xke_ = 1.0 / xke;
  p.j2_ = j2;
  p.j3oj2_ = j3oj2;
  p.vkmpersec_ = R * xke / 60.0;

  // ---- Epoch: days since 1949-12-31 00:00 UTC ----
  // The reference forms the epoch as one Julian-date double (jdsatepoch [+ jdsatepochF]) and
  // passes `jd - 2433281.5`, i.e. the epoch quantised to the JD double grid (2^-31 day, about
  // 40 us). Deep-space orbits with lunar-distance apogees feel that at the 1e-5 km level
  // (verification case 23333: 4e-6 km at t = 0), so it is reproduced here exactly: the
  // whole-day JD is exact, the day fraction comes from integer microseconds, and their sum
  // is rounded once, as the reference's own sum is.
  p.epoch_days_1950_ = epoch_days_1950(es.epoch);
  p.gsto_rad_ = gmst_epoch(p.epoch_days_1950_, ops);

  // ---- Elements in SGP4 units ----
  const double n0_kozai = mean_motion_rad_min(es.mean_motion_rev_day);
  const double e0 = es.eccentricity;
  const double i0 = deg_to_rad(es.inclination_deg);
  const double node0 = deg_to_rad(es.raan_deg);
  const double omega0 = deg_to_rad(es.arg_perigee_deg);
  const double m0 = deg_to_rad(es.mean_anomaly_deg);
  const double bstar = es.bstar_per_earth_radii;

  // ---- Epoch quantities and un-Kozai (STR#3 theta = cos i0, beta0) ----
  const double cos_i0 = m_cos(i0);
  const double theta2 = cos_i0 * cos_i0;  // cos^2 i0
  const double e0_sq = e0 * e0;
  const double beta0_sq = 1.0 - e0_sq;  // beta0^2
  const double beta0 = m_sqrt(beta0_sq);
  const UnKozai uk = un_kozai_terms(n0_kozai, theta2, beta0, beta0_sq, xke, j2);
  const double n0pp = uk.n0_rad_min;  // n0''
  const double a0pp = uk.a0_er;       // a0''
  if (!(n0pp > 0.0) || !finite(n0pp) || !finite(a0pp)) {
    return fail(
        InitError{InitErrorCode::kUnKozai, ElementField::kMeanMotion, es.mean_motion_rev_day});
  }
  const double sin_i0 = m_sin(i0);
  const double p0 = a0pp * beta0_sq;  // semi-latus rectum at epoch
  const double con42 = 1.0 - 5.0 * theta2;
  const double con41 = -con42 - theta2 - theta2;  // 3 cos^2 i0 - 1
  const double p0_sq = p0 * p0;
  const double rp_er = a0pp * (1.0 - e0);  // perigee radius

  p.el_ = detail::EpochElements{e0, i0, node0, omega0, m0, n0pp, a0pp, bstar};

  // ---- Atmosphere: s and (q0 - s)^4, altered for perigees below 156 km ----
  const double perigee_km = (rp_er - 1.0) * R;
  const double s_km = perigee_km < 98.0 ? 20.0 : (perigee_km < 156.0 ? perigee_km - 78.0 : 78.0);
  const double q0_minus_s_er = (120.0 - s_km) / R;
  const double q0ms4 = pow4(q0_minus_s_er);  // (q0 - s)^4
  const double s_er = s_km / R + 1.0;        // s

  // ---- Drag coefficients (STR#3 xi, eta, C1..C5) ----
  const double p0_inv2 = 1.0 / p0_sq;
  const double xi = 1.0 / (a0pp - s_er);
  const double eta = a0pp * e0 * xi;
  const double eta2 = eta * eta;
  const double e0_eta = e0 * eta;
  const double psi2 = m_fabs(1.0 - eta2);
  const double coef = q0ms4 * m_pow(xi, 4.0);    // (q0 - s)^4 xi^4
  const double coef1 = coef / m_pow(psi2, 3.5);  // (q0 - s)^4 xi^4 / |1 - eta^2|^(7/2)
  const double c2 = coef1 * n0pp *
                    (a0pp * (1.0 + 1.5 * eta2 + e0_eta * (4.0 + eta2)) +
                     0.375 * j2 * xi / psi2 * con41 * (8.0 + 3.0 * eta2 * (8.0 + eta2)));
  const double c1 = bstar * c2;
  const double c3 = e0 > 1.0e-4 ? -2.0 * coef * xi * j3oj2 * n0pp * sin_i0 / e0 : 0.0;
  const double x1mth2 = 1.0 - theta2;
  const double c4 =
      2.0 * n0pp * coef1 * a0pp * beta0_sq *
      (eta * (2.0 + 0.5 * eta2) + e0 * (0.5 + 2.0 * eta2) -
       j2 * xi / (a0pp * psi2) *
           (-3.0 * con41 * (1.0 - 2.0 * e0_eta + eta2 * (1.5 - 0.5 * e0_eta)) +
            0.75 * x1mth2 * (2.0 * eta2 - e0_eta * (1.0 + eta2)) * m_cos(2.0 * omega0)));
  const double c5 = 2.0 * coef1 * a0pp * beta0_sq * (1.0 + 2.75 * (eta2 + e0_eta) + e0_eta * eta2);

  // ---- Secular gravity rates (STR#3 Mdot, omega dot, Omega dot incl. J4) ----
  const double theta4 = theta2 * theta2;
  const double k_j2 = 1.5 * j2 * p0_inv2 * n0pp;                 // 3 k2 n0'' / p0^2
  const double k_j2sq = 0.5 * k_j2 * j2 * p0_inv2;               // (3/2) k2^2 n0'' ... / p0^4
  const double k_j4 = -0.46875 * j4 * p0_inv2 * p0_inv2 * n0pp;  // (15/32) ... A30/k4 term
  const double mdot = n0pp + 0.5 * k_j2 * beta0 * con41 +
                      0.0625 * k_j2sq * beta0 * (13.0 - 78.0 * theta2 + 137.0 * theta4);
  const double argpdot = -0.5 * k_j2 * con42 +
                         0.0625 * k_j2sq * (7.0 - 114.0 * theta2 + 395.0 * theta4) +
                         k_j4 * (3.0 - 36.0 * theta2 + 49.0 * theta4);
  const double node_dot_j2 = -k_j2 * cos_i0;
  const double nodedot = node_dot_j2 + (0.5 * k_j2sq * (4.0 - 19.0 * theta2) +
                                        2.0 * k_j4 * (3.0 - 7.0 * theta2)) *
                                           cos_i0;

  p.sec_.mdot = mdot;
  p.sec_.argpdot = argpdot;
  p.sec_.nodedot = nodedot;
  p.sec_.nodecf = 3.5 * beta0_sq * node_dot_j2 * c1;
  p.sec_.cc1 = c1;
  p.sec_.cc4 = c4;
  p.sec_.t2cof = 1.5 * c1;

  // Inclination terms at i0, evaluated exactly as the reference's initialisation does.
  p.incl_ = inclination_terms(sin_i0, cos_i0, j3oj2);
  p.incl_.con41 = con41;
  p.incl_.x1mth2 = x1mth2;
  p.incl_.x7thm1 = 7.0 * theta2 - 1.0;

  const bool deep = kTwoPi / n0pp >= 225.0;
  const bool simplified = deep || rp_er < 220.0 / R + 1.0;
  p.drag_ = simplified ? Drag::kSimplified : Drag::kFull;

  if (deep) {
    p.regime_ = Regime::kDeepSpace;
    const detail::DeepSpaceEpoch dse{p.epoch_days_1950_, p.gsto_rad_, xke, mdot, nodedot, argpdot};
    p.deep_ = detail::deep_space_init(p.el_, dse);
  } else {
    p.regime_ = Regime::kNearEarth;
    if (!simplified) {
      detail::FullDrag fd{};
      fd.cc5 = c5;
      fd.omgcof = bstar * c3 * m_cos(omega0);
      fd.xmcof = e0 > 1.0e-4 ? -kTwoThirds * coef * bstar / e0_eta : 0.0;
      fd.eta = eta;
      const double one_plus_eta_cos_m0 = 1.0 + eta * m_cos(m0);
      fd.delmo = one_plus_eta_cos_m0 * one_plus_eta_cos_m0 * one_plus_eta_cos_m0;
      fd.sinmao = m_sin(m0);
      const double c1_sq = c1 * c1;
      fd.d2 = 4.0 * a0pp * xi * c1_sq;
      const double d_common = fd.d2 * xi * c1 / 3.0;
      fd.d3 = (17.0 * a0pp + s_er) * d_common;
      fd.d4 = 0.5 * d_common * a0pp * xi * (221.0 * a0pp + 31.0 * s_er) * c1;
      fd.t3cof = fd.d2 + 2.0 * c1_sq;
      fd.t4cof = 0.25 * (3.0 * fd.d3 + c1 * (12.0 * fd.d2 + 10.0 * c1_sq));
      fd.t5cof = 0.2 * (3.0 * fd.d4 + 12.0 * c1 * fd.d3 + 6.0 * fd.d2 * fd.d2 +
                        15.0 * c1_sq * (2.0 * fd.d2 + c1_sq));
      p.full_drag_ = fd;
    }
  }
  return p;
}

double Propagator::period_min() const { return kTwoPi / el_.n0_rad_min; }

Result<StateTeme, PropagationError> Propagator::propagate(double tsince_min,
                                                          ResonanceState* resonance) const {
  if (!finite(tsince_min)) {
    return failure(regime_ == Regime::kUninitialized ? Status::kUninitialized : Status::kNonFinite);
  }
  switch (regime_) {
    case Regime::kNearEarth: return near_earth(tsince_min);
    case Regime::kDeepSpace: return deep_space(tsince_min, resonance);
    case Regime::kUninitialized:
    default: return failure(Status::kUninitialized);
  }
}

// Near earth (SGP4 proper). No deep-space branch on this path.
Result<StateTeme, PropagationError> Propagator::near_earth(double t) const {
  const Earth k{radius_km_, inv_xke_, j2_, vkmpersec_};
  LaneFallback unused;
  return near_earth_state(t, el_, sec_, drag_ == Drag::kFull ? &full_drag_ : nullptr, incl_, xke_,
                          k, unused);
}

// Deep space (SDP4): the same secular part with lunar-solar secular terms and resonances,
// then lunar-solar periodics, then the common short-period part.
Result<StateTeme, PropagationError> Propagator::deep_space(double t,
                                                           ResonanceState* resonance) const {
  const detail::EpochElements& el = el_;
  const detail::Secular& sec = sec_;

  const double m_df = el.m0_rad + sec.mdot * t;
  const double omega_df = el.omega0_rad + sec.argpdot * t;
  const double node_df = el.node0_rad + sec.nodedot * t;
  const double t2 = t * t;
  const double node = node_df + sec.nodecf * t2;
  const double tempa = 1.0 - sec.cc1 * t;
  const double tempe = el.bstar * sec.cc4 * t;
  const double templ = sec.t2cof * t2;

  const detail::MeanState secular = detail::deep_space_secular(
      deep_, el, sec.argpdot, t,
      detail::MeanState{el.e0, el.i0_rad, node, omega_df, m_df, el.n0_rad_min}, resonance);
  if (secular.n_rad_min <= 0.0) return failure(Status::kMeanMotion);

  const double a = m_pow(xke_ / secular.n_rad_min, kTwoThirds) * tempa * tempa;
  const double sqrt_a = m_sqrt(a);
  const double n = xke_ / (a * sqrt_a);  // LAZO-DEVIATION: as near earth, not pow(a, 1.5)
  const double e_drag = secular.e - tempe;
  if (e_drag >= 1.0 || e_drag < -0.001) return failure(Status::kMeanEccentricity);
  const double e = e_drag < 1.0e-6 ? 1.0e-6 : e_drag;
  const double m_l = secular.m_rad + el.n0_rad_min * templ;
  const double l = m_l + secular.argp_rad + secular.node_rad;
  const double node_w = m_fmod(secular.node_rad, kTwoPi);
  const double omega_w = m_fmod(secular.argp_rad, kTwoPi);
  const double l_w = m_fmod(l, kTwoPi);
  const double m_w = m_fmod(l_w - omega_w - node_w, kTwoPi);

  const detail::MeanState periodic = detail::deep_space_periodics(
      deep_.periodics, t, ops_, detail::MeanState{e, secular.i_rad, node_w, omega_w, m_w, n});
  // A negative perturbed inclination is folded back (i -> -i, Omega + pi, omega - pi).
  const bool flip = periodic.i_rad < 0.0;
  const double incl = flip ? -periodic.i_rad : periodic.i_rad;
  const double node_p = flip ? periodic.node_rad + kPi : periodic.node_rad;
  const double omega_p = flip ? periodic.argp_rad - kPi : periodic.argp_rad;
  if (periodic.e < 0.0 || periodic.e > 1.0) return failure(Status::kPerturbedEccentricity);

  const SinCos incl_sc = sin_cos(incl);
  const detail::InclinationTerms it = inclination_terms(incl_sc.s, incl_sc.c, j3oj2_);
  const Earth k{radius_km_, inv_xke_, j2_, vkmpersec_};
  LaneFallback unused;
  return short_period_state(a, sqrt_a, n, periodic.e, omega_p, node_p, periodic.m_rad, it, k,
                            unused);
}

namespace {

// What the near-earth lanes need of a propagator.
struct NearEarthView {
  const detail::EpochElements& el;
  const detail::Secular& sec;
  const detail::FullDrag* fd;
  const detail::InclinationTerms& incl;
  double xke;
  Earth earth;
};

// Entry j of a batch: a state into out, its status into status[j].
[[gnu::always_inline]] inline void store(Status st, const StateTeme& s, std::size_t j,
                                         const StateSoA& out, Status* status) {
  status[j] = st;
  out.rx_km[j] = s.r_km[0];
  out.ry_km[j] = s.r_km[1];
  out.rz_km[j] = s.r_km[2];
  out.vx_km_s[j] = s.v_km_s[0];
  out.vy_km_s[j] = s.v_km_s[1];
  out.vz_km_s[j] = s.v_km_s[2];
}
// The same of one propagate(): an error's state is the reference's for kDecayed, NaNs otherwise.
[[gnu::always_inline]] inline void store(const Result<StateTeme, PropagationError>& r,
                                         std::size_t j, const StateSoA& out, Status* status) {
  if (r) {
    store(Status::kOk, *r, j, out, status);
  } else {
    store(r.error().code, r.error().state, j, out, status);
  }
}

// Entries [0, n - n % N) of propagate_many() in groups of N lanes; a group the lanes cannot
// finish exactly as propagate() would (see "Lanes") is redone by propagate(). Returns the
// number of entries computed in lanes.
template <int N>
[[gnu::always_inline]] inline std::size_t near_earth_groups(const Propagator& p,
                                                            const NearEarthView& v,
                                                            const double* tsince_min, std::size_t n,
                                                            const StateSoA& out, Status* status) {
  using T = Lanes<N>;
  std::size_t in_lanes = 0;
  for (std::size_t k = 0; k + N <= n; k += N) {
    T t;
    for (int l = 0; l < N; ++l) t[l] = tsince_min[k + static_cast<std::size_t>(l)];
    bool lanes_ok = false;
    if (all(vabs(t) <= std::numeric_limits<double>::max())) {
      LaneFallback fb;
      const KernelResult<T> s = near_earth_state(t, v.el, v.sec, v.fd, v.incl, v.xke, v.earth, fb);
      lanes_ok = s.has_value() && !fb.needed;
      for (int l = 0; lanes_ok && l < N; ++l) {
        StateTeme one;
        for (int c = 0; c < 3; ++c) {
          one.r_km[c] = s->r_km[c][l];
          one.v_km_s[c] = s->v_km_s[c][l];
        }
        store(Status::kOk, one, k + static_cast<std::size_t>(l), out, status);
      }
    }
    for (int l = 0; !lanes_ok && l < N; ++l) {
      const std::size_t j = k + static_cast<std::size_t>(l);
      store(p.propagate(tsince_min[j]), j, out, status);
    }
    if (lanes_ok) in_lanes += N;
  }
  return in_lanes;
}

#if defined(__x86_64__)
// The 4-lane groups compiled for AVX2 (selected at run time; no FMA: the bits stay the same).
[[gnu::target("avx2")]] std::size_t near_earth_groups_avx2(const Propagator& p,
                                                           const NearEarthView& v,
                                                           const double* tsince_min, std::size_t n,
                                                           const StateSoA& out, Status* status) {
  return near_earth_groups<4>(p, v, tsince_min, n, out, status);
}
bool cpu_has_avx2() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2") != 0;
}
#endif

}  // namespace

int Propagator::max_lanes() {
#if defined(__x86_64__)
  return cpu_has_avx2() ? 4 : 2;
#elif defined(__aarch64__)
  return 2;
#else
  return 1;  // e.g. Cortex-M3: no vector unit, the scalar code is the smallest
#endif
}

std::size_t Propagator::propagate_many(const double* tsince_min, std::size_t n, const StateSoA& out,
                                       Status* status, int lanes) const {
  std::size_t done = 0;
  std::size_t in_lanes = 0;
#if defined(__x86_64__) || defined(__aarch64__)
  if (regime_ == Regime::kNearEarth) {
    const int width = lanes <= 0 ? max_lanes() : (lanes < max_lanes() ? lanes : max_lanes());
    const NearEarthView v{el_,   sec_, drag_ == Drag::kFull ? &full_drag_ : nullptr,
                          incl_, xke_, Earth{radius_km_, inv_xke_, j2_, vkmpersec_}};
#if defined(__x86_64__)
    if (width >= 4) {
      in_lanes = near_earth_groups_avx2(*this, v, tsince_min, n, out, status);
      done = n - n % 4;
    }
#endif
    if (width == 2 || width == 3) {
      in_lanes = near_earth_groups<2>(*this, v, tsince_min, n, out, status);
      done = n - n % 2;
    }
  }
#else
  (void)lanes;  // no vector unit: one by one
#endif
  ResonanceState cache{};  // local: resumes the integrator across consecutive times
  for (std::size_t k = done; k < n; ++k) store(propagate(tsince_min[k], &cache), k, out, status);
  return in_lanes;
}

void propagate_fleet(const Propagator* sats, std::size_t n, Instant t, const StateSoA& out,
                     Status* status) {
  for (std::size_t k = 0; k < n; ++k) store(sats[k].propagate_at(t), k, out, status);
}

const char* to_string(Status s) {
  switch (s) {
    case Status::kOk: return "ok";
    case Status::kMeanEccentricity: return "mean eccentricity out of range";
    case Status::kMeanMotion: return "mean motion not positive";
    case Status::kPerturbedEccentricity: return "perturbed eccentricity out of range";
    case Status::kSemiLatusRectum: return "semi-latus rectum negative";
    case Status::kDecayed: return "decayed (radius below 1 earth radius)";
    case Status::kNonFinite: return "non-finite time or state";
    case Status::kRadiusTooLarge: return "radius beyond 1.5 million km";
    case Status::kUninitialized: return "propagator not initialised";
  }
  return "unknown status";
}

const char* to_string(InitErrorCode c) {
  switch (c) {
    case InitErrorCode::kNonFinite: return "element is not finite";
    case InitErrorCode::kEccentricity: return "eccentricity outside [0, 1)";
    case InitErrorCode::kMeanMotion: return "mean motion not positive";
    case InitErrorCode::kUnKozai: return "un-Kozai'd mean motion not positive";
    case InitErrorCode::kEphemerisType: return "ephemeris type 4 (SGP4-XP) is not SGP4";
  }
  return "unknown init error";
}

const char* to_string(ElementField f) {
  switch (f) {
    case ElementField::kNone: return "none";
    case ElementField::kEpoch: return "epoch";
    case ElementField::kMeanMotion: return "mean motion";
    case ElementField::kEccentricity: return "eccentricity";
    case ElementField::kInclination: return "inclination";
    case ElementField::kRaan: return "right ascension of ascending node";
    case ElementField::kArgPerigee: return "argument of perigee";
    case ElementField::kMeanAnomaly: return "mean anomaly";
    case ElementField::kBstar: return "B*";
    case ElementField::kEphemerisType: return "ephemeris type";
  }
  return "unknown field";
}

std::size_t describe(const PropagationError& e, char* out, std::size_t cap) {
  TextWriter w(out, cap);
  w.put(to_string(e.code));
  if (e.code == Status::kDecayed) {
    const double* r = e.state.r_km;
    w.put(": |r| = ").put_fixed(std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]), 3).put(" km");
  }
  return w.size();
}

std::size_t describe(const InitError& e, char* out, std::size_t cap) {
  TextWriter w(out, cap);
  w.put(to_string(e.code));
  if (e.field != ElementField::kNone) {
    w.put(": ").put(to_string(e.field)).put(" = ").put_fixed(e.value, 6);
  }
  return w.size();
}

}  // namespace lazo::sgp4
