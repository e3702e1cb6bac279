#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "lazo/elements/tle.hpp"

using namespace lazo;

namespace {
// The reference design's ISS and ARSAT-2 element sets (data/reference.tle, docs/reference.md).
const char* kIss1 = "1 25544U 98067A   22234.80516302  .00007508  00000+0  13799-3 0  9999";
const char* kIss2 = "2 25544  51.6443   6.5497 0005169 147.0432 333.3572 15.50290805355518";
const char* kArsat1 = "1 40941U 15054B   22204.47618715 -.00000223  00000+0  00000+0 0  9998";
const char* kArsat2 = "2 40941   0.0517 278.8333 0001518 198.7676 273.9990  1.00271733 25039";

Result<ElementSet, TleError> parse(const std::string& a, const std::string& b, TleOptions o = {}) {
  return parse_tle(a.data(), a.size(), b.data(), b.size(), o);
}
std::string message(const TleError& e) {
  char buf[160];
  describe(e, buf, sizeof buf);
  return buf;
}
std::string with_checksum(std::string line) {
  line[68] = static_cast<char>('0' + tle_checksum(line.data(), 68));
  return line;
}
std::string replace(std::string line, std::size_t col_first, const std::string& text) {
  line.replace(col_first - 1, text.size(), text);
  return with_checksum(line);
}
}  // namespace

TEST(Tle, ParsesReferenceIss) {
  auto r = parse(kIss1, kIss2);
  ASSERT_TRUE(r.has_value()) << message(r.error());
  const ElementSet& e = *r;
  EXPECT_EQ(e.norad_id, 25544u);
  EXPECT_EQ(e.classification, 'U');
  EXPECT_STREQ(e.intl_designator, "98067A");
  // 2022 day 234.80516302 = 2022-08-22 + 0.80516302 d; 80516302 * 864 us = 69566084928 us
  char iso[kIsoBufferSize];
  format_iso8601(e.epoch, 6, iso, sizeof iso);
  EXPECT_STREQ(iso, "2022-08-22T19:19:26.084928Z");
  EXPECT_EQ(e.epoch.utc_us,
            (days_from_civil(2022, 8, 22) * 86400LL) * 1000000LL + 80516302LL * 864LL);
  EXPECT_EQ(e.mean_motion_dot_rev_day2, 0.00007508);
  EXPECT_EQ(e.mean_motion_ddot_rev_day3, 0.0);
  EXPECT_EQ(e.bstar_per_earth_radii, 0.13799e-3);
  EXPECT_EQ(e.ephemeris_type, 0);
  EXPECT_EQ(e.element_set_no, 999u);
  EXPECT_EQ(e.inclination_deg, 51.6443);
  EXPECT_EQ(e.raan_deg, 6.5497);
  EXPECT_EQ(e.eccentricity, 0.0005169);
  EXPECT_EQ(e.arg_perigee_deg, 147.0432);
  EXPECT_EQ(e.mean_anomaly_deg, 333.3572);
  EXPECT_EQ(e.mean_motion_rev_day, 15.50290805);
  EXPECT_EQ(e.rev_at_epoch, 35551u);
}

TEST(Tle, ParsesNegativeFieldsAndGeo) {
  auto r = parse(kArsat1, kArsat2);
  ASSERT_TRUE(r.has_value()) << message(r.error());
  EXPECT_EQ(r->mean_motion_dot_rev_day2, -0.00000223);
  EXPECT_EQ(r->mean_motion_rev_day, 1.00271733);
  EXPECT_EQ(r->rev_at_epoch, 2503u);
  EXPECT_EQ(r->element_set_no, 999u);
}

TEST(Tle, ImpliedExponents) {
  auto r = parse(replace(kIss1, 45, "-11606-4"), kIss2);
  ASSERT_TRUE(r.has_value()) << message(r.error());
  EXPECT_EQ(r->mean_motion_ddot_rev_day3, -0.11606e-4);
  r = parse(replace(kIss1, 54, "+12345+1"), kIss2);
  ASSERT_TRUE(r.has_value()) << message(r.error());
  EXPECT_EQ(r->bstar_per_earth_radii, 1.2345);
  r = parse(replace(kIss1, 54, " 00000-0"), kIss2);
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->bstar_per_earth_radii, 0.0);
  r = parse(replace(kIss1, 54, " 1x799-3"), kIss2);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(
      message(r.error()),
      "54-61: bstar: expected an implied-exponent number like \" 12345-3\", got \" 1x799-3\"");
}

