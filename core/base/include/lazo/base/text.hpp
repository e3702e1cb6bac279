// Allocation-free text helpers for the core: a bounded writer for messages and exact
// decimal parsing (correctly rounded for the short fixed-column fields of TLEs).
#pragma once

#include <cstddef>
#include <cstdint>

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
// extra_exp10 scales the value by 10^extra_exp10. Returns false on any other text.
[[nodiscard]] bool parse_decimal(const char* s, std::size_t n, int extra_exp10, double* out);

// Exact 10^k for 0 <= k <= 22 as a double.
double exact_pow10(int k);

}  // namespace lazo
