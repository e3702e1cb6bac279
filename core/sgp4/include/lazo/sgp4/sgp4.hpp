// SGP4/SDP4: the NORAD analytical propagator of mean element sets, written from
//   Hoots & Roehrich, "Models for Propagation of NORAD Element Sets", Spacetrack Report #3
//   (1980), and Vallado, Crawford, Hujsak & Kelso, "Revisiting Spacetrack Report #3",
//   AIAA 2006-6753 (the "improved" reference this implementation is verified against).
//
// Output frame: TEME (true equator, mean equinox of date), km and km/s.
// Time: minutes since the element-set epoch (tsince_min), or an Instant (UTC).
//
// A Propagator is built once per element set and is immutable: every constant SGP4 needs is
// computed at create(); propagate() is const, allocation-free and thread-safe. The only state
// the reference keeps between calls -- the deep-space resonance integrator's last step -- is
// caller-owned here (ResonanceState); results are the same with or without it.
//
// Status codes are numbered like the reference (1..6) plus lazo's own checks (10+).
// See docs/sgp4.md for the symbol table, tolerances and deviations.
#pragma once

#include <cstddef>
#include <cstdint>

#include "lazo/base/result.hpp"
#include "lazo/elements/elements.hpp"
#include "lazo/time/instant.hpp"

