// Result<T, E> / Result<void, E> and the one text convention of the core's errors: every error
// code enum has a to_string() with its own phrase for every value, every error struct with
// context a describe() that starts with that phrase and adds the context.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <initializer_list>
#include <set>
#include <string>
#include <type_traits>

#include "lazo/base/result.hpp"
#include "lazo/base/text.hpp"
#include "lazo/calib/design.hpp"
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
  LAZO_EXPECT_NAMED(DecimalError, kExponentRange);
  LAZO_EXPECT_NAMED(TermNameError, kUnknown);
  LAZO_EXPECT_NAMED(GridError, kOffGrid);
  LAZO_EXPECT_NAMED(ShiftError, kNoneFits);
  LAZO_EXPECT_NAMED(detail::ProfileError, kDistance);
  LAZO_EXPECT_NAMED(DesignErrorCode, kMount);
  LAZO_EXPECT_NAMED(SightingError, kNotPositiveDefinite);
  LAZO_EXPECT_NAMED(TleErrorCode, kBadCharacter);
  LAZO_EXPECT_NAMED(Alpha5Error, kOutOfRange);
  LAZO_EXPECT_NAMED(sgp4::InitErrorCode, kEphemerisType);
  // sgp4::Status keeps the reference's numbers (5, 7-9 unused)
  expect_every_code_named<sgp4::Status>(
      {0, 1, 2, 3, 4, 6, 10, 11, 12}, [](sgp4::Status c) { return to_string(c); }, "sgp4::Status");
  LAZO_EXPECT_NAMED(StationError, kPolarMotionRange);
  LAZO_EXPECT_NAMED(PointAheadError, kNoConvergence);
  LAZO_EXPECT_NAMED(RefractionError, kTemperatureRange);
  LAZO_EXPECT_NAMED(search::SearchError, kNoConvergence);
  LAZO_EXPECT_NAMED(search::EvaluationError, kNonFinite);
  LAZO_EXPECT_NAMED(PassErrorCode, kNoSatellites);
  LAZO_EXPECT_NAMED(AxisErrorCode, kMicrostepRange);
  LAZO_EXPECT_NAMED(MountErrorCode, kLatitude);
  LAZO_EXPECT_NAMED(PlanErrorCode, kTooManyDeviations);
  LAZO_EXPECT_NAMED(TrackGap, kUnavailable);
  LAZO_EXPECT_NAMED(PlanFormatErrorCode, kNonCanonical);
  LAZO_EXPECT_NAMED(LabosatErrorCode, kStartRange);
  LAZO_EXPECT_NAMED(RecordErrorCode, kInvalidField);
  LAZO_EXPECT_NAMED(OnboardErrorCode, kEncode);
  LAZO_EXPECT_NAMED(LinkStatus, kOutsideLimits);
  LAZO_EXPECT_NAMED(LinkSendError, kTooLong);
  LAZO_EXPECT_NAMED(nmea::NmeaErrorCode, kLeapSecond);
  LAZO_EXPECT_NAMED(ExecutorErrorCode, kStartOutsideLimits);
  LAZO_EXPECT_NAMED(NoStep, kDone);
  LAZO_EXPECT_NAMED(NoKeyframe, kError);
  LAZO_EXPECT_NAMED(budget::BudgetError, kMarginRange);
}

template <class E>
std::string described(const E& e) {
  char buf[160];
  const std::size_t n = describe(e, buf, sizeof buf);
  EXPECT_EQ(n, std::strlen(buf));
  return std::string(buf, n);
}

