// decimal_format.hpp (lazo look's CSV text) against fmt, the formatter it replaces: put_fixed
// must give exactly fmt's "{:.Nf}" and put_int fmt's "{}" -- on random values of every
// magnitude and sign, on the rounding boundaries (the decimal midpoints and the doubles either
// side of them, exact binary ties), on 0, -0.0, negatives that round to zero, subnormals,
// values that carry into the next integer (359.9999995 -> 360.000000), the 2^52 limit of the
// fast path, nan and inf.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "lazo/host/io/decimal_format.hpp"
#include "lazo/host/io/errors.hpp"

namespace {

// How many of the random and boundary values a case draws: all of them in the release build,
// which CI runs this program in (scripts/run-tests, the reference tests: ~4 s); a tenth under
// AddressSanitizer (~30 times slower there: what it checks, the formatter's memory use, is the
// same code path for every value).
#if defined(__SANITIZE_ADDRESS__)
constexpr int kDraws = 10;
#else
constexpr int kDraws = 1;
#endif

std::string fixed(double v, int d) {
  char buf[lazo::host::kFixedMaxChars + 1];
  char* e = lazo::host::put_fixed(buf, v, d);
  return std::string(buf, static_cast<std::size_t>(e - buf));
}

std::string reference(double v, int d) { return fmt::format("{:.{}f}", v, d); }

// Every decimals count 0..9 for v and -v.
int check_all(double v) {
  int bad = 0;
  for (int d = 0; d <= 9; ++d) {
    for (double x : {v, -v}) {
      const std::string got = fixed(x, d);
      const std::string want = reference(x, d);
      if (got != want) {
        if (++bad <= 10)
          ADD_FAILURE() << fmt::format("{:a} with {} decimals: got {} want {}", x, d, got, want);
      }
    }
  }
  return bad;
}

TEST(DecimalFormat, SpecialValues) {
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (double v : {0.0,
                   -0.0,
                   1.0,
                   0.5,
                   1.5,
                   2.5,
                   1e-7,
                   5e-7,
                   4.9999999e-7,
                   1e-300,
                   4.9e-324,
                   2.2250738585072014e-308,
                   359.9995,
                   359.9999995,
                   359.99999949999997,
                   359.99999950000003,
                   999999.9999995,
                   0.0000005,
                   0.00000050000000000000001,
                   0.0078125,
                   0.0234375,
                   4503599627370495.5,
                   4503599627370496.0,
                   9007199254740993.0,
                   1e15,
                   1e16,
                   1e17,
                   1e22,
                   1e300,
                   std::numeric_limits<double>::max(),
                   inf,
                   nan}) {
    EXPECT_EQ(check_all(v), 0) << fmt::format("{:a}", v);
  }
  EXPECT_EQ(fixed(-0.0, 6), "-0.000000");
  EXPECT_EQ(fixed(-1e-9, 6), "-0.000000");
  EXPECT_EQ(fixed(359.9999996, 6), "360.000000");
  EXPECT_EQ(fixed(-7.146849, 6), "-7.146849");
}

// Exact binary ties: k / 2^j with j small enough that v * 10^d has a fractional part of
// exactly one half for some d (ties go to even, as fmt does).
TEST(DecimalFormat, ExactTies) {
  int bad = 0;
  for (int j = 1; j <= 12; ++j) {
    for (std::int64_t k = 1; k < 2000; k += 1)
      bad += check_all(std::ldexp(static_cast<double>(k), -j));
  }
  EXPECT_EQ(bad, 0);
}

// The decimal midpoints m + 0.5 ulp(decimal) of 6 decimals, and the doubles on either side.
TEST(DecimalFormat, RoundingBoundaries) {
  std::mt19937_64 rng(20261224);
  int bad = 0;
  for (int i = 0; i < 200000 / kDraws; ++i) {
    const double mag = std::pow(10.0, static_cast<double>(rng() % 12) - 3.0);
    const double base = std::floor(static_cast<double>(rng() % 1000000) * mag) / 1e6 * 1e6;
    const double mid = (std::floor(base * 1e6 / 1e6 * 1e6) + 0.5) / 1e6 +
                       static_cast<double>(rng() % 1000);
    for (double v : {mid, std::nextafter(mid, 0.0), std::nextafter(mid, 1e300)}) {
      for (double x : {v, -v}) {
        if (fixed(x, 6) != reference(x, 6)) {
          if (++bad <= 10)
            ADD_FAILURE() << fmt::format("{:a}: got {} want {}", x, fixed(x, 6), reference(x, 6));
        }
      }
    }
  }
  EXPECT_EQ(bad, 0);
}

// Random bit patterns (every exponent) and random values of the look CSV's ranges.
TEST(DecimalFormat, RandomValues) {
  std::mt19937_64 rng(15);
  int bad = 0;
  for (int i = 0; i < 300000 / kDraws; ++i) {
    const std::uint64_t bits = rng();
    double v = 0;
    std::memcpy(&v, &bits, sizeof v);
    const int d = static_cast<int>(rng() % 10);
    if (fixed(v, d) != reference(v, d)) {
      if (++bad <= 10)
        ADD_FAILURE() << fmt::format("{:a}: got {} want {}", v, fixed(v, d), reference(v, d));
    }
  }
  std::uniform_real_distribution<double> az(0.0, 360.0), el(-90.0, 90.0), range(100.0, 50000.0),
      rate(-8.0, 8.0);
  for (int i = 0; i < 300000 / kDraws; ++i) {
    for (double v : {az(rng), el(rng), range(rng), rate(rng)}) {
      if (fixed(v, 6) != reference(v, 6)) {
        if (++bad <= 10)
          ADD_FAILURE() << fmt::format("{:a}: got {} want {}", v, fixed(v, 6), reference(v, 6));
      }
    }
  }
  EXPECT_EQ(bad, 0);
}

TEST(DecimalFormat, Integers) {
  std::mt19937_64 rng(7);
  std::vector<std::int64_t> values = {0,
                                      1,
                                      -1,
                                      9,
                                      10,
                                      99,
                                      100,
                                      -100,
                                      1661197060400,
                                      -1661197060400,
                                      std::numeric_limits<std::int64_t>::max(),
                                      std::numeric_limits<std::int64_t>::min()};
  for (int i = 0; i < 100000 / kDraws; ++i)
    values.push_back(static_cast<std::int64_t>(rng() >> (rng() % 64)) * ((i & 1) ? -1 : 1));
  for (std::int64_t v : values) {
    char buf[24];
    char* e = lazo::host::put_int(buf, v);
    ASSERT_EQ(std::string(buf, static_cast<std::size_t>(e - buf)), fmt::format("{}", v));
  }
}

TEST(DecimalFormat, WriterWritesEverythingInOrder) {
  char name[] = "/tmp/lazo_fdwriter_XXXXXX";
  const int fd = ::mkstemp(name);
  ASSERT_GE(fd, 0);
  std::string want;
  {
    lazo::host::FdWriter w(fd, 4096);  // small: many flushes
    for (int i = 0; i < 10000; ++i) {
      char* p = w.reserve(64);
      char* e = lazo::host::put_int(p, i);
      *e++ = '\n';
      w.commit(e);
      want += std::to_string(i) + "\n";
    }
    w.flush();
  }
  std::string got(want.size() + 16, '\0');
  const ssize_t n = ::pread(fd, got.data(), got.size(), 0);
  ::close(fd);
  ::unlink(name);
  ASSERT_EQ(n, static_cast<ssize_t>(want.size()));
  got.resize(static_cast<std::size_t>(n));
  EXPECT_EQ(got, want);
}

TEST(DecimalFormat, WriterFailureIsARuntimeError) {
  const int fd = ::open("/dev/null", O_RDONLY);  // writing to it fails (EBADF)
  ASSERT_GE(fd, 0);
  lazo::host::FdWriter w(fd, 16);
  char* p = w.reserve(3);
  std::memcpy(p, "abc", 3);
  w.commit(p + 3);
  EXPECT_THROW(w.flush(), lazo::host::RuntimeError);
  ::close(fd);
}

}  // namespace
