// The pointing-model fit (fit.hpp, docs/pointing-model.md): Gauss-Newton with Levenberg-Marquardt
// damping on the exact model, a forward-difference Jacobian of MountModel::forward, normal
// equations accumulated sighting by sighting (no per-sighting storage), Cholesky on the
// Jacobi-scaled 13 x 13 normal matrix.
#include "lazo/calib/fit.hpp"

#include <cmath>

#include "scaled_cholesky.hpp"

namespace lazo {
namespace {

constexpr int kN = kPointingTermCount;
constexpr int kMaxIterations = 40;
// Finite-difference steps: far above the float storage of a term (1e-6 deg at 10 deg), far
// below where the model's curvature matters (the terms act to first order).
constexpr double kAngleStepDeg = 1e-3;
constexpr double kScaleStep = 1e-5;
// A step below these moves no residual by more than ~1e-4 arcsec: the fit has settled.
constexpr double kAngleConvergedDeg = 1e-7;
constexpr double kScaleConverged = 1e-9;
// Targets closer than this count as one point of the sky (the degenerate-input check).
constexpr double kDistinctDeg = 1.0;

constexpr PointingTerm kBasicOrder[] = {PointingTerm::kIndex0,      PointingTerm::kIndex1,
                                        PointingTerm::kTilt0,       PointingTerm::kTilt1,
                                        PointingTerm::kCollimation, PointingTerm::kNonPerp,
                                        PointingTerm::kFlexure};
constexpr PointingTerm kEmpiricalOrder[] = {PointingTerm::kScale0,    PointingTerm::kScale1,
                                            PointingTerm::kHarm0Sin2, PointingTerm::kHarm0Cos2,
                                            PointingTerm::kHarm1Sin2, PointingTerm::kHarm1Cos2};

bool is_scale(PointingTerm t) { return t == PointingTerm::kScale0 || t == PointingTerm::kScale1; }
double fd_step(PointingTerm t) { return is_scale(t) ? kScaleStep : kAngleStepDeg; }
bool has_bit(std::uint16_t mask, PointingTerm t) { return (mask & term_bit(t)) != 0; }

struct TermSet {
  PointingTerm t[kN] = {};
  int k = 0;
  void add(PointingTerm x) { t[k++] = x; }
  [[nodiscard]] TermSet with(PointingTerm x) const {
    TermSet r;
    for (int j = 0; j < k; ++j) r.add(t[j]);
    r.add(x);
    return r;
  }
};

// Everything one pass over the sightings gives: J^T W J, J^T W r, r^T W r and sum of weights.
struct Normal {
  double a[kN][kN];
  double b[kN];
  double ssr;
  double wsum;
};

Vec3 unit_of(Vec3 v) { return (1.0 / norm(v)) * v; }

// Residual (deg) of a sighting, target minus model, along increasing azimuth and elevation.
void residual(const MountModel& m, const Sighting& s, double out[2]) {
  const Vec3 t = unit_of(s.target_enu);
  const Vec3 d = t - m.forward(s.axis_deg[0], s.axis_deg[1]);
  Vec3 az{t.y, -t.x, 0.0};
  const double h = norm(az);
  az = h > 1e-12 ? (1.0 / h) * az : Vec3{1.0, 0.0, 0.0};  // at the zenith: any horizontal
  const Vec3 el = cross(az, t);
  out[0] = dot(d, az) * kRadToDeg;
  out[1] = dot(d, el) * kRadToDeg;
}

class Fitter {
 public:
  Fitter(const FitRequest& rq, const Sighting* s, std::size_t n, std::uint16_t held)
      : rq_(rq), s_(s), n_(n), held_(held) {
    // Unknown sigmas weigh as the mean of the known weights (all unknown: all equal).
    double sum = 0;
    std::size_t known = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (s[i].sigma_deg > 0) {
        sum += 1.0 / (s[i].sigma_deg * s[i].sigma_deg);
        ++known;
      }
    }
    default_w_ = known > 0 ? sum / static_cast<double>(known) : 1.0;
    all_known_ = n > 0 && known == n;
  }

