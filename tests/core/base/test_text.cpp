// The shared text helpers of text.hpp: blank trimming and ASCII case folding (core and host
// readers use these one definitions).
#include <gtest/gtest.h>

#include <string_view>

#include "lazo/base/text.hpp"

namespace {

using namespace lazo;

TEST(text, TrimRemovesSpaceTabCrLfAtBothEnds) {
  EXPECT_EQ(trim("  \t ISS (ZARYA)\r\n"), "ISS (ZARYA)");
  EXPECT_EQ(trim("\n\r\tx"), "x");
  EXPECT_EQ(trim("a b\t c"), "a b\t c");  // inner blanks stay
  EXPECT_EQ(trim(" \t\r\n "), "");
  EXPECT_EQ(trim(""), "");
  // Other control characters and bytes are not blanks.
  EXPECT_EQ(trim("\vx\f"), "\vx\f");
  EXPECT_EQ(trim("\xc2\xa0x"), "\xc2\xa0x");
}

TEST(text, TrimIsAViewIntoTheSameCharacters) {
  constexpr std::string_view s = "  abc  ";
  const std::string_view t = trim(s);
  EXPECT_EQ(t.data(), s.data() + 2);
  EXPECT_EQ(t.size(), 3u);
  static_assert(trim(" k ") == "k");
}

TEST(text, IequalsFoldsAsciiLettersOnly) {
  EXPECT_TRUE(iequals("ISS (ZARYA)", "iss (zarya)"));
  EXPECT_TRUE(iequals("", ""));
  EXPECT_FALSE(iequals("ISS", "ISS "));
  EXPECT_FALSE(iequals("ab", "ac"));
  // '@' (0x40) and '`' (0x60) differ from 'A' / 'a' by the case bit but are not letters.
  EXPECT_FALSE(iequals("@", "`"));
  EXPECT_FALSE(iequals("[", "{"));
  EXPECT_FALSE(iequals("\xc3\x89", "\xc3\xa9"));  // no locale: UTF-8 letters are bytes
  EXPECT_EQ(ascii_lower('Q'), 'q');
  EXPECT_EQ(ascii_upper('q'), 'Q');
  EXPECT_EQ(ascii_upper('1'), '1');
}

}  // namespace

// parse_decimal: the value, or which rule the text breaks.
TEST(text, ParseDecimalGivesTheValueOrTheReason) {
  const auto parse = [](std::string_view s, int extra = 0) {
    return lazo::parse_decimal(s.data(), s.size(), extra);
  };
  const auto v = parse("  -12.5 ");
  ASSERT_TRUE(v);
  EXPECT_EQ(*v, -12.5);
  const auto scaled = parse("0001234", -7);
  ASSERT_TRUE(scaled);
  EXPECT_EQ(*scaled, 0.0001234);
  EXPECT_EQ(parse("   ").error(), lazo::DecimalError::kEmpty);
  EXPECT_EQ(parse("1.2.3").error(), lazo::DecimalError::kSyntax);
  EXPECT_EQ(parse("1e5").error(), lazo::DecimalError::kSyntax);
  EXPECT_EQ(parse("-").error(), lazo::DecimalError::kSyntax);
  EXPECT_EQ(parse("1234567890123456").error(), lazo::DecimalError::kTooManyDigits);
  EXPECT_EQ(parse("5", 23).error(), lazo::DecimalError::kExponentRange);
  EXPECT_TRUE(parse("0", 23));  // zero has no scale to overflow
}
