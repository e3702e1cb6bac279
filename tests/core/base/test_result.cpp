// Result<T, E> / Result<void, E> and the one text convention of the core's errors: every error
// code enum has a to_string() with its own phrase for every value.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <initializer_list>
#include <set>
#include <string>
#include <type_traits>

#include "lazo/base/result.hpp"
#include "lazo/elements/tle.hpp"
#include "lazo/executor/budget.hpp"
#include "lazo/executor/executor.hpp"
#include "lazo/link/link.hpp"
#include "lazo/link/nmea.hpp"
#include "lazo/mount/mount.hpp"
#include "lazo/onboard/onboard.hpp"
#include "lazo/passes/passes.hpp"
#include "lazo/plan/planner.hpp"
#include "lazo/sgp4/sgp4.hpp"
#include "lazo/sky/frames.hpp"
#include "lazo/sky/refraction.hpp"
#include "lazo/time/instant.hpp"
#include "lazo/wire/element_record.hpp"
#include "lazo/wire/labosat.hpp"
#include "lazo/wire/plan_format.hpp"

namespace {

using namespace lazo;

struct Err {
  int code;
  int where;
};

Result<void, Err> check(int v) {
  if (v < 0) return fail(Err{1, v});
  return {};
}

Result<int, Err> twice_checked(int v) {
  if (auto ok = check(v); !ok) return fail(ok.error());
  return 2 * v;
}

static_assert(std::is_trivially_copyable_v<Result<void, Err>>);
static_assert(std::is_trivially_copyable_v<Result<int, Err>>);
static_assert(sizeof(Result<void, Err>) <= sizeof(Err) + alignof(Err));

TEST(Result, VoidCarriesSuccessOrTheError) {
  const auto ok = check(3);
  EXPECT_TRUE(ok.has_value());
  EXPECT_TRUE(static_cast<bool>(ok));
  const auto bad = check(-7);
  ASSERT_FALSE(bad.has_value());
  EXPECT_EQ(bad.error().code, 1);
  EXPECT_EQ(bad.error().where, -7);
  static_assert([] {
    const Result<void, Err> c{};
    return c.has_value();
  }());
}

TEST(Result, ErrorsPropagateThroughValueResults) {
  const auto v = twice_checked(21);
  ASSERT_TRUE(v);
  EXPECT_EQ(*v, 42);
  const auto e = twice_checked(-2);
  ASSERT_FALSE(e);
  EXPECT_EQ(e.error().where, -2);
}

// Every value of E (0..last, or the listed ones) has a non-empty phrase of its own, not the
// fallback text of a value outside the enum.
template <class E, class F>
void expect_every_code_named(std::initializer_list<unsigned> values, F name,
                             const char* enum_name) {
  const std::string fallback = name(static_cast<E>(255));
  std::set<std::string> seen;
  for (unsigned i : values) {
    const char* t = name(static_cast<E>(i));
    ASSERT_NE(t, nullptr) << enum_name << " " << i;
    EXPECT_GT(std::strlen(t), 0u) << enum_name << " " << i;
    EXPECT_NE(fallback, t) << enum_name << " " << i << " has no text of its own";
    EXPECT_TRUE(seen.insert(t).second) << enum_name << " " << i << " repeats \"" << t << "\"";
  }
}

template <class E, class F>
void expect_every_code_named(E last, F name, const char* enum_name) {
  for (unsigned i = 0; i <= static_cast<unsigned>(last); ++i) {
    expect_every_code_named<E>({i}, name, enum_name);
  }
  // and no two share a phrase
  std::set<std::string> seen;
  for (unsigned i = 0; i <= static_cast<unsigned>(last); ++i) {
    EXPECT_TRUE(seen.insert(name(static_cast<E>(i))).second)
        << enum_name << " " << i << " repeats a phrase";
  }
}

#define LAZO_EXPECT_NAMED(E, last) \
  expect_every_code_named(         \
      E::last, [](E c) { return to_string(c); }, #E)

TEST(ErrorText, EveryErrorCodeHasItsOwnPhrase) {
  LAZO_EXPECT_NAMED(TimeError, kOverflow);
  LAZO_EXPECT_NAMED(TleErrorCode, kBadCharacter);
  LAZO_EXPECT_NAMED(sgp4::InitErrorCode, kEphemerisType);
  // sgp4::Status keeps the reference's numbers (5, 7-9 unused)
  expect_every_code_named<sgp4::Status>(
      {0, 1, 2, 3, 4, 6, 10, 11, 12}, [](sgp4::Status c) { return to_string(c); }, "sgp4::Status");
  LAZO_EXPECT_NAMED(StationError, kPolarMotionRange);
  LAZO_EXPECT_NAMED(PointAheadError, kNoConvergence);
  LAZO_EXPECT_NAMED(RefractionError, kTemperatureRange);
  LAZO_EXPECT_NAMED(search::SearchError, kNoConvergence);
  LAZO_EXPECT_NAMED(PassErrorCode, kNoSatellites);
  LAZO_EXPECT_NAMED(AxisErrorCode, kMicrostepRange);
  LAZO_EXPECT_NAMED(MountErrorCode, kLatitude);
  LAZO_EXPECT_NAMED(PlanErrorCode, kTooManyDeviations);
  LAZO_EXPECT_NAMED(PlanFormatErrorCode, kNonCanonical);
  LAZO_EXPECT_NAMED(LabosatErrorCode, kStartRange);
  LAZO_EXPECT_NAMED(RecordErrorCode, kInvalidField);
  LAZO_EXPECT_NAMED(OnboardErrorCode, kEncode);
  LAZO_EXPECT_NAMED(LinkStatus, kPlanFailed);
  LAZO_EXPECT_NAMED(nmea::NmeaErrorCode, kLeapSecond);
  LAZO_EXPECT_NAMED(ExecutorErrorCode, kStartOutsideLimits);
  LAZO_EXPECT_NAMED(budget::BudgetError, kMarginRange);
}

}  // namespace