  bool all_sigmas_known() const { return all_known_; }

  double weight(std::size_t i) const {
    const double sg = s_[i].sigma_deg;
    return sg > 0 ? 1.0 / (sg * sg) : default_w_;
  }

  // The model of a parameter vector over a term set: held terms from the request, the rest.
  PointingModel model_of(const TermSet& ts, const double* p) const {
    PointingModel m;
    for (int i = 0; i < kN; ++i) {
      const auto t = static_cast<PointingTerm>(i);
      if (has_bit(held_, t) && rq_.mount.model.has(t)) m.set(t, rq_.mount.model.get(t));
    }
    for (int j = 0; j < ts.k; ++j) m.set(ts.t[j], p[j]);
    return m;
  }

  Result<MountModel, MountError> create(const TermSet& ts, const double* p) const {
    MountConfig c = rq_.mount;
    c.model = model_of(ts, p);
    return MountModel::create(c, rq_.station_lat_deg);
  }

  // One pass: the weighted sum of squares and, with jac, the normal equations; fails when a
  // model of the pass is invalid.
  Result<Normal, MountError> accumulate(const TermSet& ts, const double* p, bool jac) const {
    const auto created = create(ts, p);
    if (!created) return fail(created.error());
    const MountModel& base = *created;
    MountModel moved[kN];
    double h[kN] = {};
    if (jac) {
      for (int j = 0; j < ts.k; ++j) {
        double q[kN];
        for (int i = 0; i < ts.k; ++i) q[i] = p[i];
        h[j] = fd_step(ts.t[j]);
        // Step away from the bound so that the moved model stays valid.
        if (q[j] + h[j] > (is_scale(ts.t[j]) ? kMaxModelScale : kMaxModelAngleDeg)) h[j] = -h[j];
        q[j] += h[j];
        const auto m = create(ts, q);
        if (!m) return fail(m.error());
        moved[j] = *m;
      }
    }
    Normal nq{};
    for (std::size_t i = 0; i < n_; ++i) {
      const double w = weight(i);
      double r0[2];
      residual(base, s_[i], r0);
      nq.ssr += w * (r0[0] * r0[0] + r0[1] * r0[1]);
      nq.wsum += w;
      if (!jac) continue;
      double jm[2][kN];
      for (int j = 0; j < ts.k; ++j) {
        double rj[2];
        residual(moved[j], s_[i], rj);
        jm[0][j] = (rj[0] - r0[0]) / h[j];
        jm[1][j] = (rj[1] - r0[1]) / h[j];
      }
      for (int a = 0; a < ts.k; ++a) {
        for (int b = 0; b < ts.k; ++b) {
          nq.a[a][b] += w * (jm[0][a] * jm[0][b] + jm[1][a] * jm[1][b]);
        }
        nq.b[a] += w * (jm[0][a] * r0[0] + jm[1][a] * r0[1]);
      }
    }
    return nq;
  }

  Result<double, MountError> sightings_ssr_of(const TermSet& ts, const double* p) const {
    const auto nq = accumulate(ts, p, false);
    if (!nq) return fail(nq.error());
    return nq->ssr;
  }

