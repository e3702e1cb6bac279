#include "lazo/host/io/decimal_format.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <string>

#include "lazo/host/io/errors.hpp"

namespace lazo::host {
namespace {

constexpr char kDigitPairs[] =
    "00010203040506070809101112131415161718192021222324252627282930313233343536373839"
    "40414243444546474849505152535455565758596061626364656667686970717273747576777879"
    "8081828384858687888990919293949596979899";

__extension__ typedef unsigned __int128 U128;  // GCC/Clang: exact 128-bit products

constexpr std::uint64_t kPow10u64[] = {1ULL,
                                       10ULL,
                                       100ULL,
                                       1000ULL,
                                       10000ULL,
                                       100000ULL,
                                       1000000ULL,
                                       10000000ULL,
                                       100000000ULL,
                                       1000000000ULL,
                                       10000000000ULL,
                                       100000000000ULL,
                                       1000000000000ULL,
                                       10000000000000ULL,
                                       100000000000000ULL,
                                       1000000000000000ULL,
                                       10000000000000000ULL,
                                       100000000000000000ULL,
                                       1000000000000000000ULL,
                                       10000000000000000000ULL};

inline void put2(char* p, std::uint64_t two_digits) {
  std::memcpy(p, kDigitPairs + two_digits * 2, 2);
}

// Exactly `width` digits of u (zero-padded; u < 10^width) at p, two at a time from the end.
template <int W>
inline void put_padded(char* p, std::uint64_t u) {
  if constexpr (W >= 2) {
    put2(p + W - 2, u % 100);
    put_padded<W - 2>(p, u / 100);
  } else if constexpr (W == 1) {
    p[0] = static_cast<char>('0' + u);
  }
}

// The decimal digits of u (no sign) at p; returns the end. The magnitudes of look angles,
// ranges and instants are written without a loop.
inline char* put_unsigned(char* p, std::uint64_t u) {
  if (u < 10) {
    p[0] = static_cast<char>('0' + u);
    return p + 1;
  }
  if (u < 100) {
    put2(p, u);
    return p + 2;
  }
  if (u < 1000) {
    put_padded<3>(p, u);
    return p + 3;
  }
  if (u < 10000) {
    put_padded<4>(p, u);
    return p + 4;
  }
  if (u < 100000) {
    put_padded<5>(p, u);
    return p + 5;
  }
  int n = 6;
  while (n < 20 && u >= kPow10u64[n]) ++n;
  char* q = p + n;
  while (u >= 100) {
    q -= 2;
    put2(q, u % 100);
    u /= 100;
  }
  if (u >= 10) put2(q - 2, u);
  else q[-1] = static_cast<char>('0' + u);
  return p + n;
}

// q / 10^D and its D decimals, D a constant (the divisions become multiplications).
template <int D>
char* put_scaled(char* p, std::uint64_t q) {
  constexpr std::uint64_t scale = kPow10u64[D];
  p = put_unsigned(p, q / scale);
  if constexpr (D > 0) {
    *p++ = '.';
    put_padded<D>(p, q % scale);
    p += D;
  }
  return p;
}

char* put_fmt(char* p, double v, int decimals) {
  const auto r = fmt::format_to_n(p, kFixedMaxChars, "{:.{}f}", v, decimals);
  return r.out;
}

}  // namespace

char* put_int(char* p, std::int64_t v) {
  if (v < 0) {
    *p++ = '-';
    return put_unsigned(p, ~static_cast<std::uint64_t>(v) + 1u);
  }
  return put_unsigned(p, static_cast<std::uint64_t>(v));
}

char* put_fixed(char* p, double v, int decimals) {
  if (decimals < 0 || decimals > 9) return put_fmt(p, v, decimals < 0 ? 0 : 9);
  std::uint64_t bits = 0;
  std::memcpy(&bits, &v, sizeof bits);
  const bool negative = (bits >> 63) != 0;
  const int biased = static_cast<int>((bits >> 52) & 0x7ff);
  const std::uint64_t frac = bits & ((std::uint64_t{1} << 52) - 1);
  // |v| = m * 2^-shift; magnitudes of 2^33 and more (and nan/inf) are left to fmt, so that
  // |v| * 10^9 < 2^63 fits the 64-bit q below.
  if (biased >= 1023 + 33) return put_fmt(p, v, decimals);
  const std::uint64_t m = biased == 0 ? frac : (frac | (std::uint64_t{1} << 52));
  const int shift = biased == 0 ? 1074 : 1075 - biased;  // >= 20
  // q = round(|v| * 10^decimals), ties to even, from the exact product m * 10^d < 2^83.
  std::uint64_t q = 0;
  if (shift <= 90) {
    const U128 prod = static_cast<U128>(m) * kPow10u64[decimals];
    const U128 one = static_cast<U128>(1) << shift;
    const U128 rem = prod & (one - 1);
    const U128 half = one >> 1;
    q = static_cast<std::uint64_t>(prod >> shift);
    if (rem > half || (rem == half && (q & 1u) != 0)) ++q;
  }
  // else: |v| * 10^9 < 2^(53 + 30 - 91) < 1/2, rounds to 0.
  if (negative) *p++ = '-';
  switch (decimals) {
    case 0: return put_scaled<0>(p, q);
    case 1: return put_scaled<1>(p, q);
    case 2: return put_scaled<2>(p, q);
    case 3: return put_scaled<3>(p, q);
    case 4: return put_scaled<4>(p, q);
    case 5: return put_scaled<5>(p, q);
    case 6: return put_scaled<6>(p, q);
    case 7: return put_scaled<7>(p, q);
    case 8: return put_scaled<8>(p, q);
    default: return put_scaled<9>(p, q);
  }
}

FdWriter::FdWriter(int fd, std::size_t capacity) : fd_(fd), buf_(capacity) {}

void FdWriter::flush() {
  std::size_t done = 0;
  while (done < used_) {
    const ssize_t w = ::write(fd_, buf_.data() + done, used_ - done);
    if (w < 0) {
      if (errno == EINTR) continue;
      throw RuntimeError(fd_ == 1 ? std::string("cannot write to stdout")
                                  : "cannot write to file descriptor " + std::to_string(fd_));
    }
    done += static_cast<std::size_t>(w);
  }
  used_ = 0;
}

}  // namespace lazo::host