// 2024-03-01T12:00:00.250Z
constexpr Instant kAt{1709294400LL * kMicrosPerSecond + 250'000};

TEST(ErrorText, DescribeTimeParseErrorNamesTheColumn) {
  EXPECT_EQ(described(TimeParseError{TimeError::kFieldRange, 6}), "field out of range at column 6");
  const auto r = parse_iso8601("2024-13-01T00:00Z", 17);
  ASSERT_FALSE(r);
  EXPECT_EQ(described(r.error()), std::string(to_string(TimeError::kFieldRange)) + " at column 6");
}

TEST(ErrorText, DescribeInitErrorNamesFieldAndValue) {
  EXPECT_EQ(described(sgp4::InitError{sgp4::InitErrorCode::kEccentricity,
                                      sgp4::ElementField::kEccentricity, 1.02}),
            "eccentricity outside [0, 1): eccentricity = 1.020000");
  EXPECT_EQ(described(sgp4::InitError{sgp4::InitErrorCode::kMeanMotion,
                                      sgp4::ElementField::kMeanMotion, -0.5}),
            "mean motion not positive: mean motion = -0.500000");
  EXPECT_EQ(described(sgp4::InitError{sgp4::InitErrorCode::kUnKozai, sgp4::ElementField::kNone, 0}),
            "un-Kozai'd mean motion not positive");
}

TEST(ErrorText, DescribeExecutorErrorNamesAxisOrKeyframe) {
  EXPECT_EQ(described(ExecutorError{ExecutorErrorCode::kNonMonotonicKeyframes, 0, 7}),
            "keyframe times not strictly increasing: keyframe 7");
  EXPECT_EQ(described(ExecutorError{ExecutorErrorCode::kStartOutsideLimits, 1, 0}),
            "start position outside the axis's soft limits: axis 1");
  EXPECT_EQ(described(ExecutorError{ExecutorErrorCode::kBadLimits, 0, 0}),
            "axis max rate / acceleration / microstep unusable: axis 0");
  EXPECT_EQ(described(ExecutorError{ExecutorErrorCode::kNoKeyframes, 0, 0}),
            "plan has no keyframe");
}

TEST(ErrorText, DescribeAxisAndMountErrorsNameAxisAndValue) {
  const AxisError axis{AxisErrorCode::kDirection, 1, 0.0};
  EXPECT_EQ(described(axis), "1: direction must be +1 or -1 (0.000000)");
  EXPECT_EQ(described(MountError{MountErrorCode::kAxis, axis, 0.0}),
            "invalid axis 1: direction must be +1 or -1 (0.000000)");
  EXPECT_EQ(described(MountError{MountErrorCode::kLatitude, {}, 91.5}),
            "equatorial mount needs a latitude in -90..90 deg (91.500000)");
  // The planner's error says the mount's through the same text.
  PlanError plan{};
  plan.code = PlanErrorCode::kInvalidMount;
  plan.mount = MountError{MountErrorCode::kAxis, AxisError{AxisErrorCode::kRate, 0, -2.0}, 0.0};
  EXPECT_EQ(described(plan),
            "invalid mount: invalid axis 0: rate limit must be a finite number > 0 (-2.000000)");
}

TEST(ErrorText, DescribeSearchAndPassErrorsNameTheInstant) {
  EXPECT_EQ(described(search::SearchFailure{search::SearchError::kEvaluation, kAt}),
            "the function could not be evaluated at 2024-03-01T12:00:00.250Z");
  PassError prop{PassErrorCode::kPropagation, sgp4::Status::kDecayed, kAt, 0, {}};
  EXPECT_EQ(described(prop),
            "SGP4 failed inside the window: decayed (radius below 1 earth radius) at "
            "2024-03-01T12:00:00.250Z");
  PassError full{PassErrorCode::kBufferFull, sgp4::Status::kOk, {}, 64, kAt};
  EXPECT_EQ(described(full),
            "more passes than the buffer holds: 64 written, resume at 2024-03-01T12:00:00.250Z");
  EXPECT_EQ(described(PassError{PassErrorCode::kSearch, sgp4::Status::kOk, kAt, 0, {}}),
            "the numerical search failed at 2024-03-01T12:00:00.250Z");
  EXPECT_EQ(described(PassError{PassErrorCode::kInvalidWindow, sgp4::Status::kOk, kAt, 0, {}}),
            "the window is empty (to <= from)");
}

// describe() truncates at the buffer and stays NUL-terminated, like the older ones.
TEST(ErrorText, DescribeTruncatesAtCapacity) {
  char buf[12];
  std::memset(buf, 'x', sizeof buf);
  const std::size_t n = describe(
      PassError{PassErrorCode::kPropagation, sgp4::Status::kDecayed, kAt, 0, {}}, buf, sizeof buf);
  EXPECT_EQ(n, sizeof buf - 1);
  EXPECT_EQ(std::string(buf), "SGP4 failed");
  char one[1] = {'x'};
  EXPECT_EQ(describe(TimeParseError{TimeError::kSyntax, 1}, one, 1), 0u);
  EXPECT_EQ(one[0], '\0');
}

TEST(TextWriter, PutFixedRoundsAndNamesSpecialValues) {
  char buf[64];
  const auto fixed = [&](double v, int d) {
    TextWriter w(buf, sizeof buf);
    w.put_fixed(v, d);
    return std::string(buf, w.size());
  };
  EXPECT_EQ(fixed(1.02, 6), "1.020000");
  EXPECT_EQ(fixed(-12.34006, 4), "-12.3401");
  EXPECT_EQ(fixed(0.5, 0), "0");  // round half to even, as nearbyint
  EXPECT_EQ(fixed(2.5, 0), "2");
  EXPECT_EQ(fixed(1e16, 2), ">9e15");
  EXPECT_EQ(fixed(std::nan(""), 3), "nan");
  EXPECT_EQ(fixed(-INFINITY, 3), "-inf");
  EXPECT_EQ(fixed(0.999996, 5), "1.00000");
}

}  // namespace
