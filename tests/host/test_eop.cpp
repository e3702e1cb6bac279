#include <gtest/gtest.h>

#include <fmt/format.h>

#include <string>

#include "lazo/host/io/eop.hpp"
#include "lazo/host/io/errors.hpp"

using namespace lazo;
using namespace lazo::host;

namespace {
// One finals2000A row in IERS's fixed columns (readme.finals2000A), Bulletin A values only,
// or with Bulletin B values when b_ut1 is given.
std::string row(int yy, int mm, int dd, double mjd, char flag, double pmx, double pmy, double ut1,
                const char* b_ut1 = nullptr) {
  std::string s =
      fmt::format("{:02}{:02}{:02} {:8.2f} {} {:9.6f}{:9.6f} {:9.6f}{:9.6f}  {}{:10.7f}{:10.7f}",
                  yy, mm, dd, mjd, flag, pmx, 0.000091, pmy, 0.000071, flag, ut1, 0.0000168);
  s.resize(134, ' ');
  if (b_ut1 != nullptr)
    s += fmt::format("{:10.6f}{:10.6f}{:>11}", pmx + 0.0001, pmy + 0.0001, b_ut1);
  return s + "\n";
}
}  // namespace

TEST(Eop, ColumnsOfGeneratedRowsMatchTheFormat) {
  const std::string r = row(22, 8, 22, 59813.0, 'I', 0.231, 0.447, -0.0109);
  EXPECT_EQ(r.substr(7, 8), "59813.00");
  EXPECT_EQ(r.substr(16, 1), "I");
  EXPECT_EQ(r.substr(18, 9), " 0.231000");
  EXPECT_EQ(r.substr(58, 10), "-0.0109000");
}

TEST(Eop, InterpolatesLinearlyPerDay) {
  const std::string text = row(22, 8, 22, 59813.0, 'I', 0.2, 0.4, -0.0100) +
                           row(22, 8, 23, 59814.0, 'I', 0.3, 0.5, -0.0120) +
                           row(22, 8, 24, 59815.0, 'P', 0.4, 0.6, -0.0140);
  const EopTable t = EopTable::parse(text, "finals.test");
  ASSERT_EQ(t.rows().size(), 3u);
  const auto noon = *parse_iso8601("2022-08-22T12:00:00Z", 20);
  const EopSample s = t.at(noon);
  EXPECT_NEAR(s.ut1_minus_utc_s, -0.0110, 1e-12);
  EXPECT_NEAR(s.xp_arcsec, 0.25, 1e-12);
  EXPECT_NEAR(s.yp_arcsec, 0.45, 1e-12);
  EXPECT_FALSE(s.predicted);
  EXPECT_TRUE(t.at(*parse_iso8601("2022-08-23T06:00:00Z", 20)).predicted);
  EXPECT_NEAR(t.at(*parse_iso8601("2022-08-24T00:00:00Z", 20)).ut1_minus_utc_s, -0.0140, 1e-12);
}

TEST(Eop, BulletinBPreferredAndBlankFutureRowsSkipped) {
  std::string future = row(22, 8, 25, 59816.0, 'P', 0.4, 0.6, 0.0);
  future.replace(58, 10, std::string(10, ' '));
  const std::string text = row(22, 8, 22, 59813.0, 'I', 0.2, 0.4, -0.0100, "-0.0105000") +
                           row(22, 8, 23, 59814.0, 'I', 0.3, 0.5, -0.0120, "-0.0125000") + future;
  const EopTable t = EopTable::parse(text, "finals.test");
  ASSERT_EQ(t.rows().size(), 2u);
  EXPECT_NEAR(t.rows()[0].ut1_minus_utc_s, -0.0105, 1e-12);
  EXPECT_NEAR(t.rows()[0].xp_arcsec, 0.2001, 1e-12);
}

TEST(Eop, ContinuousAcrossLeapSecond) {
  // 2016-12-31 (MJD 57753) -> 2017-01-01 (57754): UT1-UTC jumps by +1 s with the leap second.
  const std::string text = row(16, 12, 31, 57753.0, 'I', 0.1, 0.2, -0.4080) +
                           row(17, 1, 1, 57754.0, 'I', 0.1, 0.2, 0.5920);
  const EopTable t = EopTable::parse(text, "finals.test");
  // Naive interpolation of UT1-UTC would give +0.092 s at noon; UT1-TAI interpolation -0.408 s.
  EXPECT_NEAR(t.at(*parse_iso8601("2016-12-31T12:00:00Z", 20)).ut1_minus_utc_s, -0.4080, 1e-9);
  EXPECT_NEAR(t.at(*parse_iso8601("2017-01-01T00:00:00Z", 20)).ut1_minus_utc_s, 0.5920, 1e-9);
}

