#include "lazo/base/text.hpp"

#include <cmath>

namespace lazo {

TextWriter& TextWriter::put(char c) {
  if (len_ + 1 < cap_) {
    buf_[len_++] = c;
    buf_[len_] = '\0';
  } else {
    truncated_ = true;
  }
  return *this;
}

TextWriter& TextWriter::put(const char* s) {
  while (s != nullptr && *s != '\0') put(*s++);
  return *this;
}

TextWriter& TextWriter::put(const char* s, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) put(s[i]);
  return *this;
}

TextWriter& TextWriter::put_uint(std::uint64_t v) {
  char tmp[20];
  int k = 0;
  do {
    tmp[k++] = static_cast<char>('0' + v % 10);
    v /= 10;
  } while (v != 0);
  while (k > 0) put(tmp[--k]);
  return *this;
}

TextWriter& TextWriter::put_int(std::int64_t v) {
  if (v < 0) {
    put('-');
    return put_uint(static_cast<std::uint64_t>(-(v + 1)) + 1u);
  }
  return put_uint(static_cast<std::uint64_t>(v));
}

TextWriter& TextWriter::put_fixed(double v, int decimals) {
  if (std::isnan(v)) return put("nan");
  if (std::isinf(v)) return put(v < 0 ? "-inf" : "inf");
  if (v < 0) {
    put('-');
    v = -v;
  }
  if (v >= 9.0e15) return put(">9e15");
  // More digits than a uint64 of the scaled value holds are not a message's business.
  if (decimals < 0) decimals = 0;
  if (decimals > 15) decimals = 15;
  double scale = 1.0;
  for (int i = 0; i < decimals; ++i) scale *= 10.0;
  const double scaled = std::nearbyint(v * scale);
  const auto whole = static_cast<std::uint64_t>(std::floor(scaled / scale));
  auto frac = static_cast<std::uint64_t>(scaled - static_cast<double>(whole) * scale);
  put_uint(whole);
  if (decimals > 0) {
    put('.');
    char digits[15];
    for (int i = decimals - 1; i >= 0; --i) {
      digits[i] = static_cast<char>('0' + frac % 10);
      frac /= 10;
    }
    put(digits, static_cast<std::size_t>(decimals));
  }
  return *this;
}

double exact_pow10(int k) {
  constexpr double kPow10[23] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                 1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
  return (k >= 0 && k <= 22) ? kPow10[k] : 0.0;
}

const char* to_string(DecimalError e) {
  switch (e) {
    case DecimalError::kEmpty: return "no number";
    case DecimalError::kSyntax: return "not a plain decimal number";
    case DecimalError::kTooManyDigits: return "more than 15 significant digits";
    case DecimalError::kExponentRange: return "decimal exponent beyond +-22";
  }
  return "unknown decimal error";
}

Result<double, DecimalError> parse_decimal(const char* s, std::size_t n, int extra_exp10) {
  constexpr auto kSyntax = DecimalError::kSyntax;
  std::size_t b = 0, e = n;
  while (b < e && s[b] == ' ') ++b;
  while (e > b && s[e - 1] == ' ') --e;
  if (b == e) return fail(DecimalError::kEmpty);
  bool negative = false;
  if (s[b] == '+' || s[b] == '-') {
    negative = s[b] == '-';
    ++b;
  }
  std::uint64_t mantissa = 0;
  int significant = 0;
  int frac_digits = 0;
  bool seen_dot = false;
  bool seen_digit = false;
  for (std::size_t i = b; i < e; ++i) {
    const char c = s[i];
    if (c == '.') {
      if (seen_dot) return fail(kSyntax);
      seen_dot = true;
      continue;
    }
    if (c < '0' || c > '9') return fail(kSyntax);
    seen_digit = true;
    if (mantissa == 0 && c == '0') {
      if (seen_dot) ++frac_digits;
      continue;  // leading zeros are not significant
    }
    if (++significant > 15) return fail(DecimalError::kTooManyDigits);
    mantissa = mantissa * 10 + static_cast<std::uint64_t>(c - '0');
    if (seen_dot) ++frac_digits;
  }
  if (!seen_digit) return fail(kSyntax);
  const int exp10 = extra_exp10 - frac_digits;
  double v = static_cast<double>(mantissa);  // exact: < 10^15 < 2^53
  if (mantissa != 0) {
    if (exp10 > 22 || exp10 < -22) return fail(DecimalError::kExponentRange);
    v = exp10 >= 0 ? v * exact_pow10(exp10) : v / exact_pow10(-exp10);
  }
  return negative ? -v : v;
}

}  // namespace lazo
