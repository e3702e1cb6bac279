// The calibration's one linear solver (fit.cpp's normal equations, design.cpp's information
// matrix): Cholesky of a symmetric positive-definite k x k matrix on its Jacobi scaling,
// S = D a D + lambda I with D = diag(1 / sqrt(a_ii)), so that terms of degrees and of
// dimensionless scales (six orders of magnitude apart) meet the same pivot threshold.
#pragma once

#include <cmath>
#include <cstdint>

#include "lazo/base/result.hpp"
#include "lazo/mount/pointing.hpp"

namespace lazo::calib_detail {

inline constexpr int kMaxOrder = kPointingTermCount;
// A pivot of the scaled matrix (1 on its diagonal before the elimination) at or below this is
// rounding, not information: the terms are degenerate.
inline constexpr double kMinScaledPivot = 1e-13;

enum class SpdError : std::uint8_t { kNotPositiveDefinite };
inline const char* to_string(SpdError e) {
  switch (e) {
    case SpdError::kNotPositiveDefinite: return "the matrix is not positive definite";
  }
  return "unknown matrix error";
}

// What the solver hands back by value: a vector and a square matrix of the first k terms
// (the rest zero).
struct Vector {
  double v[kMaxOrder] = {};
};
struct Matrix {
  double m[kMaxOrder][kMaxOrder] = {};
};

struct ScaledCholesky {
  int k = 0;
  double d[kMaxOrder] = {};             // the scaling D
  double l[kMaxOrder][kMaxOrder] = {};  // S = L L^T, lower triangle
};

// S of a (the first k rows and columns) and lambda, factored; kNotPositiveDefinite when a
// diagonal is not positive or a pivot falls to rounding.
inline Result<ScaledCholesky, SpdError> factor_scaled(const double a[kMaxOrder][kMaxOrder], int k,
                                                      double lambda) {
  ScaledCholesky c;
  c.k = k;
  for (int i = 0; i < k; ++i) {
    if (!(a[i][i] > 0)) return fail(SpdError::kNotPositiveDefinite);
    c.d[i] = 1.0 / std::sqrt(a[i][i]);
  }
  for (int i = 0; i < k; ++i) {
    for (int j = 0; j <= i; ++j) {
      double s = a[i][j] * c.d[i] * c.d[j] + (i == j ? lambda : 0.0);
      for (int m = 0; m < j; ++m) s -= c.l[i][m] * c.l[j][m];
      if (i == j) {
        if (!(s > kMinScaledPivot)) return fail(SpdError::kNotPositiveDefinite);
        c.l[i][i] = std::sqrt(s);
      } else {
        c.l[i][j] = s / c.l[j][j];
      }
    }
  }
  return c;
}

// x = S^-1 r (forward substitution through L, then back through L^T); r is in S's scaled
// coordinates.
inline Vector solve_scaled(const ScaledCholesky& c, const double* r) {
  double y[kMaxOrder];
  for (int i = 0; i < c.k; ++i) {
    double s = r[i];
    for (int m = 0; m < i; ++m) s -= c.l[i][m] * y[m];
    y[i] = s / c.l[i][i];
  }
  Vector x;
  for (int i = c.k - 1; i >= 0; --i) {
    double s = y[i];
    for (int m = i + 1; m < c.k; ++m) s -= c.l[m][i] * x.v[m];
    x.v[i] = s / c.l[i][i];
  }
  return x;
}

}  // namespace lazo::calib_detail
