// The rotctld network client (Hamlib's protocol spoken directly over TCP, extended responses)
// and open_rotator. The wire format is as observed from Debian's Hamlib 4.5.4 rotctld
// (tests/host/test_rotator.cpp).
#include <fcntl.h>
#include <fmt/format.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstring>
#include <string>

#include "lazo/base/text.hpp"
#include "lazo/host/io/errors.hpp"
#include "lazo/host/rotators/rotator.hpp"
#include "rotator_internal.hpp"

namespace lazo::host {
namespace {

// A number as rotctld prints it; a comma is accepted as the decimal separator (a daemon in a
// comma-decimal locale).
bool parse_number(std::string_view s, double* out) {
  s = trim(s);
  std::string t(s);
  for (char& c : t)
    if (c == ',') c = '.';
  const char* b = t.data();
  const char* e = t.data() + t.size();
  if (b != e && *b == '+') ++b;
  const auto r = std::from_chars(b, e, *out);
  return r.ec == std::errc{} && r.ptr == e && std::isfinite(*out);
}

class RotctldRotator final : public Rotator {
 public:
  RotctldRotator(std::string host, std::string port, std::chrono::milliseconds timeout)
      : host_(std::move(host)), port_(std::move(port)), timeout_(timeout) {
    connect_();
    const RotctldReply st = exchange("\\dump_state");
    for (const auto& [k, v] : st.records) {
      double x = 0;
      if (!parse_number(v, &x)) continue;
      if (k == "Minimum Azimuth" || k == "min_az") limits_.min_az_deg = x;
      else if (k == "Maximum Azimuth" || k == "max_az") limits_.max_az_deg = x;
      else if (k == "Minimum Elevation" || k == "min_el") limits_.min_el_deg = x;
      else if (k == "Maximum Elevation" || k == "max_el") limits_.max_el_deg = x;
      else if (k == "South Zero" || k == "south_zero") limits_.south_zero = x != 0;
    }
    if (!(limits_.min_az_deg < limits_.max_az_deg) || !(limits_.min_el_deg < limits_.max_el_deg))
      throw RuntimeError(fmt::format("{}: dump_state reports unusable limits az {}..{} el {}..{}",
                                     name(), limits_.min_az_deg, limits_.max_az_deg,
                                     limits_.min_el_deg, limits_.max_el_deg));
    try {
      const RotctldReply info = exchange("\\get_info");
      if (const std::string* i = info.find("Info")) info_ = *i;
    } catch (const RuntimeError&) {
      // get_info is optional (ENIMPL on some backends): the description just lacks it.
    }
  }
  ~RotctldRotator() override {
    if (fd_ >= 0) {
      static constexpr char kQuit[] = "q\n";  // what Gpredict and rotctl send before closing
      [[maybe_unused]] const auto n = ::send(fd_, kQuit, sizeof kQuit - 1, MSG_NOSIGNAL);
      ::close(fd_);
    }
  }

  [[nodiscard]] std::string describe() const override {
    return info_.empty() ? fmt::format("rotctld {}", name())
                         : fmt::format("rotctld {} ({})", name(), info_);
  }
  [[nodiscard]] RotatorLimits limits() const override { return limits_; }
  void set_position(double az_deg, double el_deg) override {
    exchange(fmt::format("\\set_pos {:.2f} {:.2f}", az_deg, el_deg));
  }
  RotatorPosition position() override {
    const RotctldReply r = exchange("\\get_pos");
    RotatorPosition p;
    const std::string* az = r.find("Azimuth");
    const std::string* el = r.find("Elevation");
    if (az == nullptr || el == nullptr || !parse_number(*az, &p.az_deg) ||
        !parse_number(*el, &p.el_deg))
      throw RuntimeError(fmt::format("{}: get_pos: no Azimuth/Elevation in the reply", name()));
    return p;
  }
  void stop() override { exchange("\\stop"); }
  void park() override { exchange("\\park"); }

 private:
  [[nodiscard]] std::string name() const { return host_ + ":" + port_; }