TEST(Tle, EpochYearPivotAndResolution) {
  auto y57 = parse(replace(kIss1, 19, "57001.00000000"), kIss2);
  ASSERT_TRUE(y57.has_value());
  EXPECT_EQ(to_civil(y57->epoch).year, 1957);
  auto y56 = parse(replace(kIss1, 19, "56366.99999999"), kIss2);
  ASSERT_TRUE(y56.has_value());
  const CivilTime c = to_civil(y56->epoch);
  EXPECT_EQ(c.year, 2056);
  EXPECT_EQ(c.month, 12);
  EXPECT_EQ(c.day, 31);
  // 0.99999999 day = 86399.999136 s exactly
  EXPECT_EQ(c.hour * 3600 + c.minute * 60 + c.second, 86399);
  EXPECT_EQ(c.micro, 999136);
  auto y00 = parse(replace(kIss1, 19, "00001.5       "), kIss2);
  ASSERT_TRUE(y00.has_value());
  EXPECT_EQ(to_civil(y00->epoch).year, 2000);
  EXPECT_EQ(to_civil(y00->epoch).hour, 12);
  // More than 8 decimals (short day field): rounded to the microsecond, no overflow.
  auto long_frac = parse(replace(kIss1, 19, "22 1.805163902"), kIss2, TleOptions{false, false});
  ASSERT_TRUE(long_frac.has_value()) << message(long_frac.error());
  EXPECT_EQ(long_frac->epoch.utc_us - days_from_civil(2022, 1, 1) * kMicrosPerDay,
            69566161133LL);  // 0.805163902 d = 69566161132.8 us
  auto bad_day = parse(replace(kIss1, 19, "23366.00000000"), kIss2);
  ASSERT_FALSE(bad_day.has_value());
  EXPECT_EQ(bad_day.error().code, TleErrorCode::kOutOfRange);
}

TEST(Tle, ChecksumVerifiedByDefaultWithOptOut) {
  std::string bad = kIss2;
  bad[68] = '0';
  auto r = parse(kIss1, bad);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().line, 2);
  EXPECT_EQ(message(r.error()), "69: checksum: expected 8, got 0");
  TleOptions lenient;
  lenient.verify_checksum = false;
  EXPECT_TRUE(parse(kIss1, bad, lenient).has_value());
  // '-' counts 1: ARSAT line 1 has one minus sign and sums to 8
  EXPECT_EQ(tle_checksum(kArsat1, 69), 8);
  EXPECT_EQ(tle_checksum(kIss1, 69), 9);
}

TEST(Tle, ErrorsNameLineColumnsAndField) {
  auto r = parse(kIss1, replace(kIss2, 27, "00051x9"));
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().line, 2);
  EXPECT_EQ(message(r.error()), "27-33: eccentricity: expected 7 digits, got \"00051x9\"");

  r = parse(kIss1, replace(kIss2, 9, " 51.6x43"));
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(message(r.error()), "9-16: inclination: expected a number, got \" 51.6x43\"");

  r = parse(kIss1, replace(kIss2, 9, "181.0000"));
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(message(r.error()), "9-16: inclination: value out of range, got \"181.0000\"");

  r = parse(std::string(kIss1).substr(0, 64), kIss2);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().line, 1);
  EXPECT_EQ(message(r.error()), "1-69: line: expected 69 columns, got 64");

  r = parse(kIss1, replace(kIss2, 3, "25545"));
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, TleErrorCode::kMismatch);

  r = parse(kIss2, kIss1);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(message(r.error()), "1: line number: expected '1', got \"2\"");

  r = parse(kIss1, std::string(kIss2) + "   extra");
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, TleErrorCode::kTrailingText);
  TleOptions trailing;
  trailing.allow_trailing_text = true;
  EXPECT_TRUE(parse(kIss1, std::string(kIss2) + "   extra", trailing).has_value());
  EXPECT_TRUE(parse(std::string(kIss1) + "\r", std::string(kIss2) + "   ").has_value());

  r = parse(replace(kIss1, 19, "2x"), kIss2);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(message(r.error()), "19-20: epoch year: expected 2 digits, got \"2x\"");
}

