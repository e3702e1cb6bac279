// Range checks for validating settings and wire fields, one definition for every module.
// Every comparison with NaN is false, so `within` and `positive` also reject NaN, and +-inf
// when the bounds are finite: a check needs no separate finiteness test.
// Out of line on purpose: on a soft-float Cortex-M3 each double comparison is a library call
// with two literal-pool constants, so one shared body instead of one per check saves flash.
#pragma once

#include <cfloat>
#include <cmath>

namespace lazo {

inline bool finite(double x) { return std::isfinite(x); }

// The largest double below 1: within(x, 0.0, kBelowOne) is 0 <= x < 1.
inline constexpr double kBelowOne = 0x1.fffffffffffffp-1;

// lo <= x <= hi.
[[gnu::noinline]] inline bool within(double x, double lo, double hi) { return x >= lo && x <= hi; }

// 0 < x < inf.
[[gnu::noinline]] inline bool positive(double x) { return x > 0.0 && x <= DBL_MAX; }

}  // namespace lazo
