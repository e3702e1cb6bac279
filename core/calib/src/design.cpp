// The design of a calibration (design.hpp): forward-difference partials of the sky residual, as
// the fit takes them (fit.cpp), the information matrix of the sightings with a prior, and the
// prediction covariance over a grid after one more sighting (a rank-2 update).
#include "lazo/calib/design.hpp"

#include <cmath>

#include "scaled_cholesky.hpp"

namespace lazo {
namespace {

constexpr int kN = kPointingTermCount;
// The fit's finite-difference steps (fit.cpp): the terms act to first order far beyond them.
constexpr double kAngleStepDeg = 1e-3;
constexpr double kScaleStep = 1e-5;

bool is_scale(PointingTerm t) { return t == PointingTerm::kScale0 || t == PointingTerm::kScale1; }

bool finite(Vec3 v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

// The inverse of the symmetric positive-definite k x k matrix a (scaled_cholesky.hpp), column
// by column; kNotPositiveDefinite when it is not positive definite to rounding.
Result<calib_detail::Matrix, calib_detail::SpdError> invert_spd(const double a[kN][kN], int k) {
  const auto c = calib_detail::factor_scaled(a, k, 0.0);
  if (!c) return fail(c.error());
  calib_detail::Matrix out;
  for (int col = 0; col < k; ++col) {
    double e[kN] = {};
    e[col] = 1.0;
    const calib_detail::Vector x = calib_detail::solve_scaled(*c, e);
    for (int i = 0; i < k; ++i) out.m[i][col] = x.v[i] * c->d[i] * c->d[col];
  }
  return out;
}

}  // namespace

Result<PointingDesign, DesignErrorCode> PointingDesign::create(const DesignRequest& rq) {
  const bool positive = rq.sigma_deg > 0 && rq.prior_deg > 0 && rq.prior_scale > 0 &&
                        std::isfinite(rq.sigma_deg) && std::isfinite(rq.prior_deg) &&
                        std::isfinite(rq.prior_scale);
  if (!positive || (rq.terms & kAllTerms) == 0) return fail(DesignErrorCode::kBadRequest);
  PointingDesign d;
  d.sigma_deg_ = rq.sigma_deg;
  const auto base = MountModel::create(rq.mount, rq.station_lat_deg);
  if (!base) return fail(DesignErrorCode::kMount);
  d.base_ = *base;
  for (int i = 0; i < kN; ++i) {
    const auto t = static_cast<PointingTerm>(i);
    if ((rq.terms & term_bit(t)) == 0) continue;
    MountConfig c = rq.mount;
    const double v = c.model.get(t);
    double h = is_scale(t) ? kScaleStep : kAngleStepDeg;
    // Step away from the bound so that the moved model stays valid.
    if (v + h > (is_scale(t) ? kMaxModelScale : kMaxModelAngleDeg)) h = -h;
    c.model.set(t, v + h);
    const auto moved = MountModel::create(c, rq.station_lat_deg);
    if (!moved) return fail(DesignErrorCode::kMount);
    // The step as the model stores it (float): the partial divides by what was applied.
    const int j = d.k_++;
    d.term_[j] = t;
    d.moved_[j] = *moved;
    d.step_[j] = c.model.get(t) - v;
    const double prior = is_scale(t) ? rq.prior_scale : rq.prior_deg;
    d.prior_info_[j] = 1.0 / (prior * prior);
  }
  if (!d.update_covariance()) return fail(DesignErrorCode::kBadRequest);
  return d;
}

const char* to_string(DesignErrorCode c) {
  switch (c) {
    case DesignErrorCode::kBadRequest: return "bad design request";
    case DesignErrorCode::kMount: return "the mount (or a term's step of it) is not valid";
  }
  return "unknown design error";
}

const char* to_string(SightingError e) {
  switch (e) {
    case SightingError::kNotFinite: return "direction not finite";
    case SightingError::kZero: return "direction of zero length";
    case SightingError::kNoAxisAngles: return "no finite axis angles for the direction";
    case SightingError::kNotPositiveDefinite: return "information not positive definite";
  }
  return "unknown sighting error";
}

Result<PointingDesign::Row, SightingError> PointingDesign::partials(Vec3 target_enu) const {
  if (!finite(target_enu)) return fail(SightingError::kNotFinite);
  if (!(norm(target_enu) > 0)) return fail(SightingError::kZero);
  const Vec3 t = (1.0 / norm(target_enu)) * target_enu;
  const AxisAngles a = base_.inverse(t, 0);
  if (!std::isfinite(a.deg[0]) || !std::isfinite(a.deg[1]))
    return fail(SightingError::kNoAxisAngles);
  const auto [az, el] = sky_axes(t);
  const Vec3 f0 = base_.forward(a.deg[0], a.deg[1]);
  Row out{};
  for (int i = 0; i < k_; ++i) {
    // The residual is target minus model: a term that moves the beam by +x moves it by -x.
    const Vec3 df = f0 - moved_[i].forward(a.deg[0], a.deg[1]);
    out.j[0][i] = dot(df, az) * kRadToDeg / step_[i];
    out.j[1][i] = dot(df, el) * kRadToDeg / step_[i];
  }
  return out;
}

Result<void, SightingError> PointingDesign::update_covariance() {
  double m[kN][kN] = {};
  for (int a = 0; a < k_; ++a) {
    for (int b = 0; b < k_; ++b) m[a][b] = info_[a][b] + (a == b ? prior_info_[a] : 0.0);
  }
  const auto inv = invert_spd(m, k_);
  if (!inv) return fail(SightingError::kNotPositiveDefinite);
  // Only the first k_ rows and columns are written, as the covariance had them.
  for (int a = 0; a < k_; ++a) {
    for (int b = 0; b < k_; ++b) covariance_[a][b] = inv->m[a][b];
  }
  return {};
}

Result<void, SightingError> PointingDesign::add(Vec3 target_enu) {
  const auto row = partials(target_enu);
  if (!row) return fail(row.error());
  const Row& r = *row;
  const double w = 1.0 / (sigma_deg_ * sigma_deg_);
  for (int a = 0; a < k_; ++a) {
    for (int b = 0; b < k_; ++b) info_[a][b] += w * (r.j[0][a] * r.j[0][b] + r.j[1][a] * r.j[1][b]);
  }
  ++n_;
  if (auto u = update_covariance(); !u) return fail(u.error());
  return {};
}

namespace {
// tr(J C J^T) of a row.
double trace_of(const double j[2][kN], const double c[kN][kN], int k) {
  double sum = 0;
  for (int r = 0; r < 2; ++r) {
    for (int a = 0; a < k; ++a) {
      double ca = 0;
      for (int b = 0; b < k; ++b) ca += c[a][b] * j[r][b];
      sum += j[r][a] * ca;
    }
  }
  return sum;
}
}  // namespace

double PointingDesign::prediction_sd_deg(const Row& row) const {
  const double tr = trace_of(row.j, covariance_, k_);
  return tr > 0 ? std::sqrt(tr) : 0.0;
}

double PointingDesign::max_prediction_sd_deg(const Row* rows, std::size_t n,
                                             const Row* with) const {
  double c[kN][kN];
  for (int a = 0; a < k_; ++a) {
    for (int b = 0; b < k_; ++b) c[a][b] = covariance_[a][b];
  }
  if (with != nullptr) {
    // C' = C - C J^T (sigma^2 I + J C J^T)^-1 J C, J the 2 x k row of the added sighting.
    double cj[kN][2];  // C J^T
    for (int a = 0; a < k_; ++a) {
      for (int r = 0; r < 2; ++r) {
        double sum = 0;
        for (int b = 0; b < k_; ++b) sum += covariance_[a][b] * with->j[r][b];
        cj[a][r] = sum;
      }
    }
    double s[2][2];
    for (int r = 0; r < 2; ++r) {
      for (int q = 0; q < 2; ++q) {
        double sum = r == q ? sigma_deg_ * sigma_deg_ : 0.0;
        for (int a = 0; a < k_; ++a) sum += with->j[r][a] * cj[a][q];
        s[r][q] = sum;
      }
    }
    const double det = s[0][0] * s[1][1] - s[0][1] * s[1][0];
    if (!(det > 0)) return INFINITY;
    const double si[2][2] = {{s[1][1] / det, -s[0][1] / det}, {-s[1][0] / det, s[0][0] / det}};
    for (int a = 0; a < k_; ++a) {
      for (int b = 0; b < k_; ++b) {
        double sum = 0;
        for (int r = 0; r < 2; ++r) {
          for (int q = 0; q < 2; ++q) sum += cj[a][r] * si[r][q] * cj[b][q];
        }
        c[a][b] -= sum;
      }
    }
  }
  double worst = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double tr = trace_of(rows[i].j, c, k_);
    if (tr > worst) worst = tr;
  }
  return std::sqrt(worst);
}

double PointingDesign::max_correlation() const {
  const auto inv = invert_spd(info_, k_);
  if (!inv) return 1.0;
  const auto& c = inv->m;
  double worst = 0;
  for (int a = 0; a < k_; ++a) {
    for (int b = 0; b < a; ++b) {
      const double r = std::fabs(c[a][b]) / std::sqrt(c[a][a] * c[b][b]);
      if (r > worst) worst = r;
    }
  }
  return worst > 1.0 ? 1.0 : worst;
}

double PointingDesign::std_error(PointingTerm t) const {
  for (int a = 0; a < k_; ++a) {
    if (term_[a] != t) continue;
    const auto inv = invert_spd(info_, k_);
    if (!inv) return INFINITY;
    return std::sqrt(inv->m[a][a]);
  }
  return 0.0;
}

}  // namespace lazo
