#include "lazo/elements/tle.hpp"

#include <cmath>

#include "lazo/base/text.hpp"

namespace lazo {
namespace {

constexpr std::size_t kTleColumns = 69;

struct Span {
  std::uint8_t first;  // 1-based inclusive
  std::uint8_t last;
};

// Column layout (Spacetrack Report #3 / CelesTrak "NORAD Two-Line Element Set Format").
constexpr Span kColLineNo{1, 1};
constexpr Span kColCatalog{3, 7};
constexpr Span kColClass{8, 8};
constexpr Span kColIntl{10, 17};
constexpr Span kColEpochYear{19, 20};
constexpr Span kColEpochDay{21, 32};
constexpr Span kColNdot{34, 43};
constexpr Span kColNddot{45, 52};
constexpr Span kColBstar{54, 61};
constexpr Span kColEphem{63, 63};
constexpr Span kColElsetNo{65, 68};
constexpr Span kColChecksum{69, 69};
constexpr Span kColIncl{9, 16};
constexpr Span kColRaan{18, 25};
constexpr Span kColEcc{27, 33};
constexpr Span kColArgp{35, 42};
constexpr Span kColMeanAnom{44, 51};
constexpr Span kColMeanMotion{53, 63};
constexpr Span kColRev{64, 68};

constexpr bool is_digit(char c) { return c >= '0' && c <= '9'; }

TleError make_error(TleErrorCode code, TleField field, std::uint8_t line, Span span,
                    const char* text = nullptr, std::size_t text_len = 0) {
  TleError e{};
  e.code = code;
  e.field = field;
  e.line = line;
  e.col_first = span.first;
  e.col_last = span.last;
  std::size_t n = text_len < kTleGotCapacity - 1 ? text_len : kTleGotCapacity - 1;
  for (std::size_t i = 0; i < n; ++i) e.got[i] = text[i];
  e.got[n] = '\0';
  return e;
}

class Line {
 public:
  Line(const char* s, std::size_t n) : s_(s), n_(n) {}
  [[nodiscard]] const char* at(Span sp) const { return s_ + sp.first - 1; }
  [[nodiscard]] static std::size_t width(Span sp) {
    return static_cast<std::size_t>(sp.last - sp.first + 1);
  }
  [[nodiscard]] char col(std::size_t c) const { return s_[c - 1]; }
  [[nodiscard]] std::size_t size() const { return n_; }

