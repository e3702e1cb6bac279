#include "lazo/time/instant.hpp"

#include <cmath>

#include "lazo/base/text.hpp"

namespace lazo {
namespace {

// TAI - UTC since 1972-01-01 (IERS Bulletin C). Each row: the Unix day (days since
// 1970-01-01) from which the offset holds, and the offset in seconds.
struct LeapRow {
  std::int32_t unix_day;
  std::int32_t tai_minus_utc_s;
};
constexpr std::int64_t day_of(int y, int m, int d) { return days_from_civil(y, m, d); }
constexpr LeapRow kLeapTable[] = {
    {static_cast<std::int32_t>(day_of(1972, 1, 1)), 10},
    {static_cast<std::int32_t>(day_of(1972, 7, 1)), 11},
    {static_cast<std::int32_t>(day_of(1973, 1, 1)), 12},
    {static_cast<std::int32_t>(day_of(1974, 1, 1)), 13},
    {static_cast<std::int32_t>(day_of(1975, 1, 1)), 14},
    {static_cast<std::int32_t>(day_of(1976, 1, 1)), 15},
    {static_cast<std::int32_t>(day_of(1977, 1, 1)), 16},
    {static_cast<std::int32_t>(day_of(1978, 1, 1)), 17},
    {static_cast<std::int32_t>(day_of(1979, 1, 1)), 18},
    {static_cast<std::int32_t>(day_of(1980, 1, 1)), 19},
    {static_cast<std::int32_t>(day_of(1981, 7, 1)), 20},
    {static_cast<std::int32_t>(day_of(1982, 7, 1)), 21},
    {static_cast<std::int32_t>(day_of(1983, 7, 1)), 22},
    {static_cast<std::int32_t>(day_of(1985, 7, 1)), 23},
    {static_cast<std::int32_t>(day_of(1988, 1, 1)), 24},
    {static_cast<std::int32_t>(day_of(1990, 1, 1)), 25},
    {static_cast<std::int32_t>(day_of(1991, 1, 1)), 26},
    {static_cast<std::int32_t>(day_of(1992, 7, 1)), 27},
    {static_cast<std::int32_t>(day_of(1993, 7, 1)), 28},
    {static_cast<std::int32_t>(day_of(1994, 7, 1)), 29},
    {static_cast<std::int32_t>(day_of(1996, 1, 1)), 30},
    {static_cast<std::int32_t>(day_of(1997, 7, 1)), 31},
    {static_cast<std::int32_t>(day_of(1999, 1, 1)), 32},
    {static_cast<std::int32_t>(day_of(2006, 1, 1)), 33},
    {static_cast<std::int32_t>(day_of(2009, 1, 1)), 34},
    {static_cast<std::int32_t>(day_of(2012, 7, 1)), 35},
    {static_cast<std::int32_t>(day_of(2015, 7, 1)), 36},
    {static_cast<std::int32_t>(day_of(2017, 1, 1)), 37},
};

constexpr std::int64_t floor_div(std::int64_t a, std::int64_t b) {
  const std::int64_t q = a / b;
  return (a % b != 0 && ((a < 0) != (b < 0))) ? q - 1 : q;
}

constexpr bool is_digit(char c) { return c >= '0' && c <= '9'; }

// The trimmed text being parsed: s[0, len), columns counted from s.
struct IsoText {
  const char* s;
  std::size_t len;
  [[nodiscard]] bool at(std::size_t p, char c) const { return p < len && s[p] == c; }
};

// An error at offset col0 of the text (TimeParseError's columns are 1-based).
Unexpected<TimeParseError> stop(TimeError e, std::size_t col0) {
  return fail(TimeParseError{e, static_cast<std::uint16_t>(col0 + 1)});
}

// Exactly n digits at pos; kSyntax at pos if any is not a digit or the text ends.
Result<std::int32_t, TimeParseError> read_digits(IsoText t, std::size_t pos, int n) {
  if (pos + static_cast<std::size_t>(n) > t.len) return stop(TimeError::kSyntax, pos);
  std::int32_t v = 0;
  for (int i = 0; i < n; ++i) {
    const char c = t.s[pos + static_cast<std::size_t>(i)];
    if (!is_digit(c)) return stop(TimeError::kSyntax, pos);
    v = v * 10 + (c - '0');
  }
  return v;
}

// The parts of an ISO-8601 text as read, each with the offset just after it. The ranges of
// the month, day and time fields are checked once the whole text has been read (a syntax error
// later in the text is the one reported), at the columns kept here (0-based).
struct IsoDate {
  std::int32_t year;
  std::int32_t month;
  std::int32_t day;
  std::int32_t day_of_year;  // > 0 for the YYYY-DDD form (month and day then unused)
  std::size_t month_col;
  std::size_t day_col;
  std::size_t end;
};
struct IsoTime {
  std::int32_t hour;
  std::int32_t minute;
  std::int32_t second;
  std::int32_t micro;
  std::size_t hour_col;
  std::size_t min_col;
  std::size_t sec_col;
  std::size_t end;
};
struct IsoFraction {
  std::int32_t micro;
  std::size_t end;
};
struct IsoZone {
  std::int64_t offset_s;
  std::size_t end;
};

// Two 2-digit fields joined by `sep` from p (MM-DD, HH:MM): their values, the offset of the
// second and the offset after it.
struct IsoPair {
  std::int32_t first;
  std::int32_t second;
  std::size_t second_col;
  std::size_t end;
};
Result<IsoPair, TimeParseError> read_pair(IsoText t, std::size_t p, char sep) {
  const auto first = read_digits(t, p, 2);
  if (!first) return fail(first.error());
  p += 2;
  if (!t.at(p, sep)) return stop(TimeError::kSyntax, p);
  ++p;
  const auto second = read_digits(t, p, 2);
  if (!second) return fail(second.error());
  return IsoPair{*first, *second, p, p + 2};
}

// [+-]YYYY[YY]-MM-DD or [+-]YYYY[YY]-DDD from p. The day of year's range is checked here.
Result<IsoDate, TimeParseError> read_date(IsoText t, std::size_t p) {
  const bool signed_year = t.at(p, '+') || t.at(p, '-');
  const bool negative_year = t.at(p, '-');
  if (signed_year) ++p;
  // Four digits; with a sign (ISO 8601's expanded years, as format_iso8601 writes the years
  // outside 0..9999) four to six.
  std::size_t year_digits = 4;
  if (signed_year)
    while (year_digits < 6 && p + year_digits < t.len && is_digit(t.s[p + year_digits]))
      ++year_digits;
  const auto year = read_digits(t, p, static_cast<int>(year_digits));
  if (!year) return fail(year.error());
  IsoDate d{};
  d.year = negative_year ? -*year : *year;
  p += year_digits;
  if (!t.at(p, '-')) return stop(TimeError::kSyntax, p);
  ++p;
  std::size_t ndigits = 0;
  while (p + ndigits < t.len && is_digit(t.s[p + ndigits])) ++ndigits;
  d.month_col = p;
  d.day_col = p;
  if (ndigits == 3) {                       // YYYY-DDD
    d.day_of_year = *read_digits(t, p, 3);  // the three digits counted above
    if (d.day_of_year < 1 || d.day_of_year > (is_leap_year(d.year) ? 366 : 365))
      return stop(TimeError::kFieldRange, p);
    d.end = p + 3;
    return d;
  }
  const auto month_day = read_pair(t, p, '-');  // YYYY-MM-DD
  if (!month_day) return fail(month_day.error());
  d.month = month_day->first;
  d.day = month_day->second;
  d.day_col = month_day->second_col;
  d.end = month_day->end;
  return d;
}

// The fraction of a second from p (after its '.' or ','): 1 to 6 digits, in microseconds.
Result<IsoFraction, TimeParseError> read_fraction(IsoText t, std::size_t p) {
  std::int32_t frac = 0;
  int nd = 0;
  while (p < t.len && is_digit(t.s[p])) {
    if (nd == 6) return stop(TimeError::kTooManyDigits, p);
    frac = frac * 10 + (t.s[p] - '0');
    ++nd;
    ++p;
  }
  if (nd == 0) return stop(TimeError::kSyntax, p);
  for (int k = nd; k < 6; ++k) frac *= 10;
  return IsoFraction{frac, p};
}

// HH:MM[:SS[.f]] from p (after the date's 'T' or ' ').
Result<IsoTime, TimeParseError> read_time(IsoText t, std::size_t p) {
  IsoTime tm{};
  tm.hour_col = p;
  const auto hour_minute = read_pair(t, p, ':');
  if (!hour_minute) return fail(hour_minute.error());
  tm.hour = hour_minute->first;
  tm.minute = hour_minute->second;
  tm.min_col = hour_minute->second_col;
  p = hour_minute->end;
  tm.sec_col = p;
  if (t.at(p, ':')) {
    ++p;
    tm.sec_col = p;
    const auto second = read_digits(t, p, 2);
    if (!second) return fail(second.error());
    tm.second = *second;
    p += 2;
    if (t.at(p, '.') || t.at(p, ',')) {
      const auto fraction = read_fraction(t, p + 1);
      if (!fraction) return fail(fraction.error());
      tm.micro = fraction->micro;
      p = fraction->end;
    }
  }
  tm.end = p;
  return tm;
}

// The zone designator from p: Z, +HH:MM or -HH:MM (the colon optional), or none (UTC).
Result<IsoZone, TimeParseError> read_zone(IsoText t, std::size_t p) {
  if (t.at(p, 'Z') || t.at(p, 'z')) return IsoZone{0, p + 1};
  if (!t.at(p, '+') && !t.at(p, '-')) return IsoZone{0, p};
  const bool neg = t.at(p, '-');
  ++p;
  const auto zh = read_digits(t, p, 2);
  if (!zh) return fail(zh.error());
  p += 2;
  if (t.at(p, ':')) ++p;
  const auto zm = read_digits(t, p, 2);
  if (!zm) return fail(zm.error());
  // A range error points two characters before the minutes (with the colon: the hours' second
  // digit).
  if (*zh > 23 || *zm > 59) return stop(TimeError::kFieldRange, p - 2);
  return IsoZone{(neg ? -1 : 1) * (*zh * 3600 + *zm * 60), p + 2};
}

// The date and time, their ranges checked, at the zone's offset from UTC.
Result<Instant, TimeParseError> to_instant(const IsoDate& d, const IsoTime& tm,
                                           std::int64_t zone_offset_s) {
  CivilTime c;
  c.year = d.year;
  if (d.day_of_year == 0) {
    if (d.month < 1 || d.month > 12) return stop(TimeError::kFieldRange, d.month_col);
    if (d.day < 1 || d.day > days_in_month(d.year, d.month))
      return stop(TimeError::kFieldRange, d.day_col);
    c.month = d.month;
    c.day = d.day;
  }
  if (tm.hour > 23) return stop(TimeError::kFieldRange, tm.hour_col);
  if (tm.minute > 59) return stop(TimeError::kFieldRange, tm.min_col);
  if (tm.second == 60) return stop(TimeError::kLeapSecond, tm.sec_col);
  if (tm.second > 59) return stop(TimeError::kFieldRange, tm.sec_col);
  c.hour = tm.hour;
  c.minute = tm.minute;
  c.second = tm.second;
  c.micro = tm.micro;
  auto t = from_civil(c);
  if (!t) return stop(t.error().code, 0);
  const std::int64_t doy_shift_us = d.day_of_year > 0 ? (d.day_of_year - 1) * kMicrosPerDay : 0;
  return Instant{t->utc_us + doy_shift_us - zone_offset_s * kMicrosPerSecond};
}

void put2(char* p, std::int32_t v) {
  p[0] = static_cast<char>('0' + v / 10);
  p[1] = static_cast<char>('0' + v % 10);
}

}  // namespace

Instant instant_after_minutes(Instant epoch, double tsince_min) {
  return Instant{epoch.utc_us + static_cast<std::int64_t>(std::llround(tsince_min * 60e6))};
}

CivilTime to_civil(Instant t) {
  const std::int64_t days = floor_div(t.utc_us, kMicrosPerDay);
  // The remainder from %, not t - days * day: that product overflows int64 for the Instants
  // of the first day below INT64_MIN + 1 day (found by fuzz_cli_plan_info, a plan's start time).
  std::int64_t rem = t.utc_us % kMicrosPerDay;
  if (rem < 0) rem += kMicrosPerDay;
  // civil_from_days (H. Hinnant's algorithm, public domain description)
  const std::int64_t z = days + 719468;
  const std::int64_t era = floor_div(z, 146097);
  const std::int64_t doe = z - era * 146097;
  const std::int64_t yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  const std::int64_t doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
  const std::int64_t mp = (5 * doy + 2) / 153;
  const std::int64_t d = doy - (153 * mp + 2) / 5 + 1;
  const std::int64_t m = mp < 10 ? mp + 3 : mp - 9;
  const std::int64_t y = yoe + era * 400 + (m <= 2 ? 1 : 0);
  CivilTime c;
  c.year = static_cast<std::int32_t>(y);
  c.month = static_cast<std::int32_t>(m);
  c.day = static_cast<std::int32_t>(d);
  c.hour = static_cast<std::int32_t>(rem / (3600 * kMicrosPerSecond));
  rem -= c.hour * 3600 * kMicrosPerSecond;
  c.minute = static_cast<std::int32_t>(rem / kMicrosPerMinute);
  rem -= c.minute * kMicrosPerMinute;
  c.second = static_cast<std::int32_t>(rem / kMicrosPerSecond);
  c.micro = static_cast<std::int32_t>(rem - c.second * kMicrosPerSecond);
  return c;
}

Result<Instant, TimeParseError> from_civil(const CivilTime& c) {
  if (c.year < -200000 || c.year > 200000) return fail(TimeParseError{TimeError::kOverflow, 1});
  if (c.month < 1 || c.month > 12) return fail(TimeParseError{TimeError::kFieldRange, 6});
  if (c.day < 1 || c.day > days_in_month(c.year, c.month))
    return fail(TimeParseError{TimeError::kFieldRange, 9});
  if (c.hour < 0 || c.hour > 23) return fail(TimeParseError{TimeError::kFieldRange, 12});
  if (c.minute < 0 || c.minute > 59) return fail(TimeParseError{TimeError::kFieldRange, 15});
  if (c.second == 60) return fail(TimeParseError{TimeError::kLeapSecond, 18});
  if (c.second < 0 || c.second > 59) return fail(TimeParseError{TimeError::kFieldRange, 18});
  if (c.micro < 0 || c.micro > 999999) return fail(TimeParseError{TimeError::kFieldRange, 21});
  const std::int64_t days = days_from_civil(c.year, c.month, c.day);
  const std::int64_t secs = days * 86400 + c.hour * 3600 + c.minute * 60 + c.second;
  return Instant{secs * kMicrosPerSecond + c.micro};
}

const char* to_string(TimeError e) {
  switch (e) {
    case TimeError::kOk: return "ok";
    case TimeError::kSyntax: return "expected an ISO-8601 time like 2022-08-22T19:39:57.824Z";
    case TimeError::kFieldRange: return "field out of range";
    case TimeError::kLeapSecond: return "leap second 23:59:60 is not representable";
    case TimeError::kTooManyDigits: return "more than 6 fractional digits";
    case TimeError::kOverflow: return "year out of range";
  }
  return "unknown time error";
}

std::size_t describe(const TimeParseError& e, char* out, std::size_t cap) {
  TextWriter w(out, cap);
  w.put(to_string(e.code)).put(" at column ").put_uint(e.column);
  return w.size();
}

Result<Instant, TimeParseError> parse_iso8601(const char* s, std::size_t len) {
  // Trim surrounding blanks; columns in errors refer to the untrimmed text.
  const std::string_view body = trim(std::string_view(s, len));
  const std::size_t p = body.empty() ? 0 : static_cast<std::size_t>(body.data() - s);
  const IsoText text{s, p + body.size()};
  const auto date = read_date(text, p);
  if (!date) return fail(date.error());
  IsoTime time{};
  std::int64_t zone_offset_s = 0;
  const std::size_t q = date->end;
  if (q < text.len) {
    if (!text.at(q, 'T') && !text.at(q, 't') && !text.at(q, ' '))
      return stop(TimeError::kSyntax, q);
    const auto tm = read_time(text, q + 1);
    if (!tm) return fail(tm.error());
    const auto zone = read_zone(text, tm->end);
    if (!zone) return fail(zone.error());
    if (zone->end != text.len) return stop(TimeError::kSyntax, zone->end);
    time = *tm;
    zone_offset_s = zone->offset_s;
  }
  return to_instant(*date, time, zone_offset_s);
}

std::size_t format_iso8601(Instant t, int digits, char* out, std::size_t cap) {
  const CivilTime c = to_civil(t);
  // Year: 4 digits for 0..9999, else sign + digits.
  char buf[kIsoBufferSize];
  std::size_t n = 0;
  std::int64_t y = c.year;
  if (y < 0 || y > 9999) {
    buf[n++] = y < 0 ? '-' : '+';
    if (y < 0) y = -y;
    char tmp[8];
    int k = 0;
    while (y > 0 || k < 4) {
      tmp[k++] = static_cast<char>('0' + y % 10);
      y /= 10;
    }
    while (k > 0) buf[n++] = tmp[--k];
  } else {
    buf[n++] = static_cast<char>('0' + y / 1000);
    buf[n++] = static_cast<char>('0' + (y / 100) % 10);
    buf[n++] = static_cast<char>('0' + (y / 10) % 10);
    buf[n++] = static_cast<char>('0' + y % 10);
  }
  buf[n++] = '-';
  put2(buf + n, c.month);
  n += 2;
  buf[n++] = '-';
  put2(buf + n, c.day);
  n += 2;
  buf[n++] = 'T';
  put2(buf + n, c.hour);
  n += 2;
  buf[n++] = ':';
  put2(buf + n, c.minute);
  n += 2;
  buf[n++] = ':';
  put2(buf + n, c.second);
  n += 2;
  if (digits == 3 || digits == 6) {
    buf[n++] = '.';
    std::int32_t f = digits == 3 ? c.micro / 1000 : c.micro;
    char tmp[6];
    for (int k = digits - 1; k >= 0; --k) {
      tmp[k] = static_cast<char>('0' + f % 10);
      f /= 10;
    }
    for (int k = 0; k < digits; ++k) buf[n++] = tmp[k];
  }
  buf[n++] = 'Z';
  if (n + 1 > cap) return 0;
  for (std::size_t i = 0; i < n; ++i) out[i] = buf[i];
  out[n] = '\0';
  return n;
}

TextWriter& put_iso8601(TextWriter& w, Instant t, int digits) {
  char buf[kIsoBufferSize];
  const std::size_t n = format_iso8601(t, digits, buf, sizeof buf);
  return w.put(buf, n);
}

std::int32_t tai_minus_utc_s(Instant t) {
  const std::int64_t day = floor_div(t.utc_us, kMicrosPerDay);
  std::int32_t offset = 10;  // before 1972 the offset was not a whole number: approximation
  for (const LeapRow& row : kLeapTable) {
    if (day >= row.unix_day) offset = row.tai_minus_utc_s;
    else break;
  }
  return offset;
}

double tt_minus_utc_s(Instant t) { return static_cast<double>(tai_minus_utc_s(t)) + kTtMinusTaiS; }

namespace {
// Whole days since the Unix epoch and the microseconds into the day (0 .. 1 day), both
// exact in integers. The remainder from %, not us - days * day: that product overflows int64
// in the first day above INT64_MIN (as in to_civil).
struct DaySplit {
  std::int64_t days;
  std::int64_t rem_us;
};
DaySplit split_days(std::int64_t us) {
  DaySplit d{floor_div(us, kMicrosPerDay), us % kMicrosPerDay};
  if (d.rem_us < 0) d.rem_us += kMicrosPerDay;
  return d;
}
JulianDate jd_from_days(std::int64_t days, std::int64_t rem_us) {
  return JulianDate{kJulianDateUnixEpoch + static_cast<double>(days),
                    static_cast<double>(rem_us) / static_cast<double>(kMicrosPerDay)};
}
JulianDate jd_from_us(std::int64_t us) {
  const DaySplit d = split_days(us);
  return jd_from_days(d.days, d.rem_us);
}
}  // namespace

JulianDate julian_date_utc(Instant t) { return jd_from_us(t.utc_us); }

JulianDate julian_date_ut1(Instant t, double dut1_s) {
  JulianDate jd = jd_from_us(t.utc_us);
  jd.fraction += dut1_s / 86400.0;
  if (jd.fraction < 0) {
    jd.fraction += 1.0;
    jd.whole -= 1.0;
  }
  if (jd.fraction >= 1) {
    jd.fraction -= 1.0;
    jd.whole += 1.0;
  }
  return jd;
}

JulianDate julian_date_tt(Instant t) {
  // TT - UTC = 32.184 + leap seconds; 32.184 s = 32,184,000 us exactly. Added to the time of
  // day, not to utc_us (which overflows int64 in the last minute before INT64_MAX): the same
  // days and remainder as jd_from_us(utc_us + offset) wherever that sum exists.
  const std::int64_t offset_us = static_cast<std::int64_t>(tai_minus_utc_s(t)) * kMicrosPerSecond +
                                 32'184'000;
  DaySplit d = split_days(t.utc_us);
  d.rem_us += offset_us;  // 0 .. 1 day + 70 s
  if (d.rem_us >= kMicrosPerDay) {
    d.rem_us -= kMicrosPerDay;
    ++d.days;
  }
  return jd_from_days(d.days, d.rem_us);
}

}  // namespace lazo