  void connect_() {
    addrinfo hints{};
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_STREAM;
    addrinfo* res = nullptr;
    if (const int rc = ::getaddrinfo(host_.c_str(), port_.c_str(), &hints, &res); rc != 0)
      throw RuntimeError(fmt::format("rotctld {}: cannot resolve: {}", name(), ::gai_strerror(rc)));
    std::string last = "no address";
    for (addrinfo* a = res; a != nullptr && fd_ < 0; a = a->ai_next) {
      const int fd = ::socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC, a->ai_protocol);
      if (fd < 0) continue;
      const int flags = ::fcntl(fd, F_GETFL);
      ::fcntl(fd, F_SETFL, flags | O_NONBLOCK);
      int rc = ::connect(fd, a->ai_addr, a->ai_addrlen);
      if (rc != 0 && errno == EINPROGRESS) {
        pollfd p{fd, POLLOUT, 0};
        rc = ::poll(&p, 1, static_cast<int>(timeout_.count()));
        int err = 0;
        socklen_t len = sizeof err;
        if (rc == 1 && ::getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len) == 0 && err == 0) rc = 0;
        else {
          errno = rc == 0 ? ETIMEDOUT : err;
          rc = -1;
        }
      }
      if (rc == 0) {
        ::fcntl(fd, F_SETFL, flags);
        const int one = 1;
        ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one,
                     sizeof one);  // small commands, no Nagle delay
        fd_ = fd;
      } else {
        last = std::strerror(errno);
        ::close(fd);
      }
    }
    ::freeaddrinfo(res);
    if (fd_ < 0) throw RuntimeError(fmt::format("rotctld {}: cannot connect: {}", name(), last));
  }

  // One command with the extended-response prefix '+'; returns the parsed reply, throws on a
  // non-zero RPRT, a timeout or a closed connection.
  RotctldReply exchange(const std::string& command) {
    const std::string line = "+" + command + "\n";
    std::size_t off = 0;
    while (off < line.size()) {
      const ssize_t n = ::send(fd_, line.data() + off, line.size() - off, MSG_NOSIGNAL);
      if (n <= 0)
        throw RuntimeError(
            fmt::format("rotctld {}: {}: send failed: {}", name(), command, std::strerror(errno)));
      off += static_cast<std::size_t>(n);
    }
    const auto deadline = std::chrono::steady_clock::now() + timeout_;
    RotctldReply r;
    for (;;) {
      // A complete reply ends with a line "RPRT n".
      std::size_t end = std::string::npos;
      for (std::size_t p = 0; p < buf_.size();) {
        const std::size_t nl = buf_.find('\n', p);
        if (nl == std::string::npos) break;
        if (buf_.compare(p, 5, "RPRT ") == 0) {
          end = nl + 1;
          break;
        }
        p = nl + 1;
      }
      if (end != std::string::npos) {
        const std::string reply = buf_.substr(0, end);
        buf_.erase(0, end);
        if (!parse_rotctld_reply(reply, &r))
          throw RuntimeError(fmt::format("rotctld {}: {}: malformed reply", name(), command));
        if (r.rprt != 0)
          throw RuntimeError(fmt::format("rotctld {}: {}: RPRT {} ({})", name(), command, r.rprt,
                                         hamlib_error_name(r.rprt)));
        return r;
      }
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          deadline - std::chrono::steady_clock::now());
      pollfd p{fd_, POLLIN, 0};
      if (left.count() <= 0 || ::poll(&p, 1, static_cast<int>(left.count())) <= 0)
        throw RuntimeError(fmt::format("rotctld {}: {}: no reply within {} ms", name(), command,
                                       timeout_.count()));
      char tmp[4096];
      const ssize_t n = ::recv(fd_, tmp, sizeof tmp, 0);
      if (n <= 0)
        throw RuntimeError(fmt::format("rotctld {}: {}: connection closed", name(), command));
      buf_.append(tmp, static_cast<std::size_t>(n));
    }
  }

  std::string host_, port_;
  std::chrono::milliseconds timeout_;
  int fd_ = -1;
  std::string buf_;
  RotatorLimits limits_{};
  std::string info_;
};

}  // namespace

