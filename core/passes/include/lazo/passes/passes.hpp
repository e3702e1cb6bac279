// Passes: when a satellite is above a station's horizon (AOS, TCA, LOS), found over any window
// without missing short low passes, plus the generic search over a function of time it is
// built on.
//
// Two layers (docs/passes.md has the algorithm, the proofs of the bounds and the measurements):
//
//   lazo::search   Root and extremum search over ANY function of time f(t) -> (value, rate),
//                  in the style of Skyfield's searchlib (find_discrete / find_maxima take any
//                  function of time and a step). refine_crossing / refine_maximum /
//                  refine_minimum work on one bracket; scan() walks a window with a step
//                  policy and reports crossings of zero and extrema in time order, including
//                  pairs of crossings hidden between two samples at a local extremum (detected
//                  from the rate's sign change, so a pass whose peak lies between two samples
//                  that are both below the threshold is still found).
//
//   passes         find_passes / for_each_pass / find_soonest_pass for an sgp4::Propagator and
//                  a station: f(t) = elevation(t) - threshold, stepped with bounds derived from
//                  the orbit (visibility cone and orbit-plane distance) so that the far side of
//                  the orbit costs a handful of propagations, and every pass, however short and
//                  low, is bracketed. Per pass: azimuth/elevation at AOS, TCA, LOS, duration,
//                  the Sun's elevation at the station at TCA, the satellite's illumination at
//                  TCA and its shadow intervals inside the pass.
//
// Conventions:
//   * The threshold applies to the GEOMETRIC elevation (frames.hpp), unless PassSettings::
//     refraction names a model: then it applies to the apparent (refracted) elevation.
//   * "Above" means value >= 0 (elevation >= threshold).
//   * A pass already in progress at the window start, or still in progress at its end, is
//     flagged; its AOS (LOS) is then the window edge, never an extrapolated rise (set).
//   * An object that stays above for the whole window is one pass with both flags and
//     PassSummary::kind == kAlwaysAbove; one that never gets above is kNeverAbove.
//   * Results go into a caller buffer or a callback; nothing is allocated.
//
// Freestanding: no heap, no exceptions, no RTTI, no I/O; errors are values.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <type_traits>

#include "lazo/base/result.hpp"
#include "lazo/sgp4/sgp4.hpp"
#include "lazo/sky/frames.hpp"
#include "lazo/sky/refraction.hpp"
#include "lazo/sky/sun.hpp"
#include "lazo/time/instant.hpp"