 private:
  const char* s_;
  std::size_t n_;
};

std::size_t strip_eol(const char* s, std::size_t n) {
  while (n > 0 && (s[n - 1] == '\r' || s[n - 1] == '\n')) --n;
  return n;
}

// Integer of a fixed field: leading blanks allowed, then digits only. An all-blank field is
// kEmpty unless allow_blank_as_zero; any other character is kSyntax.
Result<std::uint32_t, DecimalError> parse_uint_field(const char* s, std::size_t n,
                                                     bool allow_blank_as_zero) {
  std::size_t i = 0;
  while (i < n && s[i] == ' ') ++i;
  if (i == n) {
    if (!allow_blank_as_zero) return fail(DecimalError::kEmpty);
    return 0u;
  }
  std::uint32_t v = 0;
  for (; i < n; ++i) {
    if (!is_digit(s[i])) return fail(DecimalError::kSyntax);
    v = v * 10 + static_cast<std::uint32_t>(s[i] - '0');
  }
  return v;
}

// Implied-decimal, implied-exponent field of 8 columns: [sign]ddddd[sign]d, value
// = +-0.ddddd * 10^(+-d). Blanks inside the mantissa count as leading zeros.
Result<double, DecimalError> parse_implied_exponent(const char* s) {
  char mant[6];
  int k = 0;
  const char sign = s[0];
  if (sign != ' ' && sign != '+' && sign != '-') return fail(DecimalError::kSyntax);
  for (int i = 1; i <= 5; ++i) {
    const char c = s[i];
    if (c == ' ') {
      mant[k++] = '0';
    } else if (is_digit(c)) {
      mant[k++] = c;
    } else {
      return fail(DecimalError::kSyntax);
    }
  }
  const char esign = s[6];
  const char edig = s[7];
  if ((esign != '+' && esign != '-' && esign != ' ') || !is_digit(edig))
    return fail(DecimalError::kSyntax);
  const int exponent = (esign == '-' ? -1 : 1) * (edig - '0');
  const auto v = parse_decimal(mant, 5, exponent - 5);
  if (!v) return fail(v.error());
  return sign == '-' ? -*v : *v;
}

void trim_copy(const char* s, std::size_t n, char* out, std::size_t cap) {
  const std::string_view t = trim(std::string_view(s, n));
  std::size_t m = t.size() < cap - 1 ? t.size() : cap - 1;
  // A text cut at the capacity just after a blank is trimmed again (the writers trim).
  while (m > 0 && is_blank(t[m - 1])) --m;
  for (std::size_t i = 0; i < m; ++i) out[i] = t[i];
  out[m] = '\0';
}

using TleResult = Result<ElementSet, TleError>;

}  // namespace

const char* to_string(TleField f) {
  switch (f) {
    case TleField::kLine: return "line";
    case TleField::kLineNumber: return "line number";
    case TleField::kCatalogNumber: return "catalog number";
    case TleField::kClassification: return "classification";
    case TleField::kIntlDesignator: return "international designator";
    case TleField::kEpochYear: return "epoch year";
    case TleField::kEpochDay: return "epoch day";
    case TleField::kMeanMotionDot: return "mean motion derivative";
    case TleField::kMeanMotionDdot: return "mean motion second derivative";
    case TleField::kBstar: return "bstar";
    case TleField::kEphemerisType: return "ephemeris type";
    case TleField::kElementSetNo: return "element set number";
    case TleField::kChecksum: return "checksum";
    case TleField::kInclination: return "inclination";
    case TleField::kRaan: return "right ascension of ascending node";
    case TleField::kEccentricity: return "eccentricity";
    case TleField::kArgPerigee: return "argument of perigee";
    case TleField::kMeanAnomaly: return "mean anomaly";
    case TleField::kMeanMotion: return "mean motion";
    case TleField::kRevNumber: return "revolution number";
    case TleField::kCatalogMismatch: return "catalog number";
    case TleField::kName: return "name";
  }
  return "field";
}

const char* to_string(TleErrorCode c) {
  switch (c) {
    case TleErrorCode::kTooShort: return "line too short";
    case TleErrorCode::kTrailingText: return "text after column 69";
    case TleErrorCode::kBadLineNumber: return "wrong line number";
    case TleErrorCode::kExpectedDigits: return "expected digits";
    case TleErrorCode::kBadNumber: return "expected a number";
    case TleErrorCode::kBadExponent: return "expected an implied-exponent number";
    case TleErrorCode::kOutOfRange: return "out of range";
    case TleErrorCode::kChecksum: return "checksum mismatch";
    case TleErrorCode::kMismatch: return "catalog numbers differ";
    case TleErrorCode::kMissingLine2: return "line 2 missing";
    case TleErrorCode::kUnexpectedLine: return "unexpected line";
    case TleErrorCode::kBadCharacter: return "unexpected character";
  }
  return "error";
}

std::size_t describe(const TleError& e, char* out, std::size_t cap) {
  TextWriter w(out, cap);
  w.put_uint(e.col_first);
  if (e.col_last != e.col_first) w.put('-').put_uint(e.col_last);
  w.put(": ").put(to_string(e.field)).put(": ");
  const auto got = [&] { w.put(", got \"").put(e.got).put('"'); };
  switch (e.code) {
    case TleErrorCode::kTooShort: w.put("expected 69 columns, got ").put_uint(e.actual); break;
    case TleErrorCode::kTrailingText:
      w.put("unexpected text after column 69");
      got();
      break;
    case TleErrorCode::kBadLineNumber:
      w.put("expected '").put(static_cast<char>('0' + e.expected)).put("'");
      got();
      break;
    case TleErrorCode::kExpectedDigits:
      w.put("expected ").put_uint(e.expected).put(" digits");
      got();
      break;
    case TleErrorCode::kBadNumber:
      w.put("expected a number");
      got();
      break;
    case TleErrorCode::kBadExponent:
      w.put("expected an implied-exponent number like \" 12345-3\"");
      got();
      break;
    case TleErrorCode::kOutOfRange:
      w.put("value out of range");
      got();
      break;
    case TleErrorCode::kChecksum:
      w.put("expected ").put_uint(e.expected).put(", got ").put_uint(e.actual);
      break;
    case TleErrorCode::kMismatch:
      w.put("line 2 has \"").put(e.got).put("\", line 1 another");
      break;
    case TleErrorCode::kMissingLine2: w.put("line 1 is not followed by a line 2"); break;
    case TleErrorCode::kUnexpectedLine:
      w.put("expected line ").put_uint(e.expected);
      got();
      break;
    case TleErrorCode::kBadCharacter:
      w.put("expected printable ASCII, got byte ").put_uint(e.actual);
      break;
  }
  return w.size();
}

int tle_checksum(const char* line, std::size_t len) {
  int sum = 0;
  const std::size_t n = len < 68 ? len : 68;
  for (std::size_t i = 0; i < n; ++i) {
    const char c = line[i];
    if (is_digit(c)) sum += c - '0';
    else if (c == '-') sum += 1;
  }
  return sum % 10;
}

const char* to_string(Alpha5Error e) {
  switch (e) {
    case Alpha5Error::kBadLead: return "first character not a blank, a digit or a letter but I, O";
    case Alpha5Error::kBadDigit: return "expected a digit after the first character";
    case Alpha5Error::kBlank: return "all blank";
    case Alpha5Error::kOutOfRange: return "catalog number above 339999 (Z9999)";
  }
  return "unknown Alpha-5 error";
}

Result<std::uint32_t, Alpha5Error> parse_alpha5(const char* five) {
  char first = five[0];
  std::uint32_t lead = 0;
  if (first == ' ') {
    lead = 0;
  } else if (is_digit(first)) {
    lead = static_cast<std::uint32_t>(first - '0');
  } else if (first >= 'A' && first <= 'Z' && first != 'I' && first != 'O') {
    // A=10 .. H=17, J=18 .. N=22, P=23 .. Z=33 (I and O are skipped to avoid 1/0 confusion)
    std::uint32_t v = static_cast<std::uint32_t>(first - 'A') + 10;
    if (first > 'I') --v;
    if (first > 'O') --v;
    lead = v;
  } else {
    return fail(Alpha5Error::kBadLead);
  }
  std::uint32_t rest = 0;
  bool leading_blank = first == ' ';
  for (int i = 1; i < 5; ++i) {
    const char c = five[i];
    if (c == ' ' && leading_blank) continue;
    leading_blank = false;
    if (!is_digit(c)) return fail(Alpha5Error::kBadDigit);
    rest = rest * 10 + static_cast<std::uint32_t>(c - '0');
  }
  if (leading_blank) return fail(Alpha5Error::kBlank);
  return lead * 10000 + rest;
}

Result<void, Alpha5Error> format_alpha5(std::uint32_t id, char* five) {
  if (id > 339999) return fail(Alpha5Error::kOutOfRange);
  std::uint32_t lead = id / 10000;
  std::uint32_t rest = id % 10000;
  if (lead < 10) {
    five[0] = static_cast<char>('0' + lead);
  } else {
    std::uint32_t v = lead - 10;  // 0 -> 'A'
    char c = static_cast<char>('A' + v);
    if (c >= 'I') ++c;
    if (c >= 'O') ++c;
    five[0] = c;
  }
  for (int i = 4; i >= 1; --i) {
    five[i] = static_cast<char>('0' + rest % 10);
    rest /= 10;
  }
  return {};
}

namespace {

// Shape of one line: length, line number, trailing text, checksum.
Result<void, TleError> check_line_shape(const Line& l, std::uint8_t no, const TleOptions& opt) {
  if (l.size() < kTleColumns) {
    TleError er = make_error(TleErrorCode::kTooShort, TleField::kLine, no, Span{1, 69});
    er.actual = static_cast<std::uint8_t>(l.size() > 255 ? 255 : l.size());
    return fail(er);
  }
  if (l.col(1) != static_cast<char>('0' + no)) {
    TleError er = make_error(TleErrorCode::kBadLineNumber, TleField::kLineNumber, no, kColLineNo,
                             l.at(kColLineNo), 1);
    er.expected = no;
    return fail(er);
  }
  if (!opt.allow_trailing_text) {
    for (std::size_t c = kTleColumns + 1; c <= l.size(); ++c) {
      if (l.col(c) != ' ' && l.col(c) != '\t') {
        return fail(make_error(TleErrorCode::kTrailingText, TleField::kLine, no,
                               Span{70, static_cast<std::uint8_t>(l.size() > 255 ? 255 : l.size())},
                               l.at(Span{70, 70}), l.size() - kTleColumns));
      }
    }
  }
  if (opt.verify_checksum) {
    const char c = l.col(69);
    const int expected = tle_checksum(l.at(Span{1, 1}), 68);
    if (!is_digit(c) || c - '0' != expected) {
      TleError er = make_error(TleErrorCode::kChecksum, TleField::kChecksum, no, kColChecksum,
                               l.at(kColChecksum), 1);
      er.expected = static_cast<std::uint8_t>(expected);
      er.actual = static_cast<std::uint8_t>(is_digit(c) ? c - '0' : 255);
      if (!is_digit(c)) er.code = TleErrorCode::kExpectedDigits, er.expected = 1;
      return fail(er);
    }
  }
  return {};
}

// Epoch: two-digit year (57..99 -> 19xx) and day of year with fraction, to the microsecond.
Result<Instant, TleError> parse_epoch(const Line& l1) {
  const auto yy_field = parse_uint_field(l1.at(kColEpochYear), 2, false);
  if (!is_digit(l1.col(19)) || !is_digit(l1.col(20)) || !yy_field) {
    TleError er = make_error(TleErrorCode::kExpectedDigits, TleField::kEpochYear, 1, kColEpochYear,
                             l1.at(kColEpochYear), 2);
    er.expected = 2;
    return fail(er);
  }
  const std::uint32_t yy = *yy_field;
  const std::int32_t year = static_cast<std::int32_t>(yy < 57 ? 2000 + yy : 1900 + yy);
  {
    // Day of year with fraction, DDD.DDDDDDDD: integer microseconds, exact for <= 8 decimals
    // (1e-8 day = 864 us).
    const char* s = l1.at(kColEpochDay);
    const std::size_t n = Line::width(kColEpochDay);
    std::size_t i = 0;
    while (i < n && s[i] == ' ') ++i;
    std::int64_t day = 0;
    int int_digits = 0;
    while (i < n && is_digit(s[i])) {
      day = day * 10 + (s[i] - '0');
      ++i;
      ++int_digits;
    }
    // Fraction: the first 8 digits count in units of 1e-8 day = 864 us exactly; up to 4 more
    // digits (when the integer part is short) are rounded to the nearest microsecond.
    std::int64_t frac8 = 0, rest = 0, rest_scale = 1;
    int frac_digits = 0;
    bool ok = int_digits > 0;
    if (i < n && s[i] == '.') {
      ++i;
      while (i < n && is_digit(s[i])) {
        if (frac_digits < 8) frac8 = frac8 * 10 + (s[i] - '0');
        else {
          rest = rest * 10 + (s[i] - '0');
          rest_scale *= 10;
        }
        ++frac_digits;
        ++i;
      }
    }
    for (int k = frac_digits; k < 8; ++k) frac8 *= 10;
    while (i < n && s[i] == ' ') ++i;
    if (i != n) ok = false;
    const std::int64_t ndays = is_leap_year(year) ? 366 : 365;
    if (!ok)
      return fail(make_error(TleErrorCode::kBadNumber, TleField::kEpochDay, 1, kColEpochDay, s, n));
    if (day < 1 || day > ndays)
      return fail(
          make_error(TleErrorCode::kOutOfRange, TleField::kEpochDay, 1, kColEpochDay, s, n));
    const std::int64_t frac_us = frac8 * 864 + (rest * 864 + rest_scale / 2) / rest_scale;
    const std::int64_t jan1 = days_from_civil(year, 1, 1);
    return Instant{(jan1 + day - 1) * kMicrosPerDay + frac_us};
  }
}

// Line 1: catalog number, classification, designator, epoch, drag terms, element set number.
Result<void, TleError> parse_line1(const Line& l1, ElementSet& e) {
  const auto id1 = parse_alpha5(l1.at(kColCatalog));
  if (!id1)
    return fail(make_error(TleErrorCode::kBadNumber, TleField::kCatalogNumber, 1, kColCatalog,
                           l1.at(kColCatalog), 5));
  e.norad_id = *id1;
  e.classification = l1.col(8) == ' ' ? 'U' : l1.col(8);
  if (e.classification != 'U' && e.classification != 'C' && e.classification != 'S')
    return fail(make_error(TleErrorCode::kOutOfRange, TleField::kClassification, 1, kColClass,
                           l1.at(kColClass), 1));
  for (std::size_t i = 0; i < Line::width(kColIntl); ++i) {
    const auto c = static_cast<unsigned char>(l1.at(kColIntl)[i]);
    if (c < 0x20 || c > 0x7E) {  // e.g. a NUL, which would silently cut the designator
      TleError err = make_error(TleErrorCode::kBadCharacter, TleField::kIntlDesignator, 1, kColIntl,
                                l1.at(kColIntl), 0);
      err.actual = c;
      return fail(err);
    }
  }
  trim_copy(l1.at(kColIntl), Line::width(kColIntl), e.intl_designator, kDesignatorCapacity);

  if (auto ep = parse_epoch(l1); ep) e.epoch = *ep;
  else return fail(ep.error());
  if (const auto v = parse_decimal(l1.at(kColNdot), Line::width(kColNdot), 0))
    e.mean_motion_dot_rev_day2 = *v;
  else
    return fail(make_error(TleErrorCode::kBadNumber, TleField::kMeanMotionDot, 1, kColNdot,
                           l1.at(kColNdot), 10));
  if (const auto v = parse_implied_exponent(l1.at(kColNddot))) e.mean_motion_ddot_rev_day3 = *v;
  else
    return fail(make_error(TleErrorCode::kBadExponent, TleField::kMeanMotionDdot, 1, kColNddot,
                           l1.at(kColNddot), 8));
  if (const auto v = parse_implied_exponent(l1.at(kColBstar))) e.bstar_per_earth_radii = *v;
  else
    return fail(make_error(TleErrorCode::kBadExponent, TleField::kBstar, 1, kColBstar,
                           l1.at(kColBstar), 8));
  {
    const char c = l1.col(63);
    if (c == ' ') e.ephemeris_type = 0;
    else if (is_digit(c)) e.ephemeris_type = static_cast<std::uint8_t>(c - '0');
    else
      return fail(make_error(TleErrorCode::kBadNumber, TleField::kEphemerisType, 1, kColEphem,
                             l1.at(kColEphem), 1));
  }
  if (const auto v = parse_uint_field(l1.at(kColElsetNo), 4, true)) e.element_set_no = *v;
  else
    return fail(make_error(TleErrorCode::kBadNumber, TleField::kElementSetNo, 1, kColElsetNo,
                           l1.at(kColElsetNo), 4));

  return {};
}

// Line 2: catalog number (must match line 1), the angles, eccentricity, mean motion, revolution.
Result<void, TleError> parse_line2(const Line& l2, ElementSet& e) {
  const auto id2 = parse_alpha5(l2.at(kColCatalog));
  if (!id2)
    return fail(make_error(TleErrorCode::kBadNumber, TleField::kCatalogNumber, 2, kColCatalog,
                           l2.at(kColCatalog), 5));
  if (*id2 != e.norad_id)
    return fail(make_error(TleErrorCode::kMismatch, TleField::kCatalogMismatch, 2, kColCatalog,
                           l2.at(kColCatalog), 5));

  struct AngleField {
    Span span;
    TleField field;
    double* dst;
    double max;
  };
  const AngleField angles[] = {
      {kColIncl, TleField::kInclination, &e.inclination_deg, 180.0},
      {kColRaan, TleField::kRaan, &e.raan_deg, 360.0},
      {kColArgp, TleField::kArgPerigee, &e.arg_perigee_deg, 360.0},
      {kColMeanAnom, TleField::kMeanAnomaly, &e.mean_anomaly_deg, 360.0},
  };
  for (const AngleField& a : angles) {
    if (const auto v = parse_decimal(l2.at(a.span), Line::width(a.span), 0)) *a.dst = *v;
    else
      return fail(make_error(TleErrorCode::kBadNumber, a.field, 2, a.span, l2.at(a.span),
                             Line::width(a.span)));
    if (*a.dst < 0.0 || *a.dst > a.max)
      return fail(make_error(TleErrorCode::kOutOfRange, a.field, 2, a.span, l2.at(a.span),
                             Line::width(a.span)));
  }
  {
    // Eccentricity: 7 digits with an implied leading decimal point (leading blanks = zeros).
    const char* s = l2.at(kColEcc);
    char digits[7];
    bool ok = true;
    bool leading = true;
    for (int i = 0; i < 7; ++i) {
      if (s[i] == ' ' && leading) {
        digits[i] = '0';
        continue;
      }
      leading = false;
      if (!is_digit(s[i])) ok = false;
      digits[i] = s[i];
    }
    if (!ok) {
      TleError er = make_error(TleErrorCode::kExpectedDigits, TleField::kEccentricity, 2, kColEcc,
                               s, 7);
      er.expected = 7;
      return fail(er);
    }
    // 7 digits, checked above: always a number.
    if (const auto v = parse_decimal(digits, 7, -7)) e.eccentricity = *v;
  }
  if (const auto v = parse_decimal(l2.at(kColMeanMotion), Line::width(kColMeanMotion), 0))
    e.mean_motion_rev_day = *v;
  else
    return fail(make_error(TleErrorCode::kBadNumber, TleField::kMeanMotion, 2, kColMeanMotion,
                           l2.at(kColMeanMotion), 11));
  if (e.mean_motion_rev_day <= 0.0)
    return fail(make_error(TleErrorCode::kOutOfRange, TleField::kMeanMotion, 2, kColMeanMotion,
                           l2.at(kColMeanMotion), 11));
  if (const auto v = parse_uint_field(l2.at(kColRev), 5, true)) e.rev_at_epoch = *v;
  else
    return fail(
        make_error(TleErrorCode::kBadNumber, TleField::kRevNumber, 2, kColRev, l2.at(kColRev), 5));
  return {};
}

}  // namespace

Result<ElementSet, TleError> parse_tle(const char* line1, std::size_t len1, const char* line2,
                                       std::size_t len2, const TleOptions& opt) {
  len1 = strip_eol(line1, len1);
  len2 = strip_eol(line2, len2);
  const Line l1(line1, len1), l2(line2, len2);
  // The shape of both lines first (length, line number, trailing text, checksum), then the fields.
  if (auto r = check_line_shape(l1, 1, opt); !r) return fail(r.error());
  if (auto r = check_line_shape(l2, 2, opt); !r) return fail(r.error());
  ElementSet e;
  if (auto r = parse_line1(l1, e); !r) return fail(r.error());
  if (auto r = parse_line2(l2, e); !r) return fail(r.error());
  return e;
}

// ---- Writing -------------------------------------------------------------------------------
namespace {

// Writes |v| rounded to `decimals` places right-aligned into width columns ("%*.*f"); fails
// with `field` (nothing written) when the number does not fit.
Result<void, TleField> put_fixed(char* dst, int width, int decimals, double v,
                                 bool keep_leading_zero, TleField field) {
  const bool negative = v < 0;
  double scaled = std::fabs(v) * exact_pow10(decimals);
  if (!(scaled < 9.0e15)) return fail(field);
  std::uint64_t q = static_cast<std::uint64_t>(std::llround(scaled));
  char tmp[32];
  int n = 0;
  for (int k = 0; k < decimals; ++k) {
    tmp[n++] = static_cast<char>('0' + q % 10);
    q /= 10;
  }
  if (decimals > 0) tmp[n++] = '.';
  if (q == 0 && keep_leading_zero) tmp[n++] = '0';
  while (q > 0) {
    tmp[n++] = static_cast<char>('0' + q % 10);
    q /= 10;
  }
  if (negative && std::llround(scaled) != 0) tmp[n++] = '-';
  if (n > width) return fail(field);
  for (int i = 0; i < width - n; ++i) dst[i] = ' ';
  for (int i = 0; i < n; ++i) dst[width - 1 - i] = tmp[i];
  return {};
}

// " 12345-3" form: sign, 5 mantissa digits, exponent sign and digit; fails with `field` when the
// exponent is beyond one digit.
Result<void, TleField> put_implied_exponent(char* dst, double v, TleField field) {
  dst[0] = v < 0 ? '-' : ' ';
  double a = std::fabs(v);
  if (a == 0.0 || std::llround(a * 1e14) == 0) {
    const char zero[] = "00000+0";
    for (int i = 0; i < 7; ++i) dst[1 + i] = zero[i];
    dst[0] = ' ';
    return {};
  }
  int exponent = static_cast<int>(std::floor(std::log10(a))) + 1;  // a = 0.m * 10^exponent
  std::int64_t mant = 0;
  for (int attempt = 0; attempt < 2; ++attempt) {
    const int shift = 5 - exponent;
    const double scaled = shift >= 0 ? a * exact_pow10(shift) : a / exact_pow10(-shift);
    mant = std::llround(scaled);
    if (mant >= 100000) {
      ++exponent;
      continue;
    }
    if (mant < 10000) {
      --exponent;
      continue;
    }
    break;
  }
  if (exponent < -9 || exponent > 9) return fail(field);
  for (int i = 5; i >= 1; --i) {
    dst[i] = static_cast<char>('0' + mant % 10);
    mant /= 10;
  }
  dst[6] = exponent < 0 ? '-' : '+';
  dst[7] = static_cast<char>('0' + (exponent < 0 ? -exponent : exponent));
  return {};
}

void put_uint_right(char* dst, int width, std::uint32_t v, bool zero_pad) {
  for (int i = width - 1; i >= 0; --i) {
    if (v == 0 && i != width - 1 && !zero_pad) dst[i] = ' ';
    else dst[i] = static_cast<char>('0' + v % 10);
    v /= 10;
  }
}

// "1998-067A" (OMM OBJECT_ID) -> "98067A"; other text is kept as written.
void tle_designator(const char* d, char out[8]) {
  for (int i = 0; i < 8; ++i) out[i] = ' ';
  std::size_t n = 0;
  while (n < kDesignatorCapacity && d[n] != '\0') ++n;
  if (n >= 9 && d[4] == '-' && is_digit(d[0]) && is_digit(d[1]) && is_digit(d[2]) &&
      is_digit(d[3])) {
    out[0] = d[2];
    out[1] = d[3];
    for (std::size_t i = 5; i < n && i - 5 + 2 < 8; ++i) out[i - 5 + 2] = d[i];
    for (int i = 0; i < 8; ++i)
      if (static_cast<unsigned char>(out[i]) < 0x20 || static_cast<unsigned char>(out[i]) > 0x7E)
        out[i] = '?';
    return;
  }
  // columns 10-17 hold printable ASCII only (the reader refuses anything else): '?' for the rest
  for (std::size_t i = 0; i < n && i < 8; ++i) {
    const auto c = static_cast<unsigned char>(d[i]);
    out[i] = c < 0x20 || c > 0x7E ? '?' : d[i];
  }
}

// An angle as TLE columns hold it, 0..360 deg: OMM allows any value (a negative mean anomaly,
// say); the same angle modulo 360 is the same orbit. Non-finite stays non-finite (refused).
double tle_angle_deg(double deg) {
  if (deg >= 0.0 && deg <= 360.0) return deg;
  const double r = __builtin_fmod(deg, 360.0);
  return r < 0.0 ? r + 360.0 : r;
}

}  // namespace

Result<TleLines, TleField> format_tle(const ElementSet& e) {
  TleLines out;
  char* a = out.line1;
  char* b = out.line2;
  for (int i = 0; i < 69; ++i) a[i] = b[i] = ' ';
  a[69] = b[69] = '\0';
  char cat[5];
  if (!format_alpha5(e.norad_id, cat)) return fail(TleField::kCatalogNumber);
  a[0] = '1';
  for (int i = 0; i < 5; ++i) a[2 + i] = cat[i];
  a[7] = e.classification == '\0' ? 'U' : e.classification;
  tle_designator(e.intl_designator, a + 9);
  {
    const CivilTime c = to_civil(e.epoch);
    if (c.year < 1957 || c.year > 2056) return fail(TleField::kEpochYear);
    const std::int64_t jan1 = days_from_civil(c.year, 1, 1);
    const std::int64_t us_in_year = e.epoch.utc_us - jan1 * kMicrosPerDay;
    std::int64_t day = us_in_year / kMicrosPerDay + 1;
    std::int64_t frac = ((us_in_year % kMicrosPerDay) + 432) / 864;  // units of 1e-8 day
    if (frac >= 100000000) {
      frac -= 100000000;
      ++day;
    }
    const std::int64_t yy = c.year % 100;
    a[18] = static_cast<char>('0' + yy / 10);
    a[19] = static_cast<char>('0' + yy % 10);
    a[20] = static_cast<char>('0' + day / 100);
    a[21] = static_cast<char>('0' + (day / 10) % 10);
    a[22] = static_cast<char>('0' + day % 10);
    a[23] = '.';
    for (int i = 31; i >= 24; --i) {
      a[i] = static_cast<char>('0' + frac % 10);
      frac /= 10;
    }
  }
  {
    // " .00007508": sign column then ".dddddddd" (no leading zero, as in the format).
    char tmp[10];
    if (auto r = put_fixed(tmp, 10, 8, e.mean_motion_dot_rev_day2, false, TleField::kMeanMotionDot);
        !r)
      return fail(r.error());
    // put_fixed right-aligns "-.00000223" or ".00007508"; the sign column stays blank for +.
    for (int i = 0; i < 10; ++i) a[33 + i] = tmp[i];
  }
  if (auto r = put_implied_exponent(a + 44, e.mean_motion_ddot_rev_day3, TleField::kMeanMotionDdot);
      !r)
    return fail(r.error());
  if (auto r = put_implied_exponent(a + 53, e.bstar_per_earth_radii, TleField::kBstar); !r)
    return fail(r.error());
  a[62] = static_cast<char>('0' + (e.ephemeris_type % 10));
  put_uint_right(a + 64, 4, e.element_set_no % 10000, false);
  a[68] = static_cast<char>('0' + tle_checksum(a, 68));

  b[0] = '2';
  for (int i = 0; i < 5; ++i) b[2 + i] = cat[i];
  if (!(e.inclination_deg >= 0.0 && e.inclination_deg <= 180.0))
    return fail(TleField::kInclination);
  if (auto r = put_fixed(b + 8, 8, 4, e.inclination_deg, true, TleField::kInclination); !r)
    return fail(r.error());
  if (auto r = put_fixed(b + 17, 8, 4, tle_angle_deg(e.raan_deg), true, TleField::kRaan); !r)
    return fail(r.error());
  if (!(e.eccentricity >= 0.0 && e.eccentricity < 1.0)) return fail(TleField::kEccentricity);
  {
    std::int64_t ecc = std::llround(e.eccentricity * 1e7);
    if (ecc >= 10000000) return fail(TleField::kEccentricity);
    for (int i = 32; i >= 26; --i) {
      b[i] = static_cast<char>('0' + ecc % 10);
      ecc /= 10;
    }
  }
  if (auto r = put_fixed(b + 34, 8, 4, tle_angle_deg(e.arg_perigee_deg), true,
                         TleField::kArgPerigee);
      !r)
    return fail(r.error());
  if (auto r = put_fixed(b + 43, 8, 4, tle_angle_deg(e.mean_anomaly_deg), true,
                         TleField::kMeanAnomaly);
      !r)
    return fail(r.error());
  if (auto r = put_fixed(b + 52, 11, 8, e.mean_motion_rev_day, true, TleField::kMeanMotion); !r)
    return fail(r.error());
  put_uint_right(b + 63, 5, e.rev_at_epoch % 100000, false);
  b[68] = static_cast<char>('0' + tle_checksum(b, 68));
  return out;
}

// ---- Reader ----------------------------------------------------------------------------------
TleReader::TleReader(const char* text, std::size_t len, const TleOptions& opt)
    : text_(text), len_(len), opt_(opt) {}

Result<std::string_view, TleReader::NoLine> TleReader::read_line() {
  if (has_pending_) {
    has_pending_ = false;
    line_no_ = pending_no_;
    return std::string_view(pending_, pending_len_);
  }
  while (pos_ < len_) {
    const char* b = text_ + pos_;
    std::size_t n = 0;
    while (pos_ + n < len_ && text_[pos_ + n] != '\n' && text_[pos_ + n] != '\r') ++n;
    pos_ += n;
    // One line end: LF, CRLF or CR.
    if (pos_ < len_ && text_[pos_] == '\r') {
      ++pos_;
      if (pos_ < len_ && text_[pos_] == '\n') ++pos_;
    } else if (pos_ < len_ && text_[pos_] == '\n') {
      ++pos_;
    }
    ++line_no_;
    std::size_t m = n;
    while (m > 0 && (b[m - 1] == ' ' || b[m - 1] == '\t')) --m;
    if (m == 0) continue;       // blank line
    if (b[0] == '#') continue;  // comment line (as in Vallado's SGP4-VER.TLE)
    return std::string_view(b, n);
  }
  return fail(NoLine::kEndOfText);
}

namespace {
bool looks_like_line(const char* s, std::size_t n, char digit) {
  return n >= 2 && s[0] == digit && s[1] == ' ';
}
}  // namespace

std::size_t describe(const TleReadError& e, char* out, std::size_t cap) {
  TextWriter w(out, cap);
  if (e.end) {
    w.put("end of the text");
    return w.size();
  }
  w.put("line ").put_uint(e.line).put(": ");
  const std::size_t n = w.size();
  if (n + 1 < cap) return n + describe(e.error, out + n, cap - n);
  return n;
}

Result<ElementSet, TleReadError> TleReader::next() {
  const auto stop = [](const TleError& e, std::uint32_t line) {
    return fail(TleReadError{false, line, e});
  };
  const char* a = nullptr;
  std::size_t an = 0;
  if (const auto l = read_line()) {
    a = l->data();
    an = l->size();
  } else {
    return fail(TleReadError{true, 0, {}});
  }
  const std::uint32_t first_no = line_no_;

  char name[kNameCapacity] = {};
  std::size_t name_nul_col = 0;  // 1-based column of a NUL byte in the name line, 0 if none
  if (!looks_like_line(a, an, '1')) {
    if (looks_like_line(a, an, '2')) {
      TleError e = make_error(TleErrorCode::kUnexpectedLine, TleField::kLineNumber, 2, kColLineNo,
                              a, an);
      e.expected = 1;
      return stop(e, first_no);
    }
    // A name line, optionally "0 NAME".
    const char* nm = a;
    std::size_t nn = an;
    if (nn >= 2 && nm[0] == '0' && nm[1] == ' ') {
      nm += 2;
      nn -= 2;
    }
    // A NUL would silently cut the name: the set is refused (after its lines are read, so
    // the error stands for the whole set).
    for (std::size_t i = 0; i < nn && name_nul_col == 0; ++i)
      if (nm[i] == '\0') name_nul_col = static_cast<std::size_t>(nm - a) + i + 1;
    trim_copy(nm, nn, name, kNameCapacity);
    if (const auto l = read_line()) {
      a = l->data();
      an = l->size();
    } else {
      return stop(make_error(TleErrorCode::kMissingLine2, TleField::kLine, 1, Span{1, 69}),
                  first_no);
    }
    if (!looks_like_line(a, an, '1')) {
      TleError e = make_error(TleErrorCode::kUnexpectedLine, TleField::kLineNumber, 1, kColLineNo,
                              a, an);
      e.expected = 1;
      // Let this line start the next attempt (it may be the next set's name).
      pending_ = a;
      pending_len_ = an;
      pending_no_ = line_no_;
      has_pending_ = true;
      return stop(e, line_no_);
    }
  }
  const std::uint32_t l1_no = line_no_;
  const char* b = nullptr;
  std::size_t bn = 0;
  if (const auto l = read_line()) {
    b = l->data();
    bn = l->size();
  } else {
    return stop(make_error(TleErrorCode::kMissingLine2, TleField::kLine, 1, Span{1, 69}), l1_no);
  }
  const std::uint32_t l2_no = line_no_;
  if (!looks_like_line(b, bn, '2')) {
    TleError e = make_error(TleErrorCode::kUnexpectedLine, TleField::kLineNumber, 2, kColLineNo, b,
                            bn);
    e.expected = 2;
    pending_ = b;
    pending_len_ = bn;
    pending_no_ = l2_no;
    has_pending_ = true;
    return stop(e, l2_no);
  }
  auto r = parse_tle(a, an, b, bn, opt_);
  if (!r) return stop(r.error(), r.error().line == 2 ? l2_no : l1_no);
  if (name_nul_col != 0) {
    const auto c8 = static_cast<std::uint8_t>(name_nul_col < 255 ? name_nul_col : 255);
    TleError e = make_error(TleErrorCode::kBadCharacter, TleField::kName, 0, Span{c8, c8});
    e.actual = 0;
    return stop(e, first_no);
  }
  for (std::size_t i = 0; i < kNameCapacity; ++i) r->name[i] = name[i];
  return *r;
}

}  // namespace lazo