TEST(Eop, ErrorsNameFileLineAndField) {
  const std::string good = row(22, 8, 22, 59813.0, 'I', 0.2, 0.4, -0.0100) +
                           row(22, 8, 23, 59814.0, 'I', 0.3, 0.5, -0.0120);
  const EopTable t = EopTable::parse(good, "f.txt");
  try {
    (void)t.at(*parse_iso8601("2022-08-25T00:00:00Z", 20));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "f.txt: EOP data cover MJD 59813..59814, not 59816.00000");
  }
  std::string bad = row(22, 8, 24, 59815.0, 'I', 0.2, 0.4, -0.0100);
  bad.replace(60, 3, "x.1");
  try {
    (void)EopTable::parse(good + bad, "f.txt");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("f.txt:3:59-68: Bull. A UT1-UTC: expected a number"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW((void)EopTable::parse("hello world\n", "x"), InputError);
  EXPECT_THROW((void)EopTable::parse("", "x"), InputError);
  EXPECT_THROW((void)EopTable::parse(row(22, 8, 23, 59814.0, 'I', 0.3, 0.5, -0.0120) +
                                         row(22, 8, 22, 59813.0, 'I', 0.2, 0.4, -0.01),
                                     "x"),
               InputError);
  EXPECT_THROW((void)EopTable::load("/nonexistent/finals2000A.all"), InputError);
  EXPECT_THROW((void)EopTable::load("/tmp"), InputError);
}

// At a row's own 0h UTC the interpolation returns the row. At the last row the bracket is the
// previous row and the last with f = 1, where a + f * (b - a) misses b by an ulp for these
// ordinary values (-0.438763 + (0.41692 - -0.438763) = 0.41691999999999996).
TEST(Eop, EveryRowIsReturnedExactlyAtItsOwnEpoch) {
  const std::string text = row(22, 8, 22, 59813.0, 'I', 0.402918, -0.563292, -0.0100) +
                           row(22, 8, 23, 59814.0, 'I', -0.438763, 0.481713, -0.0120) +
                           row(22, 8, 24, 59815.0, 'P', 0.41692, -0.08068, -0.0140);
  const EopTable t = EopTable::parse(text, "finals.test");
  ASSERT_EQ(t.rows().size(), 3u);
  for (const EopRow& r : t.rows()) {
    const Instant at = instant_from_mjd_utc(r.mjd_utc);
    EXPECT_EQ(mjd_utc(at), r.mjd_utc);
    const EopSample s = t.at(at);
    EXPECT_EQ(s.xp_arcsec, r.xp_arcsec) << "MJD " << r.mjd_utc;
    EXPECT_EQ(s.yp_arcsec, r.yp_arcsec) << "MJD " << r.mjd_utc;
    // Through UT1-TAI and back: two roundings of numbers below |UT1-UTC| + TAI-UTC.
    EXPECT_NEAR(s.ut1_minus_utc_s, r.ut1_minus_utc_s, 4 * 0x1p-53 * (1.0 + tai_minus_utc_s(at)))
        << "MJD " << r.mjd_utc;
  }
}

// Values no Earth orientation can have are refused with the row and the columns they came from
// (the fuzz input tests/fuzz/seeds/eop/regress-own-epoch had polar motion 2222222222" in the
// Bulletin B columns and a row at MJD 5980000, year 16230).
TEST(Eop, RefusesPolarMotionAndDaysNoEopFileHas) {
  const std::string good = row(22, 8, 22, 59813.0, 'I', 0.2, 0.4, -0.0100) +
                           row(22, 8, 23, 59814.0, 'I', 0.3, 0.5, -0.0120);
  auto message = [&](const std::string& third) {
    try {
      (void)EopTable::parse(good + third, "f.txt");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  std::string pm_b = row(22, 8, 24, 59815.0, 'I', 0.2, 0.4, -0.0100, "-0.0105000");
  pm_b.replace(134, 10, "2222222222");
  EXPECT_EQ(message(pm_b), "f.txt:3:135-144: Bull. B PM-x: |2222222222| arcsec exceeds 2 arcsec");
  EXPECT_EQ(message(row(22, 8, 24, 59815.0, 'P', 0.2, -2.5, -0.0100)),
            "f.txt:3:38-46: Bull. A PM-y: |-2.5| arcsec exceeds 2 arcsec");
  EXPECT_EQ(message(row(22, 8, 24, 59815.0, 'I', 0.2, 0.4, -0.0100, "-1.2500000")),
            "f.txt:3:155-165: Bull. B UT1-UTC: |-1.25| s exceeds 1 s");
  std::string far = row(22, 8, 24, 59815.0, 'I', 0.2, 0.4, -0.0100);
  far.replace(7, 8, " 5980000");
  EXPECT_EQ(message(far),
            "f.txt:3:8-15: MJD: 5980000 is outside 41317..2973483 (1972-01-01..9999-12-31)");
  // The limits themselves are days a table may hold.
  EXPECT_EQ(message(row(22, 8, 24, 59815.0, 'I', 2.0, -2.0, -0.0100)), "accepted");
  EXPECT_EQ(instant_from_mjd_utc(41317.0), *parse_iso8601("1972-01-01T00:00:00Z", 20));
  EXPECT_EQ(instant_from_mjd_utc(2973483.0), *parse_iso8601("9999-12-31T00:00:00Z", 20));
}