  const FitRequest& rq_;
  const Sighting* s_;
  std::size_t n_;
  std::uint16_t held_;
  double default_w_ = 1;
  bool all_known_ = false;
};

// x = -(a + lambda diag a)^-1 b, given that matrix's Cholesky on its Jacobi scaling
// (scaled_cholesky.hpp).
calib_detail::Vector solve_factored(const calib_detail::ScaledCholesky& c, const double* b) {
  double r[kN] = {};
  for (int i = 0; i < c.k; ++i) r[i] = -b[i] * c.d[i];
  calib_detail::Vector x = calib_detail::solve_scaled(c, r);
  for (int i = 0; i < c.k; ++i) x.v[i] *= c.d[i];
  return x;
}

using calib_detail::Matrix;
using calib_detail::SpdError;
using calib_detail::Vector;

// The same from the normal equations.
Result<Vector, SpdError> solve(const Normal& nq, int k, double lambda) {
  const auto c = calib_detail::factor_scaled(nq.a, k, lambda);
  if (!c) return fail(c.error());
  return solve_factored(*c, nq.b);
}

// The inverse of the normal matrix (the unscaled covariance), column by column from one
// factorisation.
Result<Matrix, SpdError> inverse(const Normal& nq, int k) {
  const auto c = calib_detail::factor_scaled(nq.a, k, 0.0);
  if (!c) return fail(c.error());
  Matrix inv;
  for (int col = 0; col < k; ++col) {
    double b[kN] = {};
    for (int i = 0; i < k; ++i) b[i] = i == col ? -1.0 : 0.0;
    const Vector x = solve_factored(*c, b);
    for (int i = 0; i < k; ++i) inv.m[i][col] = x.v[i];
  }
  return inv;
}

struct SetFit {
  double p[kN] = {};
  double ssr = 0;
  double wsum = 0;
  Matrix cov;  // (J^T W J)^-1
  double worst_corr = 0;
  int worst_term = 0;
  int iterations = 0;
};

// Why a term set has no fit: kMount, kNotConverged or kDegenerate; when its terms are too
// correlated, the worst term (its index in the set) and that correlation, else 0 and 0.
struct SetFitError {
  FitErrorCode code;
  int worst_term;
  double worst_corr;
};

bool settled(const TermSet& ts, const double* dx) {
  for (int j = 0; j < ts.k; ++j) {
    if (std::fabs(dx[j]) > (is_scale(ts.t[j]) ? kScaleConverged : kAngleConvergedDeg)) return false;
  }
  return true;
}

Result<SetFit, SetFitError> fit_set(const Fitter& f, const TermSet& ts, const double* p0) {
  const auto stop = [](FitErrorCode c) { return fail(SetFitError{c, 0, 0.0}); };
  SetFit r;
  for (int j = 0; j < ts.k; ++j) r.p[j] = p0[j];
  double lambda = 0;
  bool done = false;
  for (int it = 0; it < kMaxIterations && !done; ++it) {
    const auto normal = f.accumulate(ts, r.p, true);
    if (!normal) return stop(FitErrorCode::kMount);
    const Normal& nq = *normal;
    r.iterations = it + 1;
    for (;;) {
      const auto step = solve(nq, ts.k, lambda);
      if (!step) return stop(FitErrorCode::kDegenerate);
      const double* dx = step->v;
      double q[kN];
      for (int j = 0; j < ts.k; ++j) q[j] = r.p[j] + dx[j];
      const auto ssr = f.sightings_ssr_of(ts, q);
      if (ssr && *ssr <= nq.ssr * (1.0 + 1e-12)) {
        for (int j = 0; j < ts.k; ++j) r.p[j] = q[j];
        lambda *= 0.1;
        if (lambda < 1e-9) lambda = 0;
        done = settled(ts, dx);
        break;
      }
      lambda = lambda > 0 ? lambda * 10.0 : 1e-3;
      if (lambda > 1e8) {  // no step lowers the residual: at its minimum to rounding
        done = true;
        break;
      }
    }
  }
  if (!done) return stop(FitErrorCode::kNotConverged);
  const auto nq = f.accumulate(ts, r.p, true);
  if (!nq) return stop(FitErrorCode::kMount);
  r.ssr = nq->ssr;
  r.wsum = nq->wsum;
  if (ts.k > 0) {
    const auto inv = inverse(*nq, ts.k);
    if (!inv) return stop(FitErrorCode::kDegenerate);
    r.cov = *inv;
  }
  for (int i = 0; i < ts.k; ++i) {
    for (int j = 0; j < i; ++j) {
      const double c = r.cov.m[i][j] / std::sqrt(r.cov.m[i][i] * r.cov.m[j][j]);
      if (std::fabs(c) > r.worst_corr) {
        r.worst_corr = std::fabs(c);
        r.worst_term = i;
      }
    }
  }
  if (r.worst_corr > kMaxCorrelation)
    return fail(SetFitError{FitErrorCode::kDegenerate, r.worst_term, r.worst_corr});
  return r;
}

// The starting value of a term: the request's model where it has the term, else 0.
Vector start_values(const FitRequest& rq, const TermSet& ts, const SetFit* prev) {
  Vector p;
  for (int j = 0; j < ts.k; ++j) {
    p.v[j] = rq.mount.model.get(ts.t[j]);
    if (prev != nullptr && j < ts.k - 1) p.v[j] = prev->p[j];
  }
  return p;
}

std::size_t distinct_targets(const Sighting* s, std::size_t n) {
  // Greedy: a sighting is new when it is kDistinctDeg from every earlier new one (three are
  // enough for the check, so the scan stops there).
  std::size_t idx[3] = {};
  std::size_t count = 0;
  for (std::size_t i = 0; i < n && count < 3; ++i) {
    bool fresh = true;
    for (std::size_t c = 0; c < count; ++c) {
      const double sep = angle_between_rad(s[i].target_enu, s[idx[c]].target_enu) * kRadToDeg;
      if (sep < kDistinctDeg) fresh = false;
    }
    if (fresh) idx[count++] = i;
  }
  return count;
}

Result<void, FitError> check_input(const FitRequest& rq, const Sighting* s, std::size_t n) {
  if (!(rq.alpha > 0 && rq.alpha < 1))
    return fail(FitError{FitErrorCode::kBadRequest, 0, rq.alpha});
  if (s == nullptr && n > 0) return fail(FitError{FitErrorCode::kBadRequest, 0, 0});
  for (std::size_t i = 0; i < n; ++i) {
    const Sighting& x = s[i];
    const double vals[6] = {x.target_enu.x, x.target_enu.y, x.target_enu.z,
                            x.axis_deg[0],  x.axis_deg[1],  x.sigma_deg};
    for (double v : vals) {
      if (!std::isfinite(v)) return fail(FitError{FitErrorCode::kBadSighting, i, v});
    }
    if (!(norm(x.target_enu) > 0)) return fail(FitError{FitErrorCode::kBadSighting, i, 0});
  }
  MountConfig c = rq.mount;
  if (!MountModel::create(c, rq.station_lat_deg)) {
    return fail(FitError{FitErrorCode::kMount, 0, rq.station_lat_deg});
  }
  return {};
}

// A trial set: the request's starting values, or (prev) the current fit's for the terms it
// extends.
Result<SetFit, SetFitError> try_set(const FitRequest& rq, const Fitter& f, const TermSet& trial,
                                    const SetFit* prev) {
  const Vector p0 = start_values(rq, trial, prev);
  return fit_set(f, trial, p0.v);
}

// A term set and its fit.
struct FittedSet {
  TermSet ts;
  SetFit fit;
};

// `cur` with the empirical terms added, one at a time, while significant (fit.hpp): the F-test
// of the step's best candidate at alpha divided among the step's m candidates.
FittedSet add_empirical_terms(const FitRequest& rq, const Fitter& f, std::uint16_t free_terms,
                              int n_obs, int max_terms, FittedSet cur) {
  for (;;) {
    if (cur.ts.k + 1 > max_terms) break;
    int m = 0;
    double best_f = 0;
    TermSet best_set;
    SetFit best_fit;
    for (PointingTerm t : kEmpiricalOrder) {
      bool in = false;
      for (int j = 0; j < cur.ts.k; ++j) in = in || cur.ts.t[j] == t;
      if (in || !has_bit(free_terms, t)) continue;
      ++m;
      const TermSet trial = cur.ts.with(t);
      const auto trial_fit = try_set(rq, f, trial, &cur.fit);
      if (!trial_fit) continue;
      const SetFit& tf = *trial_fit;
      const int nu = n_obs - trial.k;
      if (nu <= 0 || !(tf.ssr > 0)) continue;
      const double fstat = (cur.fit.ssr - tf.ssr) / (tf.ssr / static_cast<double>(nu));
      if (fstat > best_f) {
        best_f = fstat;
        best_set = trial;
        best_fit = tf;
      }
    }
    if (m == 0 || best_set.k == 0) break;
    if (!(f_test_p_value(best_f, n_obs - best_set.k) < rq.alpha / static_cast<double>(m))) break;
    cur.ts = best_set;
    cur.fit = best_fit;
  }
  return cur;
}

}  // namespace