TEST(Tle, Alpha5CatalogNumbers) {
  const auto id = [](const char* five) {
    const auto r = parse_alpha5(five);
    EXPECT_TRUE(r.has_value()) << five << ": " << to_string(r.error());
    return r ? *r : 0u;
  };
  EXPECT_EQ(id("A0000"), 100000u);
  EXPECT_EQ(id("H9999"), 179999u);
  EXPECT_EQ(id("J0000"), 180000u);
  EXPECT_EQ(id("P0000"), 230000u);
  EXPECT_EQ(id("Z9999"), 339999u);
  EXPECT_EQ(id("    5"), 5u);
  EXPECT_FALSE(parse_alpha5("I0000"));
  EXPECT_FALSE(parse_alpha5("O0000"));
  EXPECT_FALSE(parse_alpha5("a0000"));
  EXPECT_FALSE(parse_alpha5("     "));
  EXPECT_FALSE(parse_alpha5("1 345"));
  for (std::uint32_t v : {0u, 5u, 99999u, 100000u, 179999u, 180000u, 229999u, 230000u, 339999u}) {
    char five[5];
    ASSERT_TRUE(format_alpha5(v, five));
    EXPECT_EQ(id(std::string(five, 5).c_str()), v);
  }
  char five[5];
  EXPECT_FALSE(format_alpha5(340000, five));

  auto r = parse(replace(kIss1, 3, "T1234"), replace(kIss2, 3, "T1234"));
  ASSERT_TRUE(r.has_value()) << message(r.error());
  EXPECT_EQ(r->norad_id, 271234u);
}

TEST(Tle, Alpha5ErrorsNameTheCause) {
  for (const char* five : {"I0000", "O0000", "a0000", "-1234",
                           "\x01"
                           "0000"}) {
    const auto r = parse_alpha5(five);
    ASSERT_FALSE(r) << five;
    EXPECT_EQ(r.error(), Alpha5Error::kBadLead) << five;
  }
  for (const char* five : {"1 345", "A000x", "  1 2", "B-123"}) {
    const auto r = parse_alpha5(five);
    ASSERT_FALSE(r) << five;
    EXPECT_EQ(r.error(), Alpha5Error::kBadDigit) << five;
  }
  const auto blank = parse_alpha5("     ");
  ASSERT_FALSE(blank);
  EXPECT_EQ(blank.error(), Alpha5Error::kBlank);
  char five[5] = {'x', 'x', 'x', 'x', 'x'};
  const auto big = format_alpha5(340000, five);
  ASSERT_FALSE(big);
  EXPECT_EQ(big.error(), Alpha5Error::kOutOfRange);
  EXPECT_EQ(std::string(five, 5), "xxxxx");  // nothing written
}

TEST(Tle, FormatRoundTripsExactly) {
  for (auto [a, b] : {std::pair{kIss1, kIss2}, std::pair{kArsat1, kArsat2}}) {
    auto r = parse(a, b);
    ASSERT_TRUE(r.has_value());
    const auto out = format_tle(*r);
    ASSERT_TRUE(out);
    EXPECT_STREQ(out->line1, a);
    EXPECT_STREQ(out->line2, b);
  }
  // Negative exponents, Alpha-5, nddot
  const std::string a = replace(replace(replace(kIss1, 3, "B1234"), 45, "-11606-4"), 54,
                                "-12345-9");
  const std::string b = replace(kIss2, 3, "B1234");
  auto r = parse(a, b);
  ASSERT_TRUE(r.has_value()) << message(r.error());
  const auto out = format_tle(*r);
  ASSERT_TRUE(out);
  EXPECT_EQ(std::string(out->line1), a);
  EXPECT_EQ(std::string(out->line2), b);
}

TEST(Tle, FormatRefusesUnrepresentable) {
  auto r = parse(kIss1, kIss2);
  ASSERT_TRUE(r.has_value());
  // Each refusal names the field that does not fit.
  const auto refused = [](const ElementSet& e) {
    const auto out = format_tle(e);
    return out ? TleField::kLine : out.error();
  };
  ElementSet e = *r;
  e.norad_id = 340000;
  EXPECT_EQ(refused(e), TleField::kCatalogNumber);
  e = *r;
  e.eccentricity = 1.0;
  EXPECT_EQ(refused(e), TleField::kEccentricity);
  e = *r;
  e.mean_motion_rev_day = 100.0;
  EXPECT_EQ(refused(e), TleField::kMeanMotion);
  e = *r;
  e.bstar_per_earth_radii = 1e-12;  // exponent -11
  EXPECT_EQ(refused(e), TleField::kBstar);
  e = *r;
  e.epoch = Instant{days_from_civil(2057, 1, 1) * kMicrosPerDay};
  EXPECT_EQ(refused(e), TleField::kEpochYear);
  e = *r;
  e.inclination_deg = 180.5;
  EXPECT_EQ(refused(e), TleField::kInclination);
  // OMM-style designator is written in TLE form
  e = *r;
  std::strcpy(e.intl_designator, "1998-067A");
  const auto out = format_tle(e);
  ASSERT_TRUE(out);
  EXPECT_STREQ(out->line1, kIss1);
}

