// Serial and TCP transports. See transport.hpp.
#include "lazo/host/io/transport.hpp"

#include <fcntl.h>
#include <netdb.h>
#include <poll.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>

#include "lazo/host/io/errors.hpp"

namespace lazo::host {

std::int64_t host_utc_us() {
  timespec ts{};
  ::clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000 + ts.tv_nsec / 1000;
}
std::int64_t host_mono_us() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000 + ts.tv_nsec / 1000;
}

namespace {

class FdTransport : public Transport {
 public:
  FdTransport(int fd, std::string name, bool tty) : fd_(fd), name_(std::move(name)), tty_(tty) {}
  ~FdTransport() override { ::close(fd_); }
  void write_all(const std::uint8_t* data, std::size_t n) override {
    std::size_t done = 0;
    while (done < n) {
      const ssize_t k = ::write(fd_, data + done, n - done);
      if (k > 0) {
        done += static_cast<std::size_t>(k);
        continue;
      }
      if (k < 0 && (errno == EAGAIN || errno == EINTR)) {
        pollfd p{fd_, POLLOUT, 0};
        ::poll(&p, 1, 100);
        continue;
      }
      throw RuntimeError(name_ + ": write failed: " + std::strerror(errno));
    }
  }
  std::size_t read_some(std::uint8_t* buf, std::size_t cap, std::int64_t timeout_us) override {
    pollfd p{fd_, POLLIN, 0};
    const int ms = timeout_us <= 0 ? 0 : static_cast<int>((timeout_us + 999) / 1000);
    const int r = ::poll(&p, 1, ms);
    if (r < 0 && errno != EINTR)
      throw RuntimeError(name_ + ": poll failed: " + std::strerror(errno));
    if (r <= 0) return 0;
    const ssize_t k = ::read(fd_, buf, cap);
    if (k > 0) return static_cast<std::size_t>(k);
    if (k == 0 || (errno != EAGAIN && errno != EINTR))
      throw RuntimeError(name_ + ": connection closed by the board");
    return 0;
  }
  void discard_input() override {
    if (tty_) ::tcflush(fd_, TCIFLUSH);
    std::uint8_t tmp[256];
    while (true) {
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, 0) <= 0) break;
      if (::read(fd_, tmp, sizeof tmp) <= 0) break;
    }
  }
  [[nodiscard]] const std::string& name() const override { return name_; }

 private:
  int fd_;
  std::string name_;
  bool tty_;
};

speed_t baud_constant(int baud) {
  switch (baud) {
    case 9600: return B9600;
    case 19200: return B19200;
    case 38400: return B38400;
    case 57600: return B57600;
    case 115200: return B115200;
    case 230400: return B230400;
    case 460800: return B460800;
    case 921600: return B921600;
    default:
      throw InputError("--baud " + std::to_string(baud) +
                       ": use 9600, 19200, 38400, 57600, 115200, 230400, 460800 or 921600");
  }
}

}  // namespace

void validate_baud(int baud) { (void)baud_constant(baud); }

std::unique_ptr<Transport> open_serial(const std::string& device, int baud) {
  const speed_t sp = baud_constant(baud);
  const int fd = ::open(device.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
  if (fd < 0) throw RuntimeError(device + ": cannot open: " + std::strerror(errno));
  termios t{};
  if (::tcgetattr(fd, &t) != 0) {
    ::close(fd);
    throw RuntimeError(device + ": not a serial port: " + std::strerror(errno));
  }
  ::cfmakeraw(&t);
  t.c_cflag |= CLOCAL | CREAD;
  t.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | CRTSCTS);
  ::cfsetispeed(&t, sp);
  ::cfsetospeed(&t, sp);
  if (::tcsetattr(fd, TCSANOW, &t) != 0) {
    ::close(fd);
    throw RuntimeError(device + ": cannot configure: " + std::strerror(errno));
  }
  return std::make_unique<FdTransport>(fd, device, true);
}

std::unique_ptr<Transport> open_tcp(const std::string& host_port) {
  const auto colon = host_port.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == host_port.size())
    throw InputError("--tcp " + host_port + ": expected HOST:PORT");
  const std::string h = host_port.substr(0, colon), port = host_port.substr(colon + 1);
  // A port is a number 1..65535 (getaddrinfo would take a service name, or wrap 99999).
  const bool digits = port.size() <= 5 && port.find_first_not_of("0123456789") == std::string::npos;
  if (!digits || std::stoi(port) < 1 || std::stoi(port) > 65535)
    throw InputError("--tcp " + host_port + ": port \"" + port + "\" is not a number 1..65535");
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* res = nullptr;
  const int rc = ::getaddrinfo(h.c_str(), port.c_str(), &hints, &res);
  if (rc != 0) throw RuntimeError("--tcp " + host_port + ": " + ::gai_strerror(rc));
  int fd = -1;
  std::string err = "no address";
  for (addrinfo* a = res; a != nullptr; a = a->ai_next) {
    fd = ::socket(a->ai_family, a->ai_socktype, a->ai_protocol);
    if (fd < 0) continue;
    if (::connect(fd, a->ai_addr, a->ai_addrlen) == 0) break;
    err = std::strerror(errno);
    ::close(fd);
    fd = -1;
  }
  ::freeaddrinfo(res);
  if (fd < 0) throw RuntimeError(host_port + ": cannot connect: " + err);
  ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) | O_NONBLOCK);
  return std::make_unique<FdTransport>(fd, host_port, false);
}

}  // namespace lazo::host