const char* to_string(FitErrorCode c) {
  switch (c) {
    case FitErrorCode::kBadRequest: return "bad fit request (alpha outside 0..1 or no term to fit)";
    case FitErrorCode::kBadSighting: return "a sighting is not finite or has no direction";
    case FitErrorCode::kTooFewSightings: return "too few sightings for the terms";
    case FitErrorCode::kDegenerate: return "the sightings cannot tell the terms apart";
    case FitErrorCode::kMount: return "the mount or the fitted model is invalid";
    case FitErrorCode::kNotConverged: return "the fit did not converge";
  }
  return "unknown fit error";
}

double f_test_p_value(double f, int nu) {
  if (!(f > 0) || nu < 1) return 1.0;
  // F(1, nu) = t(nu)^2: P(F > f) = 1 - A(sqrt f | nu), A the two-sided Student t integral in
  // its finite series for integer nu (Abramowitz & Stegun 26.7.3 odd, 26.7.4 even).
  const double th = std::atan(std::sqrt(f) / std::sqrt(static_cast<double>(nu)));
  const double c = std::cos(th);
  const double s = std::sin(th);
  double a = 0;
  if (nu % 2 == 1) {
    double sum = 0;
    if (nu > 1) {
      double term = c;
      sum = c;
      for (int j = 3; j <= nu - 2; j += 2) {
        term *= c * c * static_cast<double>(j - 1) / static_cast<double>(j);
        sum += term;
      }
    }
    a = 2.0 / kPi * (th + s * sum);
  } else {
    double term = 1;
    double sum = 1;
    for (int j = 2; j <= nu - 2; j += 2) {
      term *= c * c * static_cast<double>(j - 1) / static_cast<double>(j);
      sum += term;
    }
    a = s * sum;
  }
  const double p = 1.0 - a;
  return p < 0 ? 0.0 : (p > 1 ? 1.0 : p);
}