namespace lazo::sgp4 {

// 'i' (improved, the default of the 2006 reference) or 'a' (AFSPC operational code: the old
// sidereal-time formula and the AFSPC handling of the node in the Lyddane branch).
enum class OpsMode : std::uint8_t { kImproved, kAfspc };

// Earth models of the reference's getgravconst(). Element sets are fitted with WGS-72.
enum class Gravity : std::uint8_t { kWgs72, kWgs72Old, kWgs84 };

struct GravityModel {
  double mu_km3_s2;    // gravitational parameter
  double radius_km;    // equatorial radius: the SGP4 distance unit ("earth radius", er)
  double xke_per_min;  // sqrt(mu / radius^3) in 1/min: ke of STR#3 (er^1.5 / min)
  double tumin_min;    // 1 / xke: minutes in one time unit
  double j2, j3, j4;   // un-normalised zonal harmonics
  double j3_over_j2;
};
GravityModel gravity_model(Gravity g);

enum class Status : std::uint8_t {
  kOk = 0,
  kMeanEccentricity = 1,       // mean e >= 1 or < -0.001 after drag
  kMeanMotion = 2,             // mean motion <= 0 (deep-space resonance)
  kPerturbedEccentricity = 3,  // e after lunar-solar periodics outside [0, 1]
  kSemiLatusRectum = 4,        // semi-latus rectum < 0
  // 5 is the reference's "epoch elements are sub-orbital", which it no longer raises.
  kDecayed = 6,  // radius < 1 earth radius; the state IS written (as reference)
  // lazo's own checks, after the reference ones succeeded:
  kNonFinite = 10,       // non-finite tsince or a non-finite component in the state
  kRadiusTooLarge = 11,  // |r| > kMaxRadiusKm (a blown-up propagation)
  kUninitialized = 12,   // a default-constructed Propagator
};
const char* to_string(Status s);

// Beyond about Earth's Hill-sphere radius (1.5 million km) a geocentric mean-element theory
// has no meaning; a state farther out is reported as kRadiusTooLarge.
inline constexpr double kMaxRadiusKm = 1.5e6;

// Why create() refused an element set. The reference initialises anything and reports
// trouble only when propagating; lazo refuses elements for which the initialisation itself is
// undefined (division by zero, root of a negative number, NaN).
enum class InitErrorCode : std::uint8_t {
  kNonFinite,      // a used field is NaN or infinite
  kEccentricity,   // e0 outside [0, 1)
  kMeanMotion,     // n0 <= 0
  kUnKozai,        // un-Kozai'd mean motion not positive and finite (e0 too close to 1)
  kEphemerisType,  // ephemeris type 4 (SGP4-XP elements): not SGP4 mean elements
};
const char* to_string(InitErrorCode c);

enum class ElementField : std::uint8_t {
  kNone,
  kEpoch,
  kMeanMotion,
  kEccentricity,
  kInclination,
  kRaan,
  kArgPerigee,
  kMeanAnomaly,
  kBstar,
  kEphemerisType,
};
const char* to_string(ElementField f);

struct InitError {
  InitErrorCode code;
  ElementField field;  // the offending field
  double value;        // its value, in the ElementSet's units
};
// "eccentricity outside [0, 1): eccentricity = 1.020000"
std::size_t describe(const InitError& e, char* out, std::size_t cap);

struct StateTeme {
  double r_km[3];
  double v_km_s[3];
};

// Why a propagation failed, with the state it produced: for kDecayed the state the reference
// still computes (radius below 1 earth radius), for every other code quiet NaNs.
struct PropagationError {
  Status code;  // never kOk
  StateTeme state;
};
// "decayed (radius below 1 earth radius): |r| = 6301.234 km"; the other codes: their phrase.
std::size_t describe(const PropagationError& e, char* out, std::size_t cap);

// Structure-of-arrays output of the batch entry points: six arrays of n doubles each.
struct StateSoA {
  double* rx_km;
  double* ry_km;
  double* rz_km;
  double* vx_km_s;
  double* vy_km_s;
  double* vz_km_s;
};

enum class Regime : std::uint8_t {
  kUninitialized,
  kNearEarth,  // SGP4: period < 225 min
  kDeepSpace,  // SDP4: period >= 225 min, lunar-solar terms and resonances
};
enum class Drag : std::uint8_t {
  kFull,        // all drag terms
  kSimplified,  // perigee below 220 km or deep space: the C1-only drag terms (isimp)
};
enum class Resonance : std::uint8_t {
  kNone,
  kOneDay,   // geosynchronous (period 1200..1800 min)
  kHalfDay,  // Molniya-like 12 h orbits with e >= 0.5
};

// Caller-owned continuation of the resonance integrator (the reference's atime/xli/xni).
// Pass the same object to consecutive propagate() calls of ONE propagator to resume from the
// last 720-minute step instead of integrating from epoch again. Results are bit-identical
// either way; a zero-initialised (or foreign) state simply restarts from epoch.
struct ResonanceState {
  double t_min = 0;       // time of the last integrator step (atime)
  double lambda_rad = 0;  // resonance longitude there (xli)
  double n_rad_min = 0;   // mean motion there (xni)
  // Which propagator wrote it: its lambda at epoch (xlamo) and dlambda/dt term (xfact).
  double owner_lambda0 = 0;
  double owner_xfact = 0;
  // The integrator's rates at t_min (xndt, xldot, xnddt): a pure function of the above, kept
  // so that a resumed call needs no new evaluation until the next step.
  double ndot = 0;
  double ldot = 0;
  double nddot = 0;
};

namespace detail {

// ---- Constants of one element set, grouped by the part of the theory that uses them. ----

// The mean elements at epoch, SGP4 units (radians, radians/minute, earth radii).
struct EpochElements {
  double e0;          // eccentricity
  double i0_rad;      // inclination
  double node0_rad;   // right ascension of the ascending node
  double omega0_rad;  // argument of perigee
  double m0_rad;      // mean anomaly
  double n0_rad_min;  // un-Kozai'd mean motion (n0'' of STR#3)
  double a0_er;       // its semi-major axis (ke / n0'')^(2/3)
  double bstar;       // B* (1/er)
};

// Inclination-dependent coefficients of the long- and short-period terms. Constant for
// near-earth orbits; re-evaluated from the perturbed inclination in deep space.
struct InclinationTerms {
  double sin_i, cos_i;
  double aycof;   // A_ycof = -J3/J2 sin(i) / 2             (long-period, a_yNL)
  double xlcof;   // -J3/J2 sin(i) (3 + 5 cos i) / (4 (1 + cos i))   (long-period, L)
  double con41;   // 3 cos^2 i - 1
  double x1mth2;  // 1 - cos^2 i
  double x7thm1;  // 7 cos^2 i - 1
};

// Secular gravity and drag rates common to both regimes.
struct Secular {
  double mdot;     // dM/dt  (rad/min)
  double argpdot;  // domega/dt
  double nodedot;  // dOmega/dt
  double nodecf;   // drag correction of the node, coefficient of t^2
  double cc1;      // C1
  double cc4;      // C4
  double t2cof;    // 3/2 C1
};

// Drag terms used only when Drag::kFull (near-earth, perigee above 220 km).
struct FullDrag {
  double cc5;     // C5
  double omgcof;  // B* C3 cos(omega0)
  double xmcof;   // -2/3 coef B* / (e0 eta)
  double eta;
  double delmo;   // (1 + eta cos M0)^3
  double sinmao;  // sin M0
  double d2, d3, d4;
  double t3cof, t4cof, t5cof;
};

// Lunar-solar long-period periodic coefficients (dscom -> dpper), "s" solar, "l" lunar.
struct LunarSolarPeriodics {
  double zmos, zmol;  // mean anomaly of the Sun and of the Moon at epoch
  double se2, se3, si2, si3, sl2, sl3, sl4, sgh2, sgh3, sgh4, sh2, sh3;
  double ee2, e3, xi2, xi3, xl2, xl3, xl4, xgh2, xgh3, xgh4, xh2, xh3;
};

struct OneDayResonance {
  double del1, del2, del3;
};
struct HalfDayResonance {
  double d2201, d2211, d3210, d3222, d4410, d4422, d5220, d5232, d5421, d5433;
};

struct DeepSpace {
  LunarSolarPeriodics periodics;
  // Lunar-solar secular rates (dsinit): de/dt, di/dt, dM/dt, dOmega/dt, domega/dt.
  double dedt, didt, dmdt, dnodt, domdt;
  double gsto_rad;  // Greenwich sidereal time at epoch
  Resonance resonance;
  // Resonance integrator: lambda at epoch (xlamo), the constant part of dlambda/dt, and the
  // integrator's rates at epoch (xndt, xldot, xnddt at atime = 0).
  double xlamo_rad, xfact_rad_min;
  double ndot0, ldot0, nddot0;
  union {
    OneDayResonance one_day;
    HalfDayResonance half_day;
  };
};

// Mean elements at some time (the reference's em, inclm, nodem, argpm, mm, nm).
struct MeanState {
  double e, i_rad, node_rad, argp_rad, m_rad, n_rad_min;
};
// Lunar-solar secular terms and the resonance integration (the reference's dspace).
MeanState deep_space_secular(const DeepSpace& ds, const EpochElements& el, double argpdot,
                             double tsince_min, MeanState mean, ResonanceState* cache);
// Lunar-solar periodics applied to the mean elements (the reference's dpper, init = 'n').
MeanState deep_space_periodics(const LunarSolarPeriodics& p, double tsince_min, OpsMode ops,
                               MeanState mean);
// Deep-space initialisation (the reference's dscom and dsinit).
struct DeepSpaceEpoch {
  double epoch_days_1950;  // days since 1949-12-31 00:00 UTC
  double gsto_rad;
  double xke_per_min;
  double mdot, nodedot, argpdot;
};
DeepSpace deep_space_init(const EpochElements& el, const DeepSpaceEpoch& ep);

// lazo's propagation-time sin/cos kernel and 2 pi reduction (sgp4.cpp), exported only for
// their accuracy tests; the propagator uses inlined copies.
void kernel_sin_cos(double x, double* sin_x, double* cos_x);
double kernel_reduce_two_pi(double x);

}  // namespace detail

class Propagator {
 public:
  // An unusable propagator (propagate returns kUninitialized); exists so that arrays of
  // propagators can be declared and filled from create().
  Propagator() = default;

