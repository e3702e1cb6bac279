// Byte transports to a tracker board: a serial port (termios, raw 8N1) or a TCP connection
// (a Wi-Fi bridge, or `lazo-board --tcp`). Errors are RuntimeError (exit 1) naming the device.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

namespace lazo::host {

class Transport {
 public:
  virtual ~Transport() = default;
  // Writes every byte (blocking); RuntimeError if the link is gone.
  virtual void write_all(const std::uint8_t* data, std::size_t n) = 0;
  // Waits up to timeout_us for bytes; returns how many were read (0: timeout).
  // RuntimeError when the link is closed.
  virtual std::size_t read_some(std::uint8_t* buf, std::size_t cap, std::int64_t timeout_us) = 0;
  // Discards bytes received but not read (stale answers of an earlier session).
  virtual void discard_input() = 0;
  [[nodiscard]] virtual const std::string& name() const = 0;
};

// "/dev/ttyUSB0" at baud (one of the standard termios rates).
std::unique_ptr<Transport> open_serial(const std::string& device, int baud);
// "HOST:PORT".
std::unique_ptr<Transport> open_tcp(const std::string& host_port);
// InputError unless baud is one open_serial supports (checked before any connection, also when
// the link is TCP: a bad --baud is never silently ignored).
void validate_baud(int baud);

// Host UTC now (CLOCK_REALTIME), microseconds.
std::int64_t host_utc_us();
// Monotonic microseconds (CLOCK_MONOTONIC).
std::int64_t host_mono_us();

}  // namespace lazo::host