Result<FitResult, FitError> fit_pointing_model(const FitRequest& rq, const Sighting* sightings,
                                               std::size_t n, SightingResidual* residuals) {
  const auto ok = check_input(rq, sightings, n);
  if (!ok) return fail(ok.error());
  std::uint16_t held = rq.held;
  if (rq.mode == FitMode::kSync)
    held = static_cast<std::uint16_t>(held | (kAllTerms & ~kIndexTerms));
  const std::uint16_t free_terms = static_cast<std::uint16_t>(rq.candidates & ~held);
  const Fitter f(rq, sightings, n, held);
  const int n_obs = static_cast<int>(2 * n);
  const int max_terms = rq.mode == FitMode::kSync ? n_obs : n_obs / 3;  // 1.5 sightings a term

  TermSet ts;
  SetFit fit;

  if (rq.mode == FitMode::kSync || rq.mode == FitMode::kAllCandidates) {
    for (int i = 0; i < kN; ++i) {
      const auto t = static_cast<PointingTerm>(i);
      if (has_bit(free_terms, t) && (rq.mode != FitMode::kSync || has_bit(kIndexTerms, t))) {
        ts.add(t);
      }
    }
    if (ts.k == 0) return fail(FitError{FitErrorCode::kBadRequest, 0, 0});
    if (n == 0 || ts.k > max_terms) {
      return fail(FitError{FitErrorCode::kTooFewSightings, 0, static_cast<double>(n)});
    }
    if ((free_terms & ~kIndexTerms) != 0 && rq.mode != FitMode::kSync &&
        distinct_targets(sightings, n) < 3) {
      return fail(FitError{FitErrorCode::kDegenerate, 0, 0});
    }
    const auto all = try_set(rq, f, ts, nullptr);
    if (!all) {
      const SetFitError& e = all.error();
      return fail(FitError{e.code, static_cast<std::size_t>(ts.t[e.worst_term]), e.worst_corr});
    }
    fit = *all;
  } else {
    if (n < 3) return fail(FitError{FitErrorCode::kTooFewSightings, 0, static_cast<double>(n)});
    if (distinct_targets(sightings, n) < 3) return fail(FitError{FitErrorCode::kDegenerate, 0, 0});
    // The basic terms, in order, while the data can determine them.
    for (PointingTerm t : kBasicOrder) {
      if (!has_bit(free_terms, t) || ts.k + 1 > max_terms) continue;
      const TermSet trial = ts.with(t);
      const auto tf = try_set(rq, f, trial, ts.k > 0 ? &fit : nullptr);
      if (!tf) {
        const FitErrorCode c = tf.error().code;
        if (c != FitErrorCode::kDegenerate)
          return fail(FitError{c, static_cast<std::size_t>(t), 0});
        continue;  // degenerate with the terms before it
      }
      ts = trial;
      fit = *tf;
    }
    if (ts.k == 0) return fail(FitError{FitErrorCode::kDegenerate, 0, 0});
    const FittedSet grown = add_empirical_terms(rq, f, free_terms, n_obs, max_terms, {ts, fit});
    ts = grown.ts;
    fit = grown.fit;
  }

  FitResult out;
  out.model = f.model_of(ts, fit.p);
  out.sightings = n;
  out.terms = ts.k;
  out.dof = n_obs - ts.k;
  out.iterations = fit.iterations;
  // The variance factor: 1 when every sighting states its sigma (the weights are then
  // 1 / sigma^2 and the covariance is (J^T W J)^-1 as it stands), else the residuals' own
  // scatter per degree of freedom (0 without one).
  const double s2 = f.all_sigmas_known() ? 1.0
                    : out.dof > 0        ? fit.ssr / static_cast<double>(out.dof)
                                         : 0.0;
  for (int i = 0; i < ts.k; ++i) {
    const int ti = static_cast<int>(ts.t[i]);
    out.fitted = static_cast<std::uint16_t>(out.fitted | term_bit(ts.t[i]));
    out.value[ti] = fit.p[i];
    out.std_error[ti] = std::sqrt(fit.cov.m[i][i] * s2);
    for (int j = 0; j < ts.k; ++j) {
      out.correlation[ti][static_cast<int>(ts.t[j])] = fit.cov.m[i][j] /
                                                       std::sqrt(fit.cov.m[i][i] * fit.cov.m[j][j]);
    }
  }
  const double rms_deg = fit.wsum > 0 ? std::sqrt(fit.ssr / fit.wsum) : 0.0;
  out.rms_arcsec = rms_deg * 3600.0;
  out.psd_arcsec = out.dof > 0 ? out.rms_arcsec * std::sqrt(static_cast<double>(n_obs) /
                                                            static_cast<double>(out.dof))
                               : 0.0;
  if (residuals != nullptr) {
    const auto m = f.create(ts, fit.p);
    if (!m) return fail(FitError{FitErrorCode::kMount, 0, 0});
    for (std::size_t i = 0; i < n; ++i) {
      double r[2];
      residual(*m, sightings[i], r);
      residuals[i] = SightingResidual{r[0] * 3600.0, r[1] * 3600.0};
    }
  }
  return out;
}

}  // namespace lazo
