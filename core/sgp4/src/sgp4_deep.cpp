// SDP4 deep-space terms: lunar-solar secular and long-period periodic perturbations and the
// 12 h / 24 h geopotential resonances. From Spacetrack Report #3 section 10 (DEEP: DPINIT,
// DPSEC, DPPER) as reorganised by Vallado et al. (AIAA 2006-6753: dscom, dsinit, dspace,
// dpper). Each intermediate is one named constant with its reference name in the comment.
#include <cmath>

#include "lazo/sgp4/sgp4.hpp"
#include "sgp4_math.hpp"

namespace lazo::sgp4::detail {
namespace {

// Solar and lunar constants of STR#3 DEEP.
constexpr double kZes = 0.01675;        // solar eccentricity
constexpr double kZel = 0.05490;        // lunar eccentricity
constexpr double kC1ss = 2.9864797e-6;  // solar perturbation coefficient
constexpr double kC1l = 4.7968065e-7;   // lunar perturbation coefficient
constexpr double kZsinis = 0.39785416;  // sin, cos of the ecliptic obliquity
constexpr double kZcosis = 0.91744867;
constexpr double kZcosgs = 0.1945905;  // cos, sin of the solar perigee argument
constexpr double kZsings = -0.98088458;
constexpr double kZns = 1.19459e-5;    // solar mean motion (rad/min)
constexpr double kZnl = 1.5835218e-4;  // lunar mean motion (rad/min)
// Earth rotation rate, rad/min (7.29211514668855e-5 rad/s).
constexpr double kRptim = 4.37526908801129966e-3;

// Resonance: bounds of the mean motion (rad/min) of the one-day and half-day cases.
constexpr double kOneDayMin = 0.0034906585;
constexpr double kOneDayMax = 0.0052359877;
constexpr double kHalfDayMin = 8.26e-3;
constexpr double kHalfDayMax = 9.24e-3;
constexpr double kHalfDayMinEcc = 0.5;
// Inclinations within 3 deg (5.2359877e-2 rad) of 0 or 180 deg drop the node terms.
constexpr double kEquatorialLimit = 5.2359877e-2;

// Integrator (Euler-Maclaurin): step 720 min, step^2 / 2.
constexpr double kStep = 720.0;
constexpr double kStep2 = 259200.0;

// Geopotential resonance coefficients.
constexpr double kQ22 = 1.7891679e-6;
constexpr double kQ31 = 2.1460748e-6;
constexpr double kQ33 = 2.2123015e-7;
constexpr double kRoot22 = 1.7891679e-6;
constexpr double kRoot44 = 7.3636953e-9;
constexpr double kRoot54 = 2.1765803e-9;
constexpr double kRoot32 = 3.7393792e-7;
constexpr double kRoot52 = 1.1428639e-7;
constexpr double kFasx2 = 0.13130908;
constexpr double kFasx4 = 2.8843198;
constexpr double kFasx6 = 0.37448087;
constexpr double kG22 = 5.7686396;
constexpr double kG32 = 0.95240898;
constexpr double kG44 = 1.8014998;
constexpr double kG52 = 1.0508330;
constexpr double kG54 = 4.4108898;

// Per-body intermediate terms of the third-body expansion (dscom's loop body).
struct ThirdBody {
  double s1, s2, s3, s4, s5, s6, s7;
  double z1, z2, z3, z11, z12, z13, z21, z22, z23, z31, z32, z33;
};

// Orientation of a perturbing body: cos/sin of its perigee argument (g), inclination (i) and
// node (h) relative to the equator, plus its strength coefficient.
struct BodyGeometry {
  double cos_g, sin_g, cos_i, sin_i, cos_h, sin_h, coefficient;
};

struct SatelliteGeometry {
  double e, e_sq, beta_sq, beta;  // em, emsq, betasq, rtemsq
  double sin_i, cos_i;            // sinim, cosim
  double sin_omega, cos_omega;    // sinomm, cosomm
  double inv_n;                   // xnoi = 1 / n
};

ThirdBody third_body(const BodyGeometry& b, const SatelliteGeometry& s) {
  const double a1 = b.cos_g * b.cos_h + b.sin_g * b.cos_i * b.sin_h;
  const double a3 = -b.sin_g * b.cos_h + b.cos_g * b.cos_i * b.sin_h;
  const double a7 = -b.cos_g * b.sin_h + b.sin_g * b.cos_i * b.cos_h;
  const double a8 = b.sin_g * b.sin_i;
  const double a9 = b.sin_g * b.sin_h + b.cos_g * b.cos_i * b.cos_h;
  const double a10 = b.cos_g * b.sin_i;
  const double a2 = s.cos_i * a7 + s.sin_i * a8;
  const double a4 = s.cos_i * a9 + s.sin_i * a10;
  const double a5 = -s.sin_i * a7 + s.cos_i * a8;
  const double a6 = -s.sin_i * a9 + s.cos_i * a10;

  const double x1 = a1 * s.cos_omega + a2 * s.sin_omega;
  const double x2 = a3 * s.cos_omega + a4 * s.sin_omega;
  const double x3 = -a1 * s.sin_omega + a2 * s.cos_omega;
  const double x4 = -a3 * s.sin_omega + a4 * s.cos_omega;
  const double x5 = a5 * s.sin_omega;
  const double x6 = a6 * s.sin_omega;
  const double x7 = a5 * s.cos_omega;
  const double x8 = a6 * s.cos_omega;

  const double emsq = s.e_sq;
  ThirdBody t{};
  t.z31 = 12.0 * x1 * x1 - 3.0 * x3 * x3;
  t.z32 = 24.0 * x1 * x2 - 6.0 * x3 * x4;
  t.z33 = 12.0 * x2 * x2 - 3.0 * x4 * x4;
  const double z1_partial = 3.0 * (a1 * a1 + a2 * a2) + t.z31 * emsq;
  const double z2_partial = 6.0 * (a1 * a3 + a2 * a4) + t.z32 * emsq;
  const double z3_partial = 3.0 * (a3 * a3 + a4 * a4) + t.z33 * emsq;
  t.z11 = -6.0 * a1 * a5 + emsq * (-24.0 * x1 * x7 - 6.0 * x3 * x5);
  t.z12 = -6.0 * (a1 * a6 + a3 * a5) +
          emsq * (-24.0 * (x2 * x7 + x1 * x8) - 6.0 * (x3 * x6 + x4 * x5));
  t.z13 = -6.0 * a3 * a6 + emsq * (-24.0 * x2 * x8 - 6.0 * x4 * x6);
  t.z21 = 6.0 * a2 * a5 + emsq * (24.0 * x1 * x5 - 6.0 * x3 * x7);
  t.z22 = 6.0 * (a4 * a5 + a2 * a6) +
          emsq * (24.0 * (x2 * x5 + x1 * x6) - 6.0 * (x4 * x7 + x3 * x8));
  t.z23 = 6.0 * a4 * a6 + emsq * (24.0 * x2 * x6 - 6.0 * x4 * x8);
  t.z1 = z1_partial + z1_partial + s.beta_sq * t.z31;
  t.z2 = z2_partial + z2_partial + s.beta_sq * t.z32;
  t.z3 = z3_partial + z3_partial + s.beta_sq * t.z33;
  t.s3 = b.coefficient * s.inv_n;
  t.s2 = -0.5 * t.s3 / s.beta;
  t.s4 = t.s3 * s.beta;
  t.s1 = -15.0 * s.e * t.s4;
  t.s5 = x1 * x3 + x2 * x4;
  t.s6 = x2 * x3 + x1 * x4;
  t.s7 = x2 * x4 - x1 * x3;
  return t;
}

// One body's long-period periodic contributions at time t (dpper, one half).
struct BodyPeriodics {
  double e, i, l, gh, h;  // de, di, dL, d(omega) + cos(i) d(Omega) part, d(Omega) sin(i)
};

BodyPeriodics body_periodics(double mean_anomaly_rad, double body_ecc, double ce2, double ce3,
                             double ci2, double ci3, double cl2, double cl3, double cl4,
                             double cgh2, double cgh3, double cgh4, double ch2, double ch3) {
  const double zf = mean_anomaly_rad + 2.0 * body_ecc * m_sin(mean_anomaly_rad);
  const double sinzf = m_sin(zf);
  const double f2 = 0.5 * sinzf * sinzf - 0.25;
  const double f3 = -0.5 * sinzf * m_cos(zf);
  BodyPeriodics p{};
  p.e = ce2 * f2 + ce3 * f3;
  p.i = ci2 * f2 + ci3 * f3;
  p.l = cl2 * f2 + cl3 * f3 + cl4 * sinzf;
  p.gh = cgh2 * f2 + cgh3 * f3 + cgh4 * sinzf;
  p.h = ch2 * f2 + ch3 * f3;
  return p;
}

}  // namespace

namespace {

// Time derivatives of the resonance longitude lambda (xli) and mean motion (xni).
struct ResonanceRates {
  double ndot;   // xndt
  double ldot;   // xldot
  double nddot;  // xnddt
};

ResonanceRates one_day_rates(const OneDayResonance& r, double xfact, double xli, double xni) {
  ResonanceRates d{};
  d.ndot = r.del1 * m_sin(xli - kFasx2) + r.del2 * m_sin(2.0 * (xli - kFasx4)) +
           r.del3 * m_sin(3.0 * (xli - kFasx6));
  d.ldot = xni + xfact;
  const double nddot_over_ldot = r.del1 * m_cos(xli - kFasx2) +
                                 2.0 * r.del2 * m_cos(2.0 * (xli - kFasx4)) +
                                 3.0 * r.del3 * m_cos(3.0 * (xli - kFasx6));
  d.nddot = nddot_over_ldot * d.ldot;
  return d;
}

ResonanceRates half_day_rates(const HalfDayResonance& r, double xfact, double omega, double xli,
                              double xni) {
  const double x2omi = omega + omega;
  const double x2li = xli + xli;
  ResonanceRates d{};
  d.ndot = (r.d2201 * m_sin(x2omi + xli - kG22) + r.d2211 * m_sin(xli - kG22) +
            r.d3210 * m_sin(omega + xli - kG32) + r.d3222 * m_sin(-omega + xli - kG32) +
            r.d4410 * m_sin(x2omi + x2li - kG44) + r.d4422 * m_sin(x2li - kG44) +
            r.d5220 * m_sin(omega + xli - kG52) + r.d5232 * m_sin(-omega + xli - kG52) +
            r.d5421 * m_sin(omega + x2li - kG54) + r.d5433 * m_sin(-omega + x2li - kG54));
  d.ldot = xni + xfact;
  const double nddot_over_ldot =
      (r.d2201 * m_cos(x2omi + xli - kG22) + r.d2211 * m_cos(xli - kG22) +
       r.d3210 * m_cos(omega + xli - kG32) + r.d3222 * m_cos(-omega + xli - kG32) +
       r.d5220 * m_cos(omega + xli - kG52) + r.d5232 * m_cos(-omega + xli - kG52) +
       2.0 * (r.d4410 * m_cos(x2omi + x2li - kG44) + r.d4422 * m_cos(x2li - kG44) +
              r.d5421 * m_cos(omega + x2li - kG54) + r.d5433 * m_cos(-omega + x2li - kG54)));
  d.nddot = nddot_over_ldot * d.ldot;
  return d;
}

}  // namespace

DeepSpace deep_space_init(const EpochElements& el, const DeepSpaceEpoch& ep) {
  DeepSpace ds{};
  ds.gsto_rad = ep.gsto_rad;

  // ---- dscom: geometry of the satellite, the Moon and the Sun at epoch ----
  const double n = el.n0_rad_min;
  const double e = el.e0;
  const double sin_node = m_sin(el.node0_rad);  // snodm
  const double cos_node = m_cos(el.node0_rad);  // cnodm
  SatelliteGeometry sat{};
  sat.e = e;
  sat.sin_omega = m_sin(el.omega0_rad);
  sat.cos_omega = m_cos(el.omega0_rad);
  sat.sin_i = m_sin(el.i0_rad);
  sat.cos_i = m_cos(el.i0_rad);
  sat.e_sq = e * e;
  sat.beta_sq = 1.0 - sat.e_sq;
  sat.beta = m_sqrt(sat.beta_sq);
  sat.inv_n = 1.0 / n;

  // Days since 1900-01-00 12h (the epoch of the lunar theory): 1950 days + 18261.5.
  const double day = ep.epoch_days_1950 + 18261.5;
  const double node_moon = m_fmod(4.5236020 - 9.2422029e-4 * day, kTwoPi);  // xnodce
  const double sin_node_moon = m_sin(node_moon);                            // stem
  const double cos_node_moon = m_cos(node_moon);                            // ctem
  const double zcosil = 0.91375164 - 0.03568096 * cos_node_moon;
  const double zsinil = m_sqrt(1.0 - zcosil * zcosil);
  const double zsinhl = 0.089683511 * sin_node_moon / zsinil;
  const double zcoshl = m_sqrt(1.0 - zsinhl * zsinhl);
  const double gam = 5.8351514 + 0.0019443680 * day;  // lunar perigee longitude
  const double zx_num = 0.39785416 * sin_node_moon / zsinil;
  const double zy = zcoshl * cos_node_moon + 0.91744867 * zsinhl * sin_node_moon;
  const double zx_angle = m_atan2(zx_num, zy);
  const double zx = gam + zx_angle - node_moon;
  const double zcosgl = m_cos(zx);
  const double zsingl = m_sin(zx);

  const ThirdBody sun =
      third_body(BodyGeometry{kZcosgs, kZsings, kZcosis, kZsinis, cos_node, sin_node, kC1ss}, sat);
  const ThirdBody moon = third_body(BodyGeometry{zcosgl, zsingl, zcosil, zsinil,
                                                 zcoshl * cos_node + zsinhl * sin_node,
                                                 sin_node * zcoshl - cos_node * zsinhl, kC1l},
                                    sat);

  LunarSolarPeriodics& lp = ds.periodics;
  lp.zmol = m_fmod(4.7199672 + 0.22997150 * day - gam, kTwoPi);
  lp.zmos = m_fmod(6.2565837 + 0.017201977 * day, kTwoPi);
  const double emsq = sat.e_sq;
  // Solar terms
  lp.se2 = 2.0 * sun.s1 * sun.s6;
  lp.se3 = 2.0 * sun.s1 * sun.s7;
  lp.si2 = 2.0 * sun.s2 * sun.z12;
  lp.si3 = 2.0 * sun.s2 * (sun.z13 - sun.z11);
  lp.sl2 = -2.0 * sun.s3 * sun.z2;
  lp.sl3 = -2.0 * sun.s3 * (sun.z3 - sun.z1);
  lp.sl4 = -2.0 * sun.s3 * (-21.0 - 9.0 * emsq) * kZes;
  lp.sgh2 = 2.0 * sun.s4 * sun.z32;
  lp.sgh3 = 2.0 * sun.s4 * (sun.z33 - sun.z31);
  lp.sgh4 = -18.0 * sun.s4 * kZes;
  lp.sh2 = -2.0 * sun.s2 * sun.z22;
  lp.sh3 = -2.0 * sun.s2 * (sun.z23 - sun.z21);
  // Lunar terms
  lp.ee2 = 2.0 * moon.s1 * moon.s6;
  lp.e3 = 2.0 * moon.s1 * moon.s7;
  lp.xi2 = 2.0 * moon.s2 * moon.z12;
  lp.xi3 = 2.0 * moon.s2 * (moon.z13 - moon.z11);
  lp.xl2 = -2.0 * moon.s3 * moon.z2;
  lp.xl3 = -2.0 * moon.s3 * (moon.z3 - moon.z1);
  lp.xl4 = -2.0 * moon.s3 * (-21.0 - 9.0 * emsq) * kZel;
  lp.xgh2 = 2.0 * moon.s4 * moon.z32;
  lp.xgh3 = 2.0 * moon.s4 * (moon.z33 - moon.z31);
  lp.xgh4 = -18.0 * moon.s4 * kZel;
  lp.xh2 = -2.0 * moon.s2 * moon.z22;
  lp.xh3 = -2.0 * moon.s2 * (moon.z23 - moon.z21);

  // ---- dsinit: lunar-solar secular rates ----
  const bool near_equatorial = el.i0_rad < kEquatorialLimit || el.i0_rad > kPi - kEquatorialLimit;
  const double sin_i = sat.sin_i;
  const double cos_i = sat.cos_i;
  const double ses = sun.s1 * kZns * sun.s5;
  const double sis = sun.s2 * kZns * (sun.z11 + sun.z13);
  const double sls = -kZns * sun.s3 * (sun.z1 + sun.z3 - 14.0 - 6.0 * emsq);
  const double sghs = sun.s4 * kZns * (sun.z31 + sun.z33 - 6.0);
  const double shs_raw = near_equatorial ? 0.0 : -kZns * sun.s2 * (sun.z21 + sun.z23);
  const double shs = sin_i != 0.0 ? shs_raw / sin_i : shs_raw;
  const double sgs = sghs - cos_i * shs;

  ds.dedt = ses + moon.s1 * kZnl * moon.s5;
  ds.didt = sis + moon.s2 * kZnl * (moon.z11 + moon.z13);
  ds.dmdt = sls - kZnl * moon.s3 * (moon.z1 + moon.z3 - 14.0 - 6.0 * emsq);
  const double sghl = moon.s4 * kZnl * (moon.z31 + moon.z33 - 6.0);
  const double shll = near_equatorial ? 0.0 : -kZnl * moon.s2 * (moon.z21 + moon.z23);
  const double domdt_sum = sgs + sghl;
  ds.domdt = sin_i != 0.0 ? domdt_sum - cos_i / sin_i * shll : domdt_sum;
  ds.dnodt = sin_i != 0.0 ? shs + shll / sin_i : shs;

  // ---- dsinit: resonance selection and initial conditions ----
  ds.resonance = Resonance::kNone;
  if (n > kOneDayMin && n < kOneDayMax) ds.resonance = Resonance::kOneDay;
  if (n >= kHalfDayMin && n <= kHalfDayMax && e >= kHalfDayMinEcc) {
    ds.resonance = Resonance::kHalfDay;
  }
  if (ds.resonance == Resonance::kNone) return ds;

  const double theta = m_fmod(ep.gsto_rad, kTwoPi);           // sidereal time at epoch
  const double aonv = m_pow(n / ep.xke_per_min, kTwoThirds);  // 1 / a
  const double xpidot = ep.argpdot + ep.nodedot;

  if (ds.resonance == Resonance::kHalfDay) {
    const double cosisq = cos_i * cos_i;
    const double eoc = e * emsq;
    const double g201 = -0.306 - (e - 0.64) * 0.440;
    const bool low_e = e <= 0.65;
    const double g211 = low_e ? 3.616 - 13.2470 * e + 16.2900 * emsq
                              : -72.099 + 331.819 * e - 508.738 * emsq + 266.724 * eoc;
    const double g310 = low_e ? -19.302 + 117.3900 * e - 228.4190 * emsq + 156.5910 * eoc
                              : -346.844 + 1582.851 * e - 2415.925 * emsq + 1246.113 * eoc;
    const double g322 = low_e ? -18.9068 + 109.7927 * e - 214.6334 * emsq + 146.5816 * eoc
                              : -342.585 + 1554.908 * e - 2366.899 * emsq + 1215.972 * eoc;
    const double g410 = low_e ? -41.122 + 242.6940 * e - 471.0940 * emsq + 313.9530 * eoc
                              : -1052.797 + 4758.686 * e - 7193.992 * emsq + 3651.957 * eoc;
    const double g422 = low_e ? -146.407 + 841.8800 * e - 1629.014 * emsq + 1083.4350 * eoc
                              : -3581.690 + 16178.110 * e - 24462.770 * emsq + 12422.520 * eoc;
    const double g520 = low_e ? -532.114 + 3017.977 * e - 5740.032 * emsq + 3708.2760 * eoc
                              : (e > 0.715
                                     ? -5149.66 + 29936.92 * e - 54087.36 * emsq + 31324.56 * eoc
                                     : 1464.74 - 4664.75 * e + 3763.64 * emsq);
    const bool below_07 = e < 0.7;
    const double g533 = below_07 ? -919.22770 + 4988.6100 * e - 9064.7700 * emsq + 5542.21 * eoc
                                 : -37995.780 + 161616.52 * e - 229838.20 * emsq + 109377.94 * eoc;
    const double g521 = below_07 ? -822.71072 + 4568.6173 * e - 8491.4146 * emsq + 5337.524 * eoc
                                 : -51752.104 + 218913.95 * e - 309468.16 * emsq + 146349.42 * eoc;
    const double g532 = below_07 ? -853.66600 + 4690.2500 * e - 8624.7700 * emsq + 5341.4 * eoc
                                 : -40023.880 + 170470.89 * e - 242699.48 * emsq + 115605.82 * eoc;

    const double sini2 = sin_i * sin_i;
    const double f220 = 0.75 * (1.0 + 2.0 * cos_i + cosisq);
    const double f221 = 1.5 * sini2;
    const double f321 = 1.875 * sin_i * (1.0 - 2.0 * cos_i - 3.0 * cosisq);
    const double f322 = -1.875 * sin_i * (1.0 + 2.0 * cos_i - 3.0 * cosisq);
    const double f441 = 35.0 * sini2 * f220;
    const double f442 = 39.3750 * sini2 * sini2;
    const double f522 = 9.84375 * sin_i *
                        (sini2 * (1.0 - 2.0 * cos_i - 5.0 * cosisq) +
                         0.33333333 * (-2.0 + 4.0 * cos_i + 6.0 * cosisq));
    const double f523 = sin_i * (4.92187512 * sini2 * (-2.0 - 4.0 * cos_i + 10.0 * cosisq) +
                                 6.56250012 * (1.0 + 2.0 * cos_i - 3.0 * cosisq));
    const double f542 = 29.53125 * sin_i *
                        (2.0 - 8.0 * cos_i + cosisq * (-12.0 + 8.0 * cos_i + 10.0 * cosisq));
    const double f543 = 29.53125 * sin_i *
                        (-2.0 - 8.0 * cos_i + cosisq * (12.0 + 8.0 * cos_i - 10.0 * cosisq));

    const double xno2 = n * n;
    const double ainv2 = aonv * aonv;
    const double k2 = 3.0 * xno2 * ainv2;  // temp1 of degree 2
    const double k3 = k2 * aonv;           // degree 3
    const double k4 = k3 * aonv;           // degree 4
    const double k5 = k4 * aonv;           // degree 5
    HalfDayResonance h{};
    const double c22 = k2 * kRoot22;
    h.d2201 = c22 * f220 * g201;
    h.d2211 = c22 * f221 * g211;
    const double c32 = k3 * kRoot32;
    h.d3210 = c32 * f321 * g310;
    h.d3222 = c32 * f322 * g322;
    const double c44 = 2.0 * k4 * kRoot44;
    h.d4410 = c44 * f441 * g410;
    h.d4422 = c44 * f442 * g422;
    const double c52 = k5 * kRoot52;
    h.d5220 = c52 * f522 * g520;
    h.d5232 = c52 * f523 * g532;
    const double c54 = 2.0 * k5 * kRoot54;
    h.d5421 = c54 * f542 * g521;
    h.d5433 = c54 * f543 * g533;
    ds.half_day = h;
    ds.xlamo_rad = m_fmod(el.m0_rad + el.node0_rad + el.node0_rad - theta - theta, kTwoPi);
    ds.xfact_rad_min = ep.mdot + ds.dmdt + 2.0 * (ep.nodedot + ds.dnodt - kRptim) - n;
  } else {
    const double g200 = 1.0 + emsq * (-2.5 + 0.8125 * emsq);
    const double g310 = 1.0 + 2.0 * emsq;
    const double g300 = 1.0 + emsq * (-6.0 + 6.60937 * emsq);
    const double f220 = 0.75 * (1.0 + cos_i) * (1.0 + cos_i);
    const double f311 = 0.9375 * sin_i * sin_i * (1.0 + 3.0 * cos_i) - 0.75 * (1.0 + cos_i);
    const double one_plus_cos = 1.0 + cos_i;
    const double f330 = 1.875 * one_plus_cos * one_plus_cos * one_plus_cos;
    const double del0 = 3.0 * n * n * aonv * aonv;
    OneDayResonance o{};
    o.del2 = 2.0 * del0 * f220 * g200 * kQ22;
    o.del3 = 3.0 * del0 * f330 * g300 * kQ33 * aonv;
    o.del1 = del0 * f311 * g310 * kQ31 * aonv;
    ds.one_day = o;
    ds.xlamo_rad = m_fmod(el.m0_rad + el.node0_rad + el.omega0_rad - theta, kTwoPi);
    ds.xfact_rad_min = ep.mdot + xpidot - kRptim + ds.dmdt + ds.domdt + ds.dnodt - n;
  }
  // The integrator's rates at its starting point (atime = 0, lambda = xlamo, n = n0'').
  const ResonanceRates d0 = ds.resonance == Resonance::kOneDay
                                ? one_day_rates(ds.one_day, ds.xfact_rad_min, ds.xlamo_rad, n)
                                : half_day_rates(ds.half_day, ds.xfact_rad_min,
                                                 el.omega0_rad + ep.argpdot * 0.0, ds.xlamo_rad, n);
  ds.ndot0 = d0.ndot;
  ds.ldot0 = d0.ldot;
  ds.nddot0 = d0.nddot;
  return ds;
}

MeanState deep_space_secular(const DeepSpace& ds, const EpochElements& el, double argpdot, double t,
                             MeanState mean, ResonanceState* cache) {
  // Lunar-solar secular rates
  MeanState m = mean;
  m.e = mean.e + ds.dedt * t;
  m.i_rad = mean.i_rad + ds.didt * t;
  m.argp_rad = mean.argp_rad + ds.domdt * t;
  m.node_rad = mean.node_rad + ds.dnodt * t;
  m.m_rad = mean.m_rad + ds.dmdt * t;
  if (ds.resonance == Resonance::kNone) return m;

  const double theta = m_fmod(ds.gsto_rad + t * kRptim, kTwoPi);

  // Resonance: Euler-Maclaurin integration in 720-min steps from epoch (or from the caller's
  // cached step when it lies between epoch and t), then a Taylor step to t. Works
  // backwards for negative t.
  const bool resume = cache != nullptr && cache->owner_lambda0 == ds.xlamo_rad &&
                      cache->owner_xfact == ds.xfact_rad_min &&
                      !(cache->t_min == 0.0 || t * cache->t_min <= 0.0 ||
                        m_fabs(t) < m_fabs(cache->t_min));
  double atime = resume ? cache->t_min : 0.0;
  double xli = resume ? cache->lambda_rad : ds.xlamo_rad;
  double xni = resume ? cache->n_rad_min : el.n0_rad_min;
  const double delt = t > 0.0 ? kStep : -kStep;
  // Rates at the current point: known for the start (epoch or the cache), evaluated after
  // each step, exactly where the reference evaluates them.
  ResonanceRates d = resume ? ResonanceRates{cache->ndot, cache->ldot, cache->nddot}
                            : ResonanceRates{ds.ndot0, ds.ldot0, ds.nddot0};
  double ft = 0.0;
  for (;;) {
    if (m_fabs(t - atime) < kStep) {
      ft = t - atime;
      break;
    }
    xli = xli + d.ldot * delt + d.ndot * kStep2;
    xni = xni + d.ndot * delt + d.nddot * kStep2;
    atime = atime + delt;
    d = ds.resonance == Resonance::kOneDay
            ? one_day_rates(ds.one_day, ds.xfact_rad_min, xli, xni)
            : half_day_rates(ds.half_day, ds.xfact_rad_min, el.omega0_rad + argpdot * atime, xli,
                             xni);
  }
  if (cache != nullptr) {
    *cache = ResonanceState{atime,  xli,    xni,    ds.xlamo_rad, ds.xfact_rad_min,
                            d.ndot, d.ldot, d.nddot};
  }

  const double n = xni + d.ndot * ft + d.nddot * ft * ft * 0.5;
  const double lambda = xli + d.ldot * ft + d.ndot * ft * ft * 0.5;
  m.m_rad = ds.resonance == Resonance::kOneDay ? lambda - m.node_rad - m.argp_rad + theta
                                               : lambda - 2.0 * m.node_rad + 2.0 * theta;
  const double dndt = n - el.n0_rad_min;
  m.n_rad_min = el.n0_rad_min + dndt;
  return m;
}

MeanState deep_space_periodics(const LunarSolarPeriodics& p, double t, OpsMode ops,
                               MeanState mean) {
  const BodyPeriodics sun = body_periodics(p.zmos + kZns * t, kZes, p.se2, p.se3, p.si2, p.si3,
                                           p.sl2, p.sl3, p.sl4, p.sgh2, p.sgh3, p.sgh4, p.sh2,
                                           p.sh3);
  const BodyPeriodics moon = body_periodics(p.zmol + kZnl * t, kZel, p.ee2, p.e3, p.xi2, p.xi3,
                                            p.xl2, p.xl3, p.xl4, p.xgh2, p.xgh3, p.xgh4, p.xh2,
                                            p.xh3);
  // The reference subtracts the values at epoch (peo, pinco, ...), which it always leaves
  // at zero; so do we (no subtraction).
  const double pe = sun.e + moon.e;
  const double pinc = sun.i + moon.i;
  const double pl = sun.l + moon.l;
  const double pgh = sun.gh + moon.gh;
  const double ph = sun.h + moon.h;

  MeanState out = mean;
  out.i_rad = mean.i_rad + pinc;
  out.e = mean.e + pe;
  const double sinip = m_sin(out.i_rad);
  const double cosip = m_cos(out.i_rad);

  if (out.i_rad >= 0.2) {
    // Apply the periodics directly.
    const double ph_over_sini = ph / sinip;
    const double pgh_node = pgh - cosip * ph_over_sini;
    out.argp_rad = mean.argp_rad + pgh_node;
    out.node_rad = mean.node_rad + ph_over_sini;
    out.m_rad = mean.m_rad + pl;
    return out;
  }

  // Lyddane modification for low inclinations (i < 0.2 rad = 11.459 deg, tested on the
  // perturbed inclination as in the 2006 reference).
  const double sinop = m_sin(mean.node_rad);
  const double cosop = m_cos(mean.node_rad);
  const double dalf = ph * cosop + pinc * cosip * sinop;
  const double dbet = -ph * sinop + pinc * cosip * cosop;
  const double alfdp = sinip * sinop + dalf;
  const double betdp = sinip * cosop + dbet;
  const double node_w = m_fmod(mean.node_rad, kTwoPi);
  // AFSPC: the operational code's intrinsics leave the node in [0, 2pi).
  const double xnoh = (node_w < 0.0 && ops == OpsMode::kAfspc) ? node_w + kTwoPi : node_w;
  const double xls = mean.m_rad + mean.argp_rad + pl + pgh + (cosip - pinc * sinip) * xnoh;
  const double node_atan = m_atan2(alfdp, betdp);
  const double node_a = (node_atan < 0.0 && ops == OpsMode::kAfspc) ? node_atan + kTwoPi
                                                                    : node_atan;
  // Keep the new node on the branch of the old one.
  const double node_new = m_fabs(xnoh - node_a) > kPi
                              ? (node_a < xnoh ? node_a + kTwoPi : node_a - kTwoPi)
                              : node_a;
  out.node_rad = node_new;
  out.m_rad = mean.m_rad + pl;
  out.argp_rad = xls - out.m_rad - cosip * node_new;
  return out;
}

}  // namespace lazo::sgp4::detail
