// core parse_decimal (the exact fixed-column number reader) against strtod as the oracle:
// whenever it accepts a text, the value must be the correctly rounded double of that decimal
// (scaled by 10^extra) bit for bit, and it must accept only "[+-]digits[.digits]" with blanks
// around. Input: byte 0 gives extra_exp10 in -32..31, the rest is the text.
#include <cstdlib>
#include <string>

#include "fuzz.hpp"
#include "lazo/base/text.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0 || size > 256) return 0;
  const int extra = static_cast<int>(data[0] % 64) - 32;
  const char* s = reinterpret_cast<const char*>(data + 1);
  const std::size_t n = size - 1;
  const auto parsed = lazo::parse_decimal(s, n, extra);
  if (!parsed) return 0;
  const double v = *parsed;
  // The shape it promises: blanks, optional sign, digits with at most one '.', blanks.
  std::string body;
  std::size_t b = 0, e = n;
  while (b < e && s[b] == ' ') ++b;
  while (e > b && s[e - 1] == ' ') --e;
  bool digit = false;
  int dots = 0;
  for (std::size_t i = b; i < e; ++i) {
    const char c = s[i];
    const bool sign_ok = i == b && (c == '+' || c == '-');
    FUZZ_CHECK(sign_ok || c == '.' || (c >= '0' && c <= '9'));
    dots += c == '.';
    digit = digit || (c >= '0' && c <= '9');
    body.push_back(c);
  }
  FUZZ_CHECK(digit && dots <= 1);
  body += "e" + std::to_string(extra);
  const double oracle = std::strtod(body.c_str(), nullptr);
  FUZZ_CHECK(lazo::fuzz::same_bits(v, oracle));
  return 0;
}