// =============================================================================================
// Generic search over a function of time
// =============================================================================================
namespace lazo::search {

inline constexpr double kUnknownRate = std::numeric_limits<double>::quiet_NaN();

// One evaluation of f at an instant: its value and, when f knows it, its time derivative.
struct Sample {
  double value = 0.0;
  double rate_per_s = kUnknownRate;        // d(value)/dt per second; NaN = unknown
  double curvature_per_s2 = kUnknownRate;  // d2(value)/dt2, may be approximate; NaN = unknown
};
struct Point {
  Instant t;
  Sample s;
};

// Why f has no point at an instant (f's own answer, or detail::evaluate's check of it).
enum class EvaluationError : std::uint8_t {
  kFailed,     // f cannot be evaluated there (the pass finder's f: SGP4 failed, e.g. the orbit
               // decayed)
  kNonFinite,  // f returned a value that is not finite
};
const char* to_string(EvaluationError e);

// f is any callable Result<Sample, EvaluationError>(Instant): an error (or a non-finite value)
// means "cannot be evaluated at t" and aborts the search with kEvaluation at that instant.
template <class F>
concept FunctionOfTime = std::is_invocable_r_v<Result<Sample, EvaluationError>, F&, Instant>;

// The C form of a function of time: a function pointer and a context pointer.
struct FunctionRef {
  Result<Sample, EvaluationError> (*fn)(void* ctx, Instant t) = nullptr;
  void* ctx = nullptr;
  Result<Sample, EvaluationError> operator()(Instant t) const {
    if (fn == nullptr) return fail(EvaluationError::kFailed);
    return fn(ctx, t);
  }
};

enum class SearchError : std::uint8_t {
  kInvalidArgument,  // empty window, step or tolerance <= 0, endpoints out of order
  kEvaluation,       // f failed (returned false or a non-finite value) at `at`
  kNotBracketed,     // refine_crossing on two samples of the same sign
  kNoConvergence,    // iteration limit; not expected (bisection bounds the iterations)
};
const char* to_string(SearchError e);

struct SearchFailure {
  SearchError code;
  Instant at;
};
// "the function could not be evaluated at 2024-03-01T12:00:00.000Z"
std::size_t describe(const SearchFailure& e, char* out, std::size_t cap);

// Iteration cap of one refinement. Bisection alone halves the bracket every step, so 64 steps
// take any int64 microsecond bracket to 1 us; the cap is a guard, not a tuning knob.
inline constexpr int kMaxRefineIterations = 200;

namespace detail {

inline double to_s(std::int64_t us) { return static_cast<double>(us) * 1e-6; }
inline std::int64_t round_to_us(double us) {
  return static_cast<std::int64_t>(us >= 0.0 ? us + 0.5 : us - 0.5);
}
inline bool below(double v) { return v < 0.0; }  // "above" is value >= 0

// f at t as a point, or why there is none.
template <class F>
Result<Point, EvaluationError> evaluate(F& f, Instant t) {
  const Result<Sample, EvaluationError> s = f(t);
  if (!s) return fail(s.error());
  if (!std::isfinite(s->value)) return fail(EvaluationError::kNonFinite);
  return Point{t, *s};
}

struct Bracket {
  Point lo;
  Point hi;
};

// Shrinks [a, b], on which key(a) and key(b) have opposite signs (key = value or rate), until
// its width is <= tol_us. Newton steps from the newest point when the key's derivative is known
// (the rate for the value, the curvature for the rate; an approximate derivative only slows the
// convergence, the bracket keeps it safe); Illinois regula falsi otherwise; bisection whenever
// three steps failed to halve the bracket. Every trial point keeps tol/2 away from the ends, so
// once the root is located to better than tol the next evaluation closes the bracket.
enum class Key : std::uint8_t { kValue, kRate };
inline double key_of(const Point& p, Key k) {
  return k == Key::kValue ? p.s.value : p.s.rate_per_s;
}
inline double slope_of(const Point& p, Key k) {
  return k == Key::kValue ? p.s.rate_per_s : p.s.curvature_per_s2;
}

// Newton target of p (offset from `base`, microseconds), or -1 when unusable.
inline double newton_target(const Point& p, Key key, Instant base) {
  const double slope = slope_of(p, key);
  if (!std::isfinite(slope) || slope == 0.0) return -1.0;
  return static_cast<double>(p.t - base) - key_of(p, key) / slope * 1e6;
}

// When a trial point has no finite key (f gives no rate), *key_missing is set and the failure
// carries the bracket reached so far in `at` (the caller falls back to a key-free method).
template <class F>
Result<Bracket, SearchFailure> shrink_bracket(F& f, Point a, Point b, std::int64_t tol_us, Key key,
                                              bool* key_missing = nullptr,
                                              Bracket* reached = nullptr) {
  double fa = key_of(a, key);
  double fb = key_of(b, key);
  const bool a_below = below(fa);
  int retained = 0;  // -1: a kept in the last step, +1: b kept
  std::int64_t width_before = b.t - a.t;
  int steps_since_halving = 0;
  // Start Newton from the end whose step lands inside the bracket and is the shorter.
  Point newest = a;
  {
    const double w0 = static_cast<double>(b.t - a.t);
    const double xa = newton_target(a, key, a.t);
    const double xb = newton_target(b, key, a.t);
    const bool ok_a = xa > 0.0 && xa < w0;
    const bool ok_b = xb > 0.0 && xb < w0;
    if (ok_b && (!ok_a || w0 - xb < xa)) newest = b;
  }
  for (int it = 0; it < kMaxRefineIterations; ++it) {
    const std::int64_t width = b.t - a.t;
    if (width <= tol_us) return Bracket{a, b};
    const double w = static_cast<double>(width);
    double x = -1.0;  // trial offset from a.t, microseconds
    if (steps_since_halving >= 3) {
      x = 0.5 * w;
    } else {
      const double xn = newton_target(newest, key, a.t);
      if (xn > 0.0 && xn < w) {
        // Converged: the Newton step from an evaluated point is below tol/2, so that point is
        // within ~tol/2 of the root (the step's own error is quadratic in it; linear with a
        // small factor when the derivative is approximate).
        const double step = xn - static_cast<double>(newest.t - a.t);
        if (std::fabs(step) <= 0.5 * static_cast<double>(tol_us)) return Bracket{newest, newest};
        x = xn;
      }
      if (x < 0.0) x = w * fa / (fa - fb);  // regula falsi on the (Illinois-scaled) keys
    }
    const double guard = 0.5 * static_cast<double>(tol_us < width / 2 ? tol_us : width / 2);
    if (!(x >= guard)) x = guard;  // also catches NaN
    if (x > w - guard) x = w - guard;
    std::int64_t dx = round_to_us(x);
    if (dx <= 0) dx = 1;
    if (dx >= width) dx = width - 1;
    const auto em = evaluate(f, a.t + dx);
    if (!em) return fail(SearchFailure{SearchError::kEvaluation, a.t + dx});
    const Point& m = *em;
    const double fm = key_of(m, key);
    if (!std::isfinite(fm)) {
      if (key_missing != nullptr) *key_missing = true;
      if (reached != nullptr) *reached = Bracket{a, b};
      return fail(SearchFailure{SearchError::kEvaluation, m.t});
    }
    newest = m;
    if (below(fm) == a_below) {
      a = m;
      fa = fm;
      if (retained == +1) fb *= 0.5;  // Illinois: b kept twice in a row
      retained = +1;
    } else {
      b = m;
      fb = fm;
      if (retained == -1) fa *= 0.5;
      retained = -1;
    }
    if (2 * (b.t - a.t) <= width_before) {
      width_before = b.t - a.t;
      steps_since_halving = 0;
    } else {
      ++steps_since_halving;
    }
  }
  return fail(SearchFailure{SearchError::kNoConvergence, a.t});
}

// Golden-section search for the maximum of the value on [a, b] (no rate needed).
template <class F>
Result<Point, SearchFailure> golden_maximum(F& f, Point a, Point b, std::int64_t tol_us) {
  constexpr double kInvPhi = 0.6180339887498949;
  Point best = a.s.value >= b.s.value ? a : b;
  std::int64_t lo = 0;
  std::int64_t hi = b.t - a.t;
  const Instant t0 = a.t;
  std::int64_t xc = hi - round_to_us(kInvPhi * static_cast<double>(hi));
  std::int64_t xd = round_to_us(kInvPhi * static_cast<double>(hi));
  const auto ec = evaluate(f, t0 + xc);
  if (!ec) return fail(SearchFailure{SearchError::kEvaluation, t0 + xc});
  const auto ed = evaluate(f, t0 + xd);
  if (!ed) return fail(SearchFailure{SearchError::kEvaluation, t0 + xd});
  Point c = *ec;
  Point d = *ed;
  for (int it = 0; it < kMaxRefineIterations && hi - lo > tol_us; ++it) {
    if (c.s.value >= d.s.value) {
      hi = xd;
      xd = xc;
      d = c;
      xc = hi - round_to_us(kInvPhi * static_cast<double>(hi - lo));
      if (xc >= xd) xc = xd - 1;
      if (xc <= lo) break;
      const auto e = evaluate(f, t0 + xc);
      if (!e) return fail(SearchFailure{SearchError::kEvaluation, t0 + xc});
      c = *e;
    } else {
      lo = xc;
      xc = xd;
      c = d;
      xd = lo + round_to_us(kInvPhi * static_cast<double>(hi - lo));
      if (xd <= xc) xd = xc + 1;
      if (xd >= hi) break;
      const auto e = evaluate(f, t0 + xd);
      if (!e) return fail(SearchFailure{SearchError::kEvaluation, t0 + xd});
      d = *e;
    }
  }
  if (c.s.value > best.s.value) best = c;
  if (d.s.value > best.s.value) best = d;
  return best;
}

// f with value and rate negated: minima of f are maxima of it.
template <class F>
struct Negated {
  F& f;
  Result<Sample, EvaluationError> operator()(Instant t) {
    const Result<Sample, EvaluationError> s = f(t);
    if (!s) return s;
    return Sample{-s->value, -s->rate_per_s, -s->curvature_per_s2};
  }
};
inline Point negate(Point p) {
  return Point{p.t, Sample{-p.s.value, -p.s.rate_per_s, -p.s.curvature_per_s2}};
}

}  // namespace detail

// The zero crossing of f between two samples of opposite sign ("above" = value >= 0), to within
// tol_us: the returned point is an evaluated point, either the end with the smaller |value| of a
// final bracket no wider than tol_us or a point whose Newton step is below tol_us / 2. With a known
// rate this is a safeguarded Newton iteration (typically 3-5 evaluations from a few minutes to 1
// ms); without, Illinois regula falsi.
template <FunctionOfTime F>
Result<Point, SearchFailure> refine_crossing(F& f, Point a, Point b, std::int64_t tol_us) {
  if (!(a.t < b.t) || tol_us <= 0) return fail(SearchFailure{SearchError::kInvalidArgument, a.t});
  if (detail::below(a.s.value) == detail::below(b.s.value)) {
    return fail(SearchFailure{SearchError::kNotBracketed, a.t});
  }
  const auto br = detail::shrink_bracket(f, a, b, tol_us, detail::Key::kValue);
  if (!br) return fail(br.error());
  return std::fabs(br->lo.s.value) <= std::fabs(br->hi.s.value) ? br->lo : br->hi;
}

// The local maximum of f on [a, b] to within tol_us. When both ends carry a known rate with
// rate(a) > 0 >= rate(b), it is the root of the rate (Newton on the curvature when f gives one,
// Illinois otherwise); else golden-section search on the value. The returned point is the best
// evaluated (its value is exact, not interpolated).
template <FunctionOfTime F>
Result<Point, SearchFailure> refine_maximum(F& f, Point a, Point b, std::int64_t tol_us) {
  if (!(a.t < b.t) || tol_us <= 0) return fail(SearchFailure{SearchError::kInvalidArgument, a.t});
  const double ra = a.s.rate_per_s;
  const double rb = b.s.rate_per_s;
  if (std::isfinite(ra) && std::isfinite(rb) && ra > 0.0 && rb <= 0.0) {
    if (rb == 0.0) return b;
    bool no_rate = false;
    detail::Bracket reached{a, b};
    const auto br = detail::shrink_bracket(f, a, b, tol_us, detail::Key::kRate, &no_rate, &reached);
    if (br) return br->lo.s.value >= br->hi.s.value ? br->lo : br->hi;
    if (!no_rate) return fail(br.error());
    // The ends had rates (e.g. finite differences of scan()) but f itself gives none.
    return detail::golden_maximum(f, reached.lo, reached.hi, tol_us);
  }
  return detail::golden_maximum(f, a, b, tol_us);
}

template <FunctionOfTime F>
Result<Point, SearchFailure> refine_minimum(F& f, Point a, Point b, std::int64_t tol_us) {
  detail::Negated<F> g{f};
  const auto m = refine_maximum(g, detail::negate(a), detail::negate(b), tol_us);
  if (!m) return fail(m.error());
  return detail::negate(*m);
}

// ---- Scanning a window ------------------------------------------------------------------------

enum class EventKind : std::uint8_t {
  kWindowStart,  // the first sample (at `from`), always reported first
  kRising,       // value crosses from < 0 to >= 0
  kFalling,      // value crosses from >= 0 to < 0
  kMaximum,      // a local maximum strictly inside the window (from < t < to)
  kMinimum,      // a local minimum strictly inside the window
  kWindowEnd,    // the last sample (at `to`), reported last unless the scan was stopped
};
const char* to_string(EventKind k);

struct Event {
  EventKind kind;
  Point at;
};

// What the step policy tells the scan after each sample: how far to go, and whether the caller
// vouches that nothing happens on the way (no crossing, no extremum worth reporting) so the
// interval needs no look at the rates. A policy may also stop the scan.
struct StepAdvice {
  std::int64_t step_us;
  bool no_event = false;
  bool stop = false;
};
struct FixedStep {
  std::int64_t step_us;
  StepAdvice operator()(const Point&) const { return StepAdvice{step_us, false, false}; }
};

struct ScanOptions {
  std::int64_t tolerance_us = 1000;  // every reported crossing/extremum to within this
  bool report_maxima = true;
  bool report_minima = true;
};

// Sample f at t; if f does not provide the rate, estimate it by a forward difference over
// h = max(tol_us, 1 ms) (one more evaluation). The error is that of the sample at t, or of the
// one at t + h when only that one fails.
template <FunctionOfTime F>
Result<Point, EvaluationError> sample_with_rate(F& f, Instant t, std::int64_t tol_us) {
  Result<Point, EvaluationError> p = detail::evaluate(f, t);
  if (p && !std::isfinite(p->s.rate_per_s)) {
    const std::int64_t h = tol_us > 1000 ? tol_us : 1000;
    const auto q = detail::evaluate(f, t + h);
    if (q) p->s.rate_per_s = (q->s.value - p->s.value) / detail::to_s(h);
    else p = fail(q.error());
  }
  return p;  // one object on every path: built in the caller's place
}

// Walks [from, to] taking the steps `policy(point)` advises, and reports to `on_event(const
// Event&) -> bool` (false stops the scan) the window start, every crossing of zero, the local
// extrema asked for, and the window end, in time order.
//
// THE ASSUMPTION (the analogue of Skyfield's step_days): between two consecutive samples not
// vouched for by the policy, f has at most one local extremum. Then the sign of the rate at both
// ends tells whether an extremum lies between them, and its refined value tells whether it hides
// two crossings -- the case of a peak poking above zero between two samples that are both below.
// Returns the number of events reported.
// (clang-format 14 would join the requires-clause and the declaration into one line.)
// clang-format off
template <FunctionOfTime F, class Policy, class OnEvent>
  requires std::is_invocable_r_v<StepAdvice, Policy&, const Point&> &&
           std::is_invocable_r_v<bool, OnEvent&, const Event&>
Result<std::size_t, SearchFailure> scan(F& f, Instant from, Instant to, Policy&& policy,
                                        const ScanOptions& opt, OnEvent&& on_event) {
  // clang-format on
  using detail::below;
  if (!(from < to) || opt.tolerance_us <= 0) {
    return fail(SearchFailure{SearchError::kInvalidArgument, from});
  }
  const std::int64_t tol = opt.tolerance_us;
  std::size_t count = 0;
  auto emit = [&](EventKind k, const Point& p) -> bool {
    ++count;
    return on_event(Event{k, p});
  };
  const auto first = sample_with_rate(f, from, tol);
  if (!first) return fail(SearchFailure{SearchError::kEvaluation, from});
  Point a = *first;
  if (!emit(EventKind::kWindowStart, a)) return count;
  while (a.t < to) {
    const StepAdvice adv = policy(a);
    if (adv.stop) return count;
    const std::int64_t step = adv.step_us > 0 ? adv.step_us : 1;
    const Instant tb = (to - a.t <= step) ? to : a.t + step;
    const auto next = sample_with_rate(f, tb, tol);
    if (!next) return fail(SearchFailure{SearchError::kEvaluation, tb});
    const Point b = *next;
    const bool a_below = below(a.s.value);
    const bool b_below = below(b.s.value);
    if (!(adv.no_event && a_below == b_below)) {
      const double ra = a.s.rate_per_s;
      const double rb = b.s.rate_per_s;
      const bool has_max = ra > 0.0 && rb <= 0.0;
      const bool has_min = ra < 0.0 && rb >= 0.0;
      const bool need_max = has_max && ((a_below && b_below) || opt.report_maxima);
      const bool need_min = has_min && ((!a_below && !b_below) || opt.report_minima);
      if (need_max || need_min) {
        auto m = need_max ? refine_maximum(f, a, b, tol) : refine_minimum(f, a, b, tol);
        if (!m) return fail(m.error());
        const Point ext = *m;
        const bool m_below = below(ext.s.value);
        if (m_below != a_below && a.t < ext.t) {
          const auto c = refine_crossing(f, a, ext, tol);
          if (!c) return fail(c.error());
          if (!emit(a_below ? EventKind::kRising : EventKind::kFalling, *c)) return count;
        }
        // The refined extremum may coincide with an end (it is within tol of the true one, and
        // an evaluated point): the previous interval did not report it (there rate(a) > 0 for a
        // maximum, < 0 for a minimum), the next one will not either. Only the window's own
        // edges are left out.
        if ((ext.t > a.t || a.t > from) && (ext.t < b.t || b.t < to)) {
          if ((need_max && opt.report_maxima) || (need_min && opt.report_minima)) {
            if (!emit(need_max ? EventKind::kMaximum : EventKind::kMinimum, ext)) return count;
          }
        }
        if (m_below != b_below && ext.t < b.t) {
          const auto c = refine_crossing(f, ext, b, tol);
          if (!c) return fail(c.error());
          if (!emit(m_below ? EventKind::kRising : EventKind::kFalling, *c)) return count;
        }
      } else if (a_below != b_below) {
        const auto c = refine_crossing(f, a, b, tol);
        if (!c) return fail(c.error());
        if (!emit(a_below ? EventKind::kRising : EventKind::kFalling, *c)) return count;
      }
    }
    a = b;
  }
  emit(EventKind::kWindowEnd, a);
  return count;
}

// Fixed step (Skyfield's step_days): at most one extremum of f per step_us.
// (clang-format 14 would join the requires-clause and the declaration into one line.)
// clang-format off
template <FunctionOfTime F, class OnEvent>
  requires std::is_invocable_r_v<bool, OnEvent&, const Event&>
Result<std::size_t, SearchFailure> scan(F& f, Instant from, Instant to, std::int64_t step_us,
                                        const ScanOptions& opt, OnEvent&& on_event) {
  // clang-format on
  if (step_us <= 0) return fail(SearchFailure{SearchError::kInvalidArgument, from});
  return scan(f, from, to, FixedStep{step_us}, opt, on_event);
}

}  // namespace lazo::search