  static Result<Propagator, InitError> create(const ElementSet& elements,
                                              OpsMode ops = OpsMode::kImproved,
                                              Gravity gravity = Gravity::kWgs72);

  // State at tsince_min minutes after epoch (negative: before epoch), or why there is none
  // (PropagationError). `resonance` is an optional caller-owned integrator continuation
  // (ignored outside resonant deep space). The one implementation behind propagate_many's
  // scalar entries and propagate_fleet.
  Result<StateTeme, PropagationError> propagate(double tsince_min,
                                                ResonanceState* resonance = nullptr) const;
  // Same at an instant: tsince from the integer microsecond difference to the epoch.
  Result<StateTeme, PropagationError> propagate_at(Instant t,
                                                   ResonanceState* resonance = nullptr) const {
    return propagate(minutes_since(epoch_, t), resonance);
  }

  // Many times for this satellite: out arrays and status hold n entries each. Each entry is
  // bit-identical to propagate() at that time (no resonance continuation needed: the
  // integrator state is carried along the array). Near earth, groups of four consecutive
  // times are computed together in vector lanes; returns how many times went that way (the
  // rest: groups holding an error status, a non-finite time or an angle past the inlined
  // kernels' range, the tail, and deep space). The group width is max_lanes() (4 with AVX2,
  // 2 with SSE2, 1 without a vector unit) or `lanes` if smaller (1: one by one; for tests and
  // benchmarks). Every width gives the same bits.
  std::size_t propagate_many(const double* tsince_min, std::size_t n, const StateSoA& out,
                             Status* status, int lanes = 0) const;
  // The widest lane group this CPU runs (checked at run time).
  static int max_lanes();

