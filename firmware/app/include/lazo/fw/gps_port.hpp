// The tracker's GPS (a GpsBoard only; board.hpp, docs/board.md "GPS"): the receiver's bytes
// and PPS edges into the RTC discipline (gps.hpp), the clock steps and phase corrections it
// asks for applied to the RTC, its fix as the elements-mode station, its STATUS block. A board
// without GPS has NoGpsPort, an empty member (the RAM of such an image is unchanged).
#pragma once

#include <cstddef>
#include <cstdint>

#include "lazo/fw/gps.hpp"
#include "lazo/fw/state_machine.hpp"
#include "lazo/link/link.hpp"

namespace lazo::fw {

class GpsPort {
 public:
  explicit GpsPort(const GpsConfig& c) : d_(c), station_from_gps_(c.station_from_gps) {}

  // The PPS edge first, then the bytes: a sentence read in this poll came after the edges seen
  // before it, and is associated with the next one. When both come in the same poll, their
  // order is unknown and the edge gets no sentence; after a stalled loop (> 250 ms, e.g. an
  // on-board pass search) the sentences read are not associated at all.
  template <class Machine>
  void service(Machine& m, std::int64_t now) {
    auto& b = m.board();
    const bool stalled = poll_us_ >= 0 && now - poll_us_ > 250'000;
    poll_us_ = now;
    std::int64_t edge_us = 0;
    const bool edge = b.gps_pps(&edge_us);
    std::uint8_t buf[64];
    std::size_t got = b.gps_read(buf, sizeof buf);
    if (edge) {
      const std::int64_t since = b.micros() - edge_us;
      const GpsDiscipline::Correction c = d_.on_pps(edge_us, b.rtc_now() - since, b.rtc_valid(),
                                                    got > 0 || stalled);
      // A step of the clock is refused while the mount moves (as TIME_SET is); a phase
      // correction is not (the motion runs on micros(), anchored when homing ended).
      const bool ok = c.set && !(c.coarse && m.moving());
      if (ok) b.rtc_set(c.utc_at_edge + (b.micros() - edge_us));
      d_.applied(c, ok, b.micros());
      if (ok && c.coarse) m.clock_changed();
    }
    for (int k = 0; got > 0; ++k) {
      d_.on_bytes(buf, got, now);
      if (k == 7) break;  // at most 512 bytes a poll; the rest stays in the board's ring
      got = b.gps_read(buf, sizeof buf);
    }
    if (stalled) d_.timing_lost();
  }
  // The RTC was set by the host (TIME_SET, labosat-v1): the discipline starts over.
  void rtc_changed() { d_.rtc_changed(); }
  // The fix as the elements-mode station (with GpsConfig::station_from_gps); true: *p is it.
  bool station_fix(std::int64_t now, Geodetic* p) {
    if (!station_from_gps_ || !d_.position(now, p)) return false;
    station_ = true;
    return true;
  }
  // The GPS block of STATUS.
  template <class Bd>
  [[nodiscard]] LinkGpsStatus status(const Bd& b) const {
    return status_at(b.micros());
  }
  [[nodiscard]] LinkGpsStatus status_at(std::int64_t now) const;  // gps_port.cpp

 private:
  GpsDiscipline d_;
  bool station_from_gps_;
  std::int64_t poll_us_ = -1;  // the previous service()
  bool station_ = false;       // the elements-mode station came from the fix
};

// A board without GPS: no discipline; STATUS's GPS block says none, nothing measured.
struct NoGpsPort {
  explicit NoGpsPort(const GpsConfig&) {}
  void rtc_changed() {}
  template <class Bd>
  [[nodiscard]] LinkGpsStatus status(const Bd&) const {
    return LinkGpsStatus{};
  }
};

}  // namespace lazo::fw
