// Exceptions of the host edge. The core returns errors as values; the host turns them into
// one of these, and the CLI prints what() after "lazo: " and exits with exit_code():
//   InputError   - bad user input or file content (a selector, a malformed element file): 2
//   RuntimeError - the world failed (I/O, network, device): 1
// Every message is ONE line: the constructor replaces line breaks and other control
// characters (which may come from quoted file content) so that a log stays one line per error.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <utility>

namespace lazo::host {

inline constexpr int kExitRuntimeError = 1;
inline constexpr int kExitInputError = 2;

namespace detail {
// "\r\n", "\n", "\r" and "\t" become one space; other C0 controls and DEL become '?'.
inline std::string one_line(std::string s) {
  std::string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    if (c == '\r' && i + 1 < s.size() && s[i + 1] == '\n') continue;
    if (c == '\n' || c == '\r' || c == '\t') {
      out.push_back(' ');
    } else if ((static_cast<unsigned char>(c) < 0x20) || c == '\x7f') {
      out.push_back('?');
    } else {
      out.push_back(c);
    }
  }
  return out;
}
}  // namespace detail

class Error : public std::runtime_error {
 public:
  [[nodiscard]] virtual int exit_code() const noexcept = 0;

 protected:
  explicit Error(std::string message) : std::runtime_error(detail::one_line(std::move(message))) {}
};

// Bad input: a file that is not what it claims, a field that does not parse, a selector that
// matches nothing. The message names the file, line and field where there is one.
class InputError : public Error {
 public:
  explicit InputError(std::string message) : Error(std::move(message)) {}
  [[nodiscard]] int exit_code() const noexcept override { return kExitInputError; }
};

// The environment failed: a read error in the middle of a file, a device that went away.
class RuntimeError : public Error {
 public:
  explicit RuntimeError(std::string message) : Error(std::move(message)) {}
  [[nodiscard]] int exit_code() const noexcept override { return kExitRuntimeError; }
};

}  // namespace lazo::host
