// The shared range checks (lazo/base/range.hpp): closed bounds, and NaN and infinities
// rejected without a separate finiteness test.
#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <limits>

#include "lazo/base/range.hpp"

namespace lazo {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(Range, WithinIsClosedAndRejectsNanAndInfinities) {
  EXPECT_TRUE(within(-90.0, -90.0, 90.0));
  EXPECT_TRUE(within(90.0, -90.0, 90.0));
  EXPECT_TRUE(within(0.0, -90.0, 90.0));
  EXPECT_FALSE(within(std::nextafter(90.0, 100.0), -90.0, 90.0));
  EXPECT_FALSE(within(std::nextafter(-90.0, -100.0), -90.0, 90.0));
  EXPECT_FALSE(within(kNan, -90.0, 90.0));
  EXPECT_FALSE(within(kInf, -DBL_MAX, DBL_MAX));
  EXPECT_FALSE(within(-kInf, -DBL_MAX, DBL_MAX));
  EXPECT_TRUE(within(DBL_MAX, -DBL_MAX, DBL_MAX));  // every finite value: finite()
  EXPECT_FALSE(within(kNan, -DBL_MAX, DBL_MAX));
}

TEST(Range, BelowOneMakesTheUpperBoundOpen) {
  EXPECT_LT(kBelowOne, 1.0);
  EXPECT_EQ(std::nextafter(kBelowOne, 2.0), 1.0);  // nothing between it and 1
  EXPECT_TRUE(within(0.0, 0.0, kBelowOne));
  EXPECT_TRUE(within(0.999999999, 0.0, kBelowOne));
  EXPECT_FALSE(within(1.0, 0.0, kBelowOne));
  EXPECT_FALSE(within(-1.0, -kBelowOne, kBelowOne));
}

TEST(Range, PositiveIsOpenAtZeroAndFiniteAbove) {
  EXPECT_TRUE(positive(DBL_MIN));
  EXPECT_TRUE(positive(DBL_MAX));
  EXPECT_FALSE(positive(0.0));
  EXPECT_FALSE(positive(-0.0));
  EXPECT_FALSE(positive(-1.0));
  EXPECT_FALSE(positive(kInf));
  EXPECT_FALSE(positive(kNan));
  EXPECT_TRUE(finite(-DBL_MAX));
  EXPECT_FALSE(finite(kNan));
  EXPECT_FALSE(finite(-kInf));
}

}  // namespace
}  // namespace lazo
