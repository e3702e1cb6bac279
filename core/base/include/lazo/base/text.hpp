// Allocation-free text helpers for the core: a bounded writer for messages, exact decimal
// parsing (correctly rounded for the short fixed-column fields of TLEs), and the blank trimming
// and ASCII case folding every text reader (core and host) shares.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "lazo/base/result.hpp"

namespace lazo {

// Appends into a caller buffer, always NUL-terminated, silently truncating at capacity.
class TextWriter {
 public:
  TextWriter(char* buf, std::size_t cap) : buf_(buf), cap_(cap) {
    if (cap_ > 0) buf_[0] = '\0';
  }
  TextWriter& put(char c);
  TextWriter& put(const char* s);
  TextWriter& put(const char* s, std::size_t n);
  TextWriter& put_uint(std::uint64_t v);
  TextWriter& put_int(std::int64_t v);
  // v rounded to `decimals` fractional digits ("-12.3400"); "nan", "inf", "-inf" as words and
  // ">9e15" beyond the range a fixed-point line of a message is meant for.
  TextWriter& put_fixed(double v, int decimals);
  [[nodiscard]] std::size_t size() const { return len_; }
  [[nodiscard]] bool truncated() const { return truncated_; }

 private:
  char* buf_;
  std::size_t cap_;
  std::size_t len_ = 0;
  bool truncated_ = false;
};

// Parses a plain decimal number "[+-]digits[.digits]" (blanks around it allowed) exactly:
// the result is the double nearest to the decimal value when it has at most 15 significant
// digits and |exponent| <= 22 (Clinger's fast path), which covers every TLE field.
// extra_exp10 scales the value by 10^extra_exp10. Any other text is a DecimalError.
enum class DecimalError : std::uint8_t {
  kEmpty,          // only blanks
  kSyntax,         // not "[+-]digits[.digits]"
  kTooManyDigits,  // more than 15 significant digits
  kExponentRange,  // the scale 10^k with |k| > 22
};
const char* to_string(DecimalError e);
Result<double, DecimalError> parse_decimal(const char* s, std::size_t n, int extra_exp10);

// Exact 10^k for 0 <= k <= 22 as a double.
double exact_pow10(int k);

// The blanks trim() removes: space, tab and the line-end characters CR and LF.
constexpr bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }

// s without its leading and trailing blanks (a view into the same characters).
constexpr std::string_view trim(std::string_view s) {
  while (!s.empty() && is_blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_blank(s.back())) s.remove_suffix(1);
  return s;
}

// ASCII letters folded to lower case; every other byte unchanged (no locale).
constexpr char ascii_lower(char c) {
  return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c;
}

constexpr char ascii_upper(char c) {
  return (c >= 'a' && c <= 'z') ? static_cast<char>(c - 'a' + 'A') : c;
}

// Equal but for the case of ASCII letters.
constexpr bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (ascii_lower(a[i]) != ascii_lower(b[i])) return false;
  }
  return true;
}

}  // namespace lazo
