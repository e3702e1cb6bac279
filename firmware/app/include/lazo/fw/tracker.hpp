// The tracker: the portable firmware application (docs/board.md). Runs on any Board (board.hpp)
// and is composed of parts, one header each:
//
//   state_machine.hpp  the stored plan and the motion: boot, arm, alarm, homing, the pass,
//                      park / set-point / jog moves, abort (TrackerMachine)
//   native_server.hpp  the lazo native protocol (core link.hpp): requests, plan transfer, commit
//   easycomm_port.hpp  Easycomm II lines (Hamlib rotctld clients)
//   labosat_port.hpp   the reference design's labosat-v1 upload (legacy.hpp)
//   elements_mode.hpp  element/station/mount records and the on-board planner (core onboard.hpp)
//   gps_port.hpp       the optional GPS: RTC discipline, station fix, STATUS block
//
// The tracker itself owns the serial port shared by the three protocols: it classifies each
// byte (a native frame, an Easycomm line, a labosat-v1 session), hands it to its part and
// writes their replies without mixing them.
//
// Call poll() forever; it never blocks (idle() is the board's sleep between events).
// Freestanding: no heap, no exceptions, no I/O besides the Board.
#pragma once

#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "lazo/fw/board.hpp"
#include "lazo/fw/easycomm_port.hpp"
#include "lazo/fw/elements_mode.hpp"
#include "lazo/fw/gps_port.hpp"
#include "lazo/fw/labosat_port.hpp"
#include "lazo/fw/native_server.hpp"
#include "lazo/fw/plan_store.hpp"
#include "lazo/fw/state_machine.hpp"
#include "lazo/fw/tracker_types.hpp"
#include "lazo/link/easycomm.hpp"
#include "lazo/link/link.hpp"
#include "lazo/wire/labosat.hpp"

namespace lazo::fw {

template <Board B, class Mem>
class Tracker {
 public:
  // gps: the optional GPS's configuration (used on a GpsBoard only; gps.hpp, docs/board.md).
  Tracker(B& board, const TrackerConfig& cfg, const GpsConfig& gps = GpsConfig{})
      : m_(board, cfg), gps_(gps) {}
  Tracker(const Tracker&) = delete;
  Tracker& operator=(const Tracker&) = delete;

  // Boot: load the stored plan, arm. Call once.
  void boot() { m_.boot(); }

  void poll() {
    B& b = m_.board();
    service_serial();
    server_.poll_transfer(m_);
    labosat_.poll(m_);
    if (port_ != Port::kIdle && !labosat_.active() &&
        b.micros() - port_last_us_ > m_.config().port_idle_timeout_us) {
      port_ = Port::kIdle;
      easycomm_.reset();
    }
    server_.poll_commit(m_);
    if constexpr (GpsBoard<B>) service_gps();
    m_.run();
    flush_tx();
  }

  // The next time poll() has something to do without a new event (for Board::idle()).
  [[nodiscard]] std::int64_t next_deadline_us() const {
    const std::int64_t d = m_.state_deadline_us();
    std::int64_t hold_end = 0;  // labosat-v1 boundary
    if (!labosat_.hold_end(&hold_end)) return d;
    return hold_end < d ? hold_end : d;
  }
  [[nodiscard]] std::int64_t state_deadline_us() const { return m_.state_deadline_us(); }

  [[nodiscard]] TrackerState state() const { return m_.state(); }
  [[nodiscard]] TrackerError last_error() const { return m_.last_error(); }
  [[nodiscard]] std::uint32_t passes_done() const { return m_.passes_done(); }
  [[nodiscard]] const PlanStore<B>& store() const { return m_.store(); }
  [[nodiscard]] const LegacyBoard& legacy() const { return labosat_.legacy(); }
  [[nodiscard]] PlanKind plan_kind() const { return m_.plan_kind(); }
  [[nodiscard]] Instant pass_start() const { return m_.pass_start(); }
  [[nodiscard]] Instant alarm_time() const { return m_.alarm_time(); }
  [[nodiscard]] const std::int32_t* position() const { return m_.position(); }
  [[nodiscard]] const ExecutorStatus& executor_status() const { return m_.executor_status(); }
  // The board's mount (docs/board.md "The board's mount"): the one Easycomm, parking and the
  // labosat-v1 replay move in, and whose soft limits bound every move but a native pass's.
  [[nodiscard]] const MountConfig& mount() const { return m_.mount(); }
  // The axes in degrees (STATUS bytes 104..119).
  LinkMotionStatus motion_status() const { return m_.motion_status(); }
  // The GPS block of STATUS (a board without GPS: state none, nothing measured).
  LinkGpsStatus gps_status() const { return gps_.status(m_.board()); }
  LinkBoardStatus status() const { return m_.status(); }

