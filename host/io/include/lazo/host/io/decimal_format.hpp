// Fast text for streaming output (lazo look's CSV): fixed-point decimals and integers written
// straight into a caller's buffer, and a stdout writer that fills a large buffer and hands it
// to write(2) in big chunks. The digits are exactly those of fmt's "{:.Nf}" and "{}" (correctly
// rounded from the double's exact binary value, ties to even, "-" kept on negative values that
// round to zero and on -0.0); tests/host/test_decimal_format.cpp checks that on many values.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace lazo::host {

// Longest text put_fixed writes (sign, 10 integer digits or fmt's own text for larger
// magnitudes, nan/inf, point, decimals).
inline constexpr std::size_t kFixedMaxChars = 400;

// v with `decimals` digits after the point (0..9) at p; returns the end. Writes at most
// kFixedMaxChars characters.
char* put_fixed(char* p, double v, int decimals);
// A signed integer at p; returns the end (at most 20 characters).
char* put_int(char* p, std::int64_t v);

// Buffered output to a file descriptor with write(2): reserve() room, write through the
// pointer, commit() the end; flush() when done. A failed write throws host::RuntimeError
// ("cannot write to stdout" for fd 1).
class FdWriter {
 public:
  explicit FdWriter(int fd, std::size_t capacity = std::size_t{1} << 20);
  FdWriter(const FdWriter&) = delete;
  FdWriter& operator=(const FdWriter&) = delete;
  // Room for n more characters (n <= capacity); returns where to write them.
  char* reserve(std::size_t n) {
    if (buf_.size() - used_ < n) flush();
    return buf_.data() + used_;
  }
  void commit(const char* end) { used_ = static_cast<std::size_t>(end - buf_.data()); }
  void flush();

 private:
  int fd_;
  std::vector<char> buf_;
  std::size_t used_ = 0;
};

}  // namespace lazo::host