const std::string* RotctldReply::find(std::string_view key) const {
  for (const auto& [k, v] : records)
    if (k == key) return &v;
  return nullptr;
}

bool parse_rotctld_reply(std::string_view text, RotctldReply* out) {
  *out = RotctldReply{};
  bool first = true;
  while (!text.empty()) {
    const std::size_t nl = text.find('\n');
    if (nl == std::string_view::npos) return false;  // every line ends in LF
    const std::string_view line = trim(text.substr(0, nl));
    text.remove_prefix(nl + 1);
    if (line.starts_with("RPRT ")) {
      int v = 0;
      const auto num = trim(line.substr(5));
      const auto r = std::from_chars(num.data(), num.data() + num.size(), v);
      if (r.ec != std::errc{} || r.ptr != num.data() + num.size()) return false;
      out->rprt = v;
      return text.empty();
    }
    if (first) {
      // "get_pos:" or "set_pos: 10 20": the echoed command.
      const std::size_t c = line.find(':');
      out->echo = std::string(c == std::string_view::npos ? line : line.substr(0, c));
      first = false;
      continue;
    }
    std::size_t c = line.find(": ");
    std::size_t skip = 2;
    if (c == std::string_view::npos) {
      c = line.find('=');
      skip = 1;
    }
    if (c == std::string_view::npos) {
      out->records.emplace_back(std::string(line), std::string{});
    } else {
      out->records.emplace_back(std::string(trim(line.substr(0, c))),
                                std::string(trim(line.substr(c + skip))));
    }
  }
  return false;  // no RPRT line
}

const char* hamlib_error_name(int rprt) {
  static constexpr const char* kNames[] = {"OK",       "EINVAL",   "ECONF",       "ENOMEM",
                                           "ENIMPL",   "ETIMEOUT", "EIO",         "EINTERNAL",
                                           "EPROTO",   "ERJCTED",  "ETRUNC",      "ENAVAIL",
                                           "ENTARGET", "BUSERROR", "BUSBUSY",     "EARG",
                                           "EVFO",     "EDOM",     "EDEPRECATED", "ESECURITY",
                                           "EPOWER",   "ELIMIT",   "EACCESS"};
  const int i = -rprt;
  if (i < 0 || i >= static_cast<int>(sizeof kNames / sizeof kNames[0])) return "?";
  return kNames[i];
}

std::unique_ptr<Rotator> open_rotator(std::string_view spec, std::chrono::milliseconds timeout,
                                      bool verbose) {
  if (spec.starts_with("rotctld:")) {
    const std::string_view rest = spec.substr(8);
    const std::size_t c = rest.rfind(':');
    if (c == std::string_view::npos || c == 0 || c + 1 == rest.size())
      throw InputError(fmt::format("--rotator: \"{}\": expected rotctld:HOST:PORT", spec));
    std::string host(rest.substr(0, c));
    if (host.size() > 2 && host.front() == '[' && host.back() == ']')
      host = host.substr(1, host.size() - 2);  // [::1]
    const std::string port(rest.substr(c + 1));
    int pn = 0;
    const auto r = std::from_chars(port.data(), port.data() + port.size(), pn);
    if (r.ec != std::errc{} || r.ptr != port.data() + port.size() || pn < 1 || pn > 65535)
      throw InputError(fmt::format("--rotator: \"{}\": port \"{}\" is not 1..65535", spec, port));
    return std::make_unique<RotctldRotator>(host, port, timeout);
  }
  if (spec.starts_with("hamlib:"))
    return detail::open_hamlib_rotator(spec.substr(7), timeout, verbose);
  if (spec.starts_with("lazo:")) return detail::open_lazo_rotator(spec.substr(5), false, timeout);
  if (spec.starts_with("lazo-tcp:"))
    return detail::open_lazo_rotator(spec.substr(9), true, timeout);
  throw InputError(
      fmt::format("--rotator: \"{}\": expected hamlib:MODEL[:DEVICE[:SPEED]], rotctld:HOST:PORT, "
                  "lazo:DEVICE[:BAUD] or lazo-tcp:HOST:PORT",
                  spec));
}

}  // namespace lazo::host
