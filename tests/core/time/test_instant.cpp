#include <gtest/gtest.h>

#include <cstring>
#include <limits>
#include <string>

#include "lazo/time/instant.hpp"

using namespace lazo;

namespace {
Instant parse(const char* s) {
  auto r = parse_iso8601(s, std::strlen(s));
  EXPECT_TRUE(r.has_value()) << s;
  return r.has_value() ? *r : Instant{};
}
TimeParseError parse_error(const char* s) {
  auto r = parse_iso8601(s, std::strlen(s));
  EXPECT_FALSE(r.has_value()) << s;
  return r.has_value() ? TimeParseError{TimeError::kOk, 0} : r.error();
}
std::string fmt(Instant t, int digits) {
  char buf[kIsoBufferSize];
  const std::size_t n = format_iso8601(t, digits, buf, sizeof buf);
  return std::string(buf, n);
}
}  // namespace

TEST(Instant, ParsesIsoWithMillisMicrosAndNone) {
  // 2022-08-22T19:39:57.824Z: 1661197197 s (date -u -d @1661197197 gives 19:39:57)
  EXPECT_EQ(parse("2022-08-22T19:39:57.824Z").utc_us, 1661197197824000);
  EXPECT_EQ(parse("2022-08-22T19:39:57Z").utc_us, 1661197197000000);
  EXPECT_EQ(parse("2022-08-22T19:39:57.123456Z").utc_us, 1661197197123456);
  EXPECT_EQ(parse("2022-08-22T19:39:57.123456").utc_us, 1661197197123456);
  EXPECT_EQ(parse("2022-08-22 19:39").utc_us, 1661197140000000);
  EXPECT_EQ(parse("2022-08-22").utc_us, 1661126400000000);
  EXPECT_EQ(parse("1970-01-01T00:00:00Z").utc_us, 0);
  EXPECT_EQ(parse("1969-12-31T23:59:59.999999Z").utc_us, -1);
}

TEST(Instant, ParsesZoneOffsetsAndDayOfYear) {
  EXPECT_EQ(parse("2022-08-22T16:39:57.824-03:00").utc_us, 1661197197824000);
  EXPECT_EQ(parse("2022-08-22T22:09:57.824+0230").utc_us, 1661197197824000);
  // CCSDS day-of-year form: 2022-234 is 2022-08-22
  EXPECT_EQ(parse("2022-234T19:39:57.824Z").utc_us, 1661197197824000);
  EXPECT_EQ(parse("2024-366T00:00:00").utc_us, parse("2024-12-31T00:00:00").utc_us);
}

TEST(Instant, Is2038AndFarFutureSafe) {
  const Instant t = parse("2038-01-19T03:14:08Z");
  EXPECT_EQ(t.utc_us, (static_cast<std::int64_t>(INT32_MAX) + 1) * kMicrosPerSecond);
  EXPECT_EQ(fmt(t, 0), "2038-01-19T03:14:08Z");
  EXPECT_EQ(fmt(parse("2106-02-07T06:28:16Z"), 0), "2106-02-07T06:28:16Z");
  EXPECT_EQ(fmt(parse("2400-02-29T12:00:00.5Z"), 3), "2400-02-29T12:00:00.500Z");
}

TEST(Instant, FormatRoundTripsEveryDigitCount) {
  const Instant t{1661197197824123};
  EXPECT_EQ(fmt(t, 0), "2022-08-22T19:39:57Z");
  EXPECT_EQ(fmt(t, 3), "2022-08-22T19:39:57.824Z");
  EXPECT_EQ(fmt(t, 6), "2022-08-22T19:39:57.824123Z");
  EXPECT_EQ(fmt(Instant{-1}, 6), "1969-12-31T23:59:59.999999Z");
  // Round trip over a spread of instants, negative included.
  for (std::int64_t us = -5'000'000'000'000'000; us < 5'000'000'000'000'000;
       us += 123'456'789'012'345) {
    const std::string s = fmt(Instant{us}, 6);
    EXPECT_EQ(parse(s.c_str()).utc_us, us) << s;
  }
  char tiny[5];
  EXPECT_EQ(format_iso8601(t, 0, tiny, sizeof tiny), 0u);
}

TEST(Instant, RejectsMalformedTextWithColumn) {
  EXPECT_EQ(parse_error("2022-13-01").code, TimeError::kFieldRange);
  EXPECT_EQ(parse_error("2022-13-01").column, 6);
  EXPECT_EQ(parse_error("2022-04-31").code, TimeError::kFieldRange);
  EXPECT_EQ(parse_error("2022-04-31").column, 9);
  EXPECT_EQ(parse_error("2023-02-29").code, TimeError::kFieldRange);
  EXPECT_EQ(parse_error("2022-08-22T24:00:00").code, TimeError::kFieldRange);
  EXPECT_EQ(parse_error("2022-08-22T23:60:00").code, TimeError::kFieldRange);
  EXPECT_EQ(parse_error("2016-12-31T23:59:60Z").code, TimeError::kLeapSecond);
  EXPECT_EQ(parse_error("2022-08-22T19:39:57.1234567Z").code, TimeError::kTooManyDigits);
  EXPECT_EQ(parse_error("2022-08-22T19:39:57.Z").code, TimeError::kSyntax);
  EXPECT_EQ(parse_error("22-08-22").code, TimeError::kSyntax);
  EXPECT_EQ(parse_error("2022/08/22").code, TimeError::kSyntax);
  EXPECT_EQ(parse_error("2022-08-22T19:39:57Zjunk").code, TimeError::kSyntax);
  EXPECT_EQ(parse_error("2022-08-22T19:39:57Zjunk").column, 21);
  EXPECT_EQ(parse_error("").code, TimeError::kSyntax);
  EXPECT_EQ(parse_error("2022-367T00:00").code, TimeError::kFieldRange);
}