// =============================================================================================
// Passes
// =============================================================================================
namespace lazo {

// The elevation of a satellite at a station as a function of time, for lazo::search:
// value = elevation - threshold_deg (apparent elevation if `refraction` names a model,
// geometric otherwise), rate in deg/s from the SGP4 velocity, curvature in deg/s^2 from the
// two-body acceleration (approximate: J2 is left out; used only to speed up Newton steps).
// Stateless: every call propagates and rotates with earth_rotation_at(t, dut1_s). The pass finder
// uses an equivalent, faster internal sampler; this one is for callers' own searches and for
// checking it.
class ElevationFunction {
 public:
  ElevationFunction(const sgp4::Propagator& sat, const StationFrame& station, double dut1_s = 0.0,
                    const RefractionSettings& refraction = refraction_none(),
                    double threshold_deg = 0.0)
      : sat_(&sat),
        station_(&station),
        dut1_s_(dut1_s),
        refraction_(refraction),
        threshold_deg_(threshold_deg) {}
  Result<search::Sample, search::EvaluationError> operator()(Instant t) const;

 private:
  const sgp4::Propagator* sat_;
  const StationFrame* station_;
  double dut1_s_;
  RefractionSettings refraction_;
  double threshold_deg_;
};

struct PassWindow {
  Instant from;
  Instant to;  // > from
};

// The look at one event of a pass.
struct PassEvent {
  Instant t;
  double az_deg;  // [0, 360), from north through east
  double el_geometric_deg;
  double el_apparent_deg;  // = el_geometric_deg when PassSettings::refraction is kNone
  double range_km;
};

// An interval inside a pass during which the satellite is not fully sunlit (conical model of
// sun.hpp: penumbra or umbra), with the umbra part of it. Clipped to the pass: an interval that
// began before AOS starts at AOS with starts_at_aos set, likewise ends_at_los.
struct ShadowInterval {
  Instant enter;  // the Sun's disk starts to be covered (or AOS if starts_at_aos)
  Instant exit;   // the Sun's disk is whole again (or LOS if ends_at_los)
  bool starts_at_aos;
  bool ends_at_los;
  bool has_umbra;       // the satellite is in umbra between umbra_enter and umbra_exit
  Instant umbra_enter;  // valid when has_umbra (clipped to [enter, exit] likewise)
  Instant umbra_exit;
};
inline constexpr std::size_t kMaxShadowIntervals = 4;

struct Pass {
  PassEvent aos;  // rise through the threshold, or the window start if starts_before_window
  PassEvent tca;  // the highest elevation of the pass inside the window (max elevation)
  PassEvent los;  // set through the threshold, or the window end if ends_after_window
  double duration_s;
  bool starts_before_window;        // in progress at the window start: aos is the window start
  bool ends_after_window;           // in progress at the window end: los is the window end
  bool culmination_at_window_edge;  // elevation was still rising at the end (or falling at the
                                    // start): the true culmination lies outside the window
  // Lighting (when PassSettings::compute_lighting or a lighting/darkness filter is set;
  // otherwise NaN / kSunlit / 0).
  double sun_elevation_at_tca_deg;  // geometric elevation of the Sun's centre at the station
  Illumination illumination_at_tca;
  double sunlit_fraction_at_tca;  // 1 sunlit .. 0 umbra
  std::uint8_t shadow_count;      // entries of `shadow` used
  bool shadow_truncated;          // more than kMaxShadowIntervals (long always-up windows)
  ShadowInterval shadow[kMaxShadowIntervals];
};

// Filters on the satellite's lighting over the pass (computed from the shadow intervals).
enum class LightingFilter : std::uint8_t {
  kAny,       // no filter
  kSunlit,    // keep passes with some time fully sunlit (a satellite you can see)
  kEclipsed,  // keep passes with some time in umbra (a satellite a ground light can reach
              // against a dark background)
};

struct PassSettings {
  double min_elevation_deg = 0.0;  // the threshold, -89..89.9
  // kNone: the threshold is on the geometric elevation. Otherwise it is on the apparent
  // elevation for this refraction model (refraction.hpp).
  RefractionSettings refraction = refraction_none();
  double dut1_s = 0.0;               // UT1 - UTC, seconds (IERS); |dut1| < 1
  std::int64_t tolerance_us = 1000;  // AOS, TCA, LOS to within this; 1 .. 100,000 (0.1 s)
  bool compute_lighting = true;      // Sun elevation, illumination and shadow intervals
  // Darkness filter: keep a pass only if the Sun's geometric elevation at the station AT TCA is
  // <= this (e.g. -6 civil, -12 nautical, -18 astronomical twilight). 90 = no filter.
  double max_sun_elevation_deg = 90.0;
  LightingFilter lighting = LightingFilter::kAny;
  // The caller's own filter, applied after the ones above to each pass that passed them: false
  // rejects the pass (counted in PassSummary::filtered_out; find_soonest_pass then looks on).
  // Called on the searching thread with the satellite being searched; nullptr fn = none.
  struct Accept {
    bool (*fn)(void* ctx, const sgp4::Propagator& sat, const Pass& pass) = nullptr;
    void* ctx = nullptr;
  };
  Accept accept{};
};

enum class WindowKind : std::uint8_t {
  kNeverAbove,   // no instant of the window is above the threshold
  kPasses,       // one or more passes with at least one rise or set inside the window
  kAlwaysAbove,  // above the threshold over the whole window (e.g. GEO): one flagged pass
};
const char* to_string(WindowKind k);

struct PassSummary {
  std::size_t count = 0;         // passes delivered (buffer entries written / callbacks made)
  std::size_t filtered_out = 0;  // passes found but rejected by the darkness/lighting filters
  WindowKind kind = WindowKind::kNeverAbove;  // geometry over the searched span, before filters
  bool excluded_by_geometry = false;          // the orbit can never reach the threshold from this
                                      // station (latitude vs inclination): nothing propagated
  bool stopped = false;           // the callback asked to stop
  std::uint32_t evaluations = 0;  // SGP4 propagations spent (cost diagnostics)
};

enum class PassErrorCode : std::uint8_t {
  kInvalidWindow,    // to <= from
  kInvalidSettings,  // threshold, tolerance, dut1, filters not finite or out of range
  kPropagation,      // SGP4 failed inside the window (status, at)
  kBufferFull,       // more passes than capacity: the first `capacity` are written
  kCancelled,        // the progress callback returned false
  kSearch,           // the numerical search failed (not expected)
  kNoSatellites,     // find_soonest_pass: n == 0 or sats == nullptr
};
const char* to_string(PassErrorCode c);

struct PassError {
  PassErrorCode code;
  sgp4::Status status = sgp4::Status::kOk;  // for kPropagation
  Instant at{};                             // where SGP4 failed / where the search stopped
  std::size_t passes_written = 0;
  // kBufferFull: an instant between the last stored pass and the next one (below the threshold):
  // search again from here to get the rest.
  Instant resume_at{};
};
// "SGP4 failed inside the window: decayed (radius below 1 earth radius) at 2024-...Z",
// "more passes than the buffer holds: 64 written, resume at 2024-...Z"
std::size_t describe(const PassError& e, char* out, std::size_t cap);

// Receives each pass; return false to stop the search (PassSummary::stopped).
struct PassSink {
  bool (*fn)(void* ctx, const Pass& pass) = nullptr;
  void* ctx = nullptr;
};

namespace detail {
Result<PassSummary, PassError> find_passes_impl(const sgp4::Propagator& sat,
                                                const StationFrame& station,
                                                const PassWindow& window,
                                                const PassSettings& settings, PassSink sink,
                                                Instant latest_aos);
}  // namespace detail

// All passes in the window, in time order, into out[0..capacity). More than `capacity` passes
// is the error kBufferFull (out holds the first `capacity`; error().resume_at continues).
Result<PassSummary, PassError> find_passes(const sgp4::Propagator& sat, const StationFrame& station,
                                           const PassWindow& window, const PassSettings& settings,
                                           Pass* out, std::size_t capacity);

// The same, one callback per pass: on_pass(const Pass&) -> bool (false stops).
// (clang-format 14 would join the requires-clause and the declaration into one line.)
// clang-format off
template <class OnPass>
  requires std::is_invocable_r_v<bool, OnPass&, const Pass&>
Result<PassSummary, PassError> for_each_pass(const sgp4::Propagator& sat,
                                             const StationFrame& station,
                                             const PassWindow& window,
                                             const PassSettings& settings, OnPass&& on_pass) {
  // clang-format on
  using Fn = std::remove_reference_t<OnPass>;
  PassSink sink{[](void* ctx, const Pass& p) -> bool { return (*static_cast<Fn*>(ctx))(p); },
                const_cast<void*>(static_cast<const void*>(&on_pass))};
  return detail::find_passes_impl(sat, station, window, settings, sink, window.to);
}

// ---- The soonest pass over many satellites (the "closest satellite" button) -----------------
// Called after each satellite: done of total; return false to cancel (error kCancelled).
using ProgressFn = bool (*)(void* ctx, std::size_t done, std::size_t total);

struct SoonestOptions {
  // A pass already in progress at the window start counts, with AOS = window start (it is up
  // now). false: only passes that rise inside the window.
  bool include_in_progress = true;
  ProgressFn progress = nullptr;
  void* progress_ctx = nullptr;
};

struct SoonestPass {
  bool found = false;
  std::size_t satellite_index = 0;    // into sats[]
  Pass pass{};                        // the full pass (TCA and LOS searched up to window.to)
  std::size_t satellites_failed = 0;  // skipped: SGP4 failed for them inside the window
  std::size_t first_failed_index = 0;
};

// The pass with the earliest AOS (ties: the lowest index) among sats[0..n), honouring the
// settings' threshold and filters. Each satellite is searched only up to the best AOS so far.
Result<SoonestPass, PassError> find_soonest_pass(const sgp4::Propagator* sats, std::size_t n,
                                                 const StationFrame& station,
                                                 const PassWindow& window,
                                                 const PassSettings& settings,
                                                 const SoonestOptions& options = {});

}  // namespace lazo