 private:
  // ---- the serial port: native frames, Easycomm lines or a labosat-v1 session ----------------
  void service_serial() {
    B& b = m_.board();
    std::uint8_t buf[64];
    for (;;) {
      if (server_.pending()) return;  // a request awaits its reply; keep further bytes queued
      if (labosat_.active() && labosat_.waiting()) return;
      const std::size_t got = rx_n_ > rx_pos_ ? 0 : b.serial_read(buf, sizeof buf);
      if (rx_n_ <= rx_pos_) {
        if (got == 0) return;
        for (std::size_t i = 0; i < got; ++i) rx_[i] = buf[i];
        rx_n_ = got;
        rx_pos_ = 0;
      }
      while (rx_pos_ < rx_n_) {
        if (!on_byte(rx_[rx_pos_++])) return;
      }
    }
  }
  // One byte of the port to its protocol; false: read no further for now (a reply or the app
  // is awaited).
  bool on_byte(std::uint8_t byte) {
    B& b = m_.board();
    if (labosat_.active()) return !labosat_.on_byte(byte, m_, gps_);
    // The silence is measured when a byte arrives, not only when poll() next looks: an armed
    // board wakes once a second, so a byte after a silent native session must not go to the
    // native decoder (and restart its timeout) before the timeout is seen.
    if (port_ != Port::kIdle && b.micros() - port_last_us_ > m_.config().port_idle_timeout_us) {
      port_ = Port::kIdle;
      easycomm_.reset();
    }
    port_last_us_ = b.micros();
    if (port_ == Port::kEasycomm && !EasycommPort::line_byte(byte)) {
      easycomm_.reset();
      port_ = Port::kIdle;
    }
    if (byte == kLabosatAck &&
        (port_ == Port::kIdle || (port_ == Port::kNative && at_frame_start_)) && !m_.in_pass()) {
      port_ = Port::kIdle;  // the port is idle again when the session ends
      labosat_.start(b.micros());
      return true;
    }
    if (port_ == Port::kIdle) {
      // First byte of a message. The native host opens every frame with a 00 delimiter (a
      // COBS code byte may be a letter, so a letter only starts a line outside a session).
      if (byte == 0 || byte >= 0x80) {
        port_ = Port::kNative;
      } else if (easycomm::classify_first_byte(byte) == easycomm::FirstByte::kEasycomm) {
        port_ = Port::kEasycomm;
      } else {
        return true;  // line noise
      }
    }
    if (port_ == Port::kEasycomm) {
      easycomm_.on_byte(byte, m_);
      if (EasycommPort::line_end(byte)) port_ = Port::kIdle;  // between lines: classify again
      return easycomm_.reply_size() == 0;  // the reply goes out before the next request is read
    }
    at_frame_start_ = byte == 0;
    if (server_.on_byte(byte)) {
      handle_request();
      if (server_.pending()) return false;
    }
    return true;
  }
  void handle_request() {
    if constexpr (Mem::elements_mode) {
      if (elements_.handle(server_.request(), m_, server_)) return;
    }
    server_.handle(m_, gps_);
  }

  // The three protocols share the port's output. A native frame ends with its 00 delimiter but
  // does not start with one, so a host's receiver (LinkReceiver: everything since the last 00 is
  // one frame) takes a frame written right after Easycomm text or labosat-v1 reply bytes as
  // damaged and drops it; the host only learns the answer from its retransmission, if it makes
  // one. So a native frame that follows such bytes is opened with a 00 (as the host opens every
  // frame), and they are never written into the middle of a native frame the TX buffer took
  // only in part.
  void flush_tx() {
    B& b = m_.board();
    if (easycomm_.reply_size() > 0 && !tx_in_frame_) {
      // One write for the whole reply line (clients read it with one recv()).
      if (b.serial_write(easycomm_.reply_data(), easycomm_.reply_size()) > 0) {
        easycomm_.reply_sent();
        tx_after_other_ = true;
      }
    }
    if (server_.tx_size() > 0 && tx_after_other_) {
      const std::uint8_t delimiter = 0;
      if (b.serial_write(&delimiter, 1) == 1) tx_after_other_ = false;
    }
    while (server_.tx_size() > 0 && !tx_after_other_) {
      const std::size_t n = b.serial_write(server_.tx_data(), server_.tx_size());
      if (n == 0) break;
      tx_in_frame_ = server_.tx_data()[n - 1] != 0;
      server_.consume_tx(n);
    }
    while (labosat_.tx_size() > 0 && !tx_in_frame_) {
      const std::size_t n = b.serial_write(labosat_.tx_data(), labosat_.tx_size());
      if (n == 0) break;
      labosat_.consume_tx(n);
      tx_after_other_ = true;
    }
  }

  // The GPS, and with elements mode its fix as the station.
  void service_gps() {
    const std::int64_t now = m_.board().micros();
    gps_.service(m_, now);
    if constexpr (Mem::elements_mode) {
      Geodetic p;
      if (gps_.station_fix(now, &p)) elements_.set_station(p);
    }
  }

  TrackerMachine<B, Mem> m_;
  NativeServer<B, Mem> server_;
  EasycommPort easycomm_;
  LabosatPort<B, Mem> labosat_;
  [[no_unique_address]] std::conditional_t<Mem::elements_mode, ElementsMode<B, Mem>, NoElementsMode>
      elements_;
  [[no_unique_address]] std::conditional_t<GpsBoard<B>, GpsPort, NoGpsPort> gps_;

  std::uint8_t rx_[64] = {};
  std::size_t rx_n_ = 0;
  std::size_t rx_pos_ = 0;
  bool at_frame_start_ = true;
  bool tx_in_frame_ = false;     // the last byte written is inside a native frame (not its 00)
  bool tx_after_other_ = false;  // the last bytes written are Easycomm / labosat-v1 replies
  enum class Port : std::uint8_t { kIdle, kEasycomm, kNative };
  Port port_ = Port::kIdle;
  std::int64_t port_last_us_ = 0;
};

}  // namespace lazo::fw