TEST(Instant, LeapSecondTable) {
  EXPECT_EQ(tai_minus_utc_s(parse("1972-01-01T00:00:00")), 10);
  EXPECT_EQ(tai_minus_utc_s(parse("1972-06-30T23:59:59")), 10);
  EXPECT_EQ(tai_minus_utc_s(parse("1972-07-01T00:00:00")), 11);
  EXPECT_EQ(tai_minus_utc_s(parse("1999-01-01T00:00:00")), 32);
  EXPECT_EQ(tai_minus_utc_s(parse("2016-12-31T23:59:59.999999")), 36);
  EXPECT_EQ(tai_minus_utc_s(parse("2017-01-01T00:00:00")), 37);
  EXPECT_EQ(tai_minus_utc_s(parse("2026-12-13T00:00:00")), 37);
  EXPECT_DOUBLE_EQ(tt_minus_utc_s(parse("2022-08-22")), 69.184);
}

TEST(Instant, JulianDatesAreSplitAndExact) {
  const JulianDate jd = julian_date_utc(parse("2000-01-01T12:00:00"));
  EXPECT_EQ(jd.whole, 2451544.5);
  EXPECT_EQ(jd.fraction, 0.5);
  const JulianDate tt = julian_date_tt(parse("2000-01-01T11:58:55.816"));  // = J2000.0 TT
  EXPECT_EQ(tt.whole, 2451544.5);
  EXPECT_NEAR(tt.fraction, 0.5, 1e-12);
  const JulianDate ut1 = julian_date_ut1(parse("2000-01-01T00:00:00.2"), -0.3);
  EXPECT_EQ(ut1.whole, 2451543.5);
  EXPECT_NEAR(ut1.fraction, 1.0 - 0.1 / 86400.0, 1e-12);
}

// Decoder audit: julian_date_utc took the day's remainder as us - days * 1 day,
// which overflows int64 in the first day above INT64_MIN (the bug to_civil had), and
// julian_date_tt added TT - UTC (69.184 s) to utc_us, which overflows in the last 69 s before
// INT64_MAX (a plan header's times are any int64). Both are now exact at the ends.
TEST(Instant, JulianDatesAtTheEndsOfInt64) {
  __extension__ typedef __int128 i128;  // exact, independent of lazo's int64 arithmetic
  auto expect_split = [](const JulianDate& jd, i128 us) {
    const i128 d = static_cast<i128>(kMicrosPerDay);
    i128 days = us / d;
    if (us % d < 0) --days;
    const i128 rem = us - days * d;
    EXPECT_EQ(jd.whole,
              kJulianDateUnixEpoch + static_cast<double>(static_cast<std::int64_t>(days)));
    EXPECT_EQ(jd.fraction, static_cast<double>(static_cast<std::int64_t>(rem)) /
                               static_cast<double>(kMicrosPerDay));
  };
  constexpr std::int64_t kMin = std::numeric_limits<std::int64_t>::min();
  constexpr std::int64_t kMax = std::numeric_limits<std::int64_t>::max();
  for (std::int64_t us : {kMin, kMin + 1, kMin + kMicrosPerDay - 1, kMax, std::int64_t{-1}}) {
    expect_split(julian_date_utc(Instant{us}), us);
  }
  const i128 tt_offset = 37 * i128{1'000'000} + 32'184'000;  // after 2017: 37 s + 32.184 s
  for (std::int64_t us : {kMax, kMax - 69'183'999, kMax - 69'184'000, kMax - kMicrosPerDay}) {
    expect_split(julian_date_tt(Instant{us}), i128{us} + tt_offset);
  }
  // Unchanged in range: TT is UTC + the offset, across midnight too.
  for (const char* s :
       {"2000-01-01T11:58:55.816", "2024-12-31T23:59:00", "2024-12-31T23:58:50.816001"}) {
    const Instant t = parse(s);
    const JulianDate a = julian_date_tt(t);
    const JulianDate b = julian_date_utc(
        Instant{t.utc_us + tai_minus_utc_s(t) * kMicrosPerSecond + 32'184'000});
    EXPECT_EQ(a.whole, b.whole) << s;
    EXPECT_EQ(a.fraction, b.fraction) << s;
  }
}

TEST(Instant, MinutesSinceUsesIntegerMicroseconds) {
  const Instant epoch{1661197197824000};
  EXPECT_EQ(minutes_since(epoch, epoch + 90 * kMicrosPerMinute), 90.0);
  EXPECT_EQ(minutes_since(epoch, epoch - 1), -1.0 / 60e6);
  EXPECT_EQ(instant_after_minutes(epoch, 1.5).utc_us - epoch.utc_us, 90'000'000);
  EXPECT_EQ(instant_after_minutes(epoch, -1.0 / 60e6).utc_us - epoch.utc_us, -1);
}

TEST(Instant, CivilDateHelpers) {
  EXPECT_EQ(days_from_civil(1970, 1, 1), 0);
  EXPECT_EQ(days_from_civil(2000, 3, 1), 11017);
  EXPECT_EQ(days_from_civil(1600, 1, 1), -135140);
  const CivilTime c = to_civil(Instant{-135140 * kMicrosPerDay + 1});
  EXPECT_EQ(c.year, 1600);
  EXPECT_EQ(c.micro, 1);
  EXPECT_TRUE(is_leap_year(2000));
  EXPECT_FALSE(is_leap_year(1900));
  EXPECT_EQ(days_in_month(2024, 2), 29);
}