namespace {
struct ReadResult {
  std::vector<ElementSet> sets;
  std::vector<std::pair<std::uint32_t, std::string>> errors;
};
ReadResult read_all(const std::string& text, TleOptions o = {}) {
  TleReader reader(text.data(), text.size(), o);
  ReadResult rr;
  for (;;) {
    const auto step = reader.next();
    if (step) {
      rr.sets.push_back(*step);
      continue;
    }
    if (step.error().end) break;
    rr.errors.emplace_back(step.error().line, message(step.error().error));
  }
  return rr;
}
}  // namespace

TEST(TleReader, TwoAndThreeLineSetsWithMixedLineEnds) {
  const std::string text = std::string("ISS (ZARYA)\r\n") + kIss1 + "\r\n" + kIss2 + "\n\n   \n" +
                           "0 ARSAT 2\r" + kArsat1 + "\r" + kArsat2 + "\n" + kIss1 + "\n" + kIss2;
  const ReadResult rr = read_all(text);
  ASSERT_TRUE(rr.errors.empty()) << rr.errors[0].second;
  ASSERT_EQ(rr.sets.size(), 3u);
  EXPECT_STREQ(rr.sets[0].name, "ISS (ZARYA)");
  EXPECT_STREQ(rr.sets[1].name, "ARSAT 2");
  EXPECT_EQ(rr.sets[1].norad_id, 40941u);
  EXPECT_STREQ(rr.sets[2].name, "");
}

TEST(TleReader, ReportsFileLineOfErrorsAndContinues) {
  const std::string bad2 = replace(kIss2, 27, "00051x9");
  const std::string text = std::string("ISS\n") + kIss1 + "\n" + bad2 + "\n" + "ARSAT\n" + kArsat1 +
                           "\n" + kArsat2 + "\n";
  const ReadResult rr = read_all(text);
  ASSERT_EQ(rr.errors.size(), 1u);
  EXPECT_EQ(rr.errors[0].first, 3u);
  EXPECT_EQ(rr.errors[0].second, "27-33: eccentricity: expected 7 digits, got \"00051x9\"");
  {
    TleReader reader(text.data(), text.size());
    const auto first = reader.next();
    ASSERT_FALSE(first);
    char buf[160];
    const std::size_t n = describe(first.error(), buf, sizeof buf);
    EXPECT_EQ(std::string(buf, n),
              "line 3: 27-33: eccentricity: expected 7 digits, got \"00051x9\"");
    ASSERT_TRUE(reader.next());  // the next set
    const auto end = reader.next();
    ASSERT_FALSE(end);
    EXPECT_TRUE(end.error().end);
    EXPECT_EQ(std::string(buf, describe(end.error(), buf, sizeof buf)), "end of the text");
    char small[9];
    EXPECT_EQ(describe(first.error(), small, sizeof small), 8u);
    EXPECT_EQ(std::string(small), "line 3: ");
  }
  ASSERT_EQ(rr.sets.size(), 1u);
  EXPECT_EQ(rr.sets[0].norad_id, 40941u);

  const ReadResult missing = read_all(std::string("NAME\n") + kIss1 + "\n");
  ASSERT_EQ(missing.errors.size(), 1u);
  EXPECT_EQ(missing.errors[0].first, 2u);

  // A name line followed by another name: error, then the second name starts a good set.
  const ReadResult two_names = read_all(std::string("A\nB\n") + kIss1 + "\n" + kIss2 + "\n");
  ASSERT_EQ(two_names.errors.size(), 1u);
  ASSERT_EQ(two_names.sets.size(), 1u);
  EXPECT_STREQ(two_names.sets[0].name, "B");

  const ReadResult stray = read_all(std::string(kIss2) + "\n");
  ASSERT_EQ(stray.errors.size(), 1u);
  EXPECT_EQ(stray.errors[0].second,
            "1: line number: expected line 1, got \"" + std::string(kIss2).substr(0, 15) + "\"");
  EXPECT_TRUE(read_all("").sets.empty());
  EXPECT_TRUE(read_all("\n\r\n  \n").errors.empty());
  const ReadResult commented = read_all(std::string("# comment\n") + kIss1 + "\n#x\n" + kIss2 +
                                        "\n");
  EXPECT_TRUE(commented.errors.empty());
  EXPECT_EQ(commented.sets.size(), 1u);
}