  [[nodiscard]] Regime regime() const { return regime_; }
  [[nodiscard]] Drag drag() const { return drag_; }
  [[nodiscard]] Resonance resonance() const {
    return regime_ == Regime::kDeepSpace ? deep_.resonance : Resonance::kNone;
  }
  [[nodiscard]] OpsMode ops_mode() const { return ops_; }
  [[nodiscard]] Gravity gravity() const { return gravity_; }
  [[nodiscard]] Instant epoch() const { return epoch_; }
  [[nodiscard]] double epoch_days_since_1950() const { return epoch_days_1950_; }
  [[nodiscard]] double gmst_at_epoch_rad() const { return gsto_rad_; }
  [[nodiscard]] const detail::EpochElements& epoch_elements() const { return el_; }
  [[nodiscard]] double period_min() const;

 private:
  // propagate() of each regime.
  Result<StateTeme, PropagationError> near_earth(double t) const;
  Result<StateTeme, PropagationError> deep_space(double t, ResonanceState* resonance) const;

  Regime regime_ = Regime::kUninitialized;
  Drag drag_ = Drag::kSimplified;
  OpsMode ops_ = OpsMode::kImproved;
  Gravity gravity_ = Gravity::kWgs72;
  Instant epoch_{};
  double epoch_days_1950_ = 0;
  double gsto_rad_ = 0;
  // Earth model, in the units the equations use.
  double radius_km_ = 0;
  double xke_ = 0;
  double inv_xke_ = 0;
  double j2_ = 0;
  double j3oj2_ = 0;
  double vkmpersec_ = 0;  // radius * xke / 60: er/min -> km/s
  detail::EpochElements el_{};
  detail::InclinationTerms incl_{};  // at i0 (used as-is near earth)
  detail::Secular sec_{};
  union {
    detail::FullDrag full_drag_;  // regime_ == kNearEarth && drag_ == kFull
    detail::DeepSpace deep_{};    // regime_ == kDeepSpace
  };
};

// One instant for many satellites: entry k of out and status belongs to sats[k].
void propagate_fleet(const Propagator* sats, std::size_t n, Instant t, const StateSoA& out,
                     Status* status);

// The un-Kozai'd mean motion and semi-major axis SGP4 derives from the Kozai mean motion of
// an element set (Kozai -> Brouwer, STR#3 / Vallado's initl). NaN when n0 <= 0 or e0
// outside [0, 1).
struct UnKozai {
  double n0_rad_min;  // n0''
  double a0_er;       // a0'' = (ke / n0'')^(2/3)
};
UnKozai un_kozai(double n0_kozai_rad_min, double e0, double i0_rad, Gravity gravity);

// TLE/OMM units -> SGP4 units, exactly as the reference's twoline2rv converts.
double mean_motion_rad_min(double rev_per_day);
double deg_to_rad(double deg);

}  // namespace lazo::sgp4

namespace lazo {

// Orbital period in minutes and perigee/apogee altitude in km above the WGS-72 equatorial
// radius of an element set, from the Kozai mean motion un-Kozai'd as SGP4 does (same constants).
struct DerivedOrbit {
  double period_min;
  double semi_major_axis_km;
  double perigee_alt_km;
  double apogee_alt_km;
};
DerivedOrbit derive_orbit(const ElementSet& e);

}  // namespace lazo
