#include <fmt/format.h>

#include <cstdio>

#include "cli.hpp"
#include "lazo/host/io/errors.hpp"

namespace lazo::cli {

bool in_range(double v, const Range& r) {
  const bool above_lo = r.lo_open ? v > r.lo : v >= r.lo;
  const bool below_hi = r.hi_open ? v < r.hi : v <= r.hi;
  return (above_lo && below_hi) || (r.zero_too && v == 0);  // false for NaN
}

void refuse_out_of_range(const std::string& option, const std::string& value, const Range& r) {
  if (r.message != nullptr)
    throw host::InputError(fmt::format(fmt::runtime(r.message), option, value, r.lo, r.hi));
  const std::string range = r.lo_open ? fmt::format("({}, {}]", r.lo, r.hi)
                                      : fmt::format("{}..{}", r.lo, r.hi);
  throw host::InputError(fmt::format("{}: {} is outside {}{}", option, value, range, r.unit));
}

std::string number_text(double v) { return fmt::format("{}", v); }
std::string number_text(std::int64_t v) { return fmt::format("{}", v); }

void use_big_stdout_buffer() {
  static char buffer[1 << 16];
  std::setvbuf(stdout, buffer, _IOFBF, sizeof buffer);
}

}  // namespace lazo::cli
