// The tracker: the portable firmware application (docs/board.md). Runs on any Board (board.hpp):
//
//   boot: scan the two EEPROM slots, load the newest consistent plan, arm the RTC alarm
//         `lead_s` before its first keyframe.
//   link: answer the lazo native protocol (core/link/include/lazo/link/link.hpp) and, when a host opens
//         with the labosat-v1 byte 0x01, the reference design's upload (legacy.hpp).
//   pass: at the alarm - drivers on, home elevation on the switch (timeout: error, motors
//         off), then the core executor pre-positions both axes, waits for the start instant
//         and executes the plan; drivers off, idle.
//
// Call poll() forever; it never blocks (idle() is the board's sleep between events).
// Freestanding: no heap, no exceptions, no I/O besides the Board.
#pragma once

#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "lazo/link/easycomm.hpp"
#include "lazo/executor/energy.hpp"
#include "lazo/executor/executor.hpp"
#include "lazo/fw/board.hpp"
#include "lazo/fw/gps.hpp"
#include "lazo/fw/legacy.hpp"
#include "lazo/fw/plan_store.hpp"
#include "lazo/wire/labosat.hpp"
#include "lazo/link/link.hpp"
#include "lazo/onboard/onboard.hpp"
#include "lazo/wire/plan_format.hpp"

namespace lazo::fw {

inline constexpr std::uint32_t kFirmwareVersion = (0u << 16) | (1u << 8) | 0u;  // 0.1.0

enum class TrackerState : std::uint8_t {
  kNoPlan = 0,    // nothing stored (or the stored pass is over)
  kArmed = 1,     // alarm set, waiting
  kHoming = 2,    // drivers on, elevation moving down to the switch
  kTracking = 3,  // executor running: pre-positioning, waiting for the start, the pass
  kDone = 4,      // the pass was executed; drivers off
  kParking = 5,
  kError = 6,     // see last_error; drivers off
  kAborted = 7,   // stopped by the host: the stored plan is disarmed (kept across a move and a
                  // reboot) until START or a new plan (docs/board.md "State machine")
  kSlewing = 8,   // an Easycomm set-point move (executor), not a pass
};
const char* to_string(TrackerState s);

enum class TrackerError : std::uint8_t {
  kNone = 0,
  kHomeTimeout = 1,    // the limit switch did not close in time
  kStorage = 2,        // EEPROM failure while storing
  kBadStoredPlan = 3,  // the stored plan does not decode / does not fit RAM
  kClockNotSet = 4,    // RTC invalid: cannot arm
  kExecutor = 5,       // the executor refused the plan
  kPassMissed = 6,     // woke up after the pass had ended
  kElementsPlan = 7,   // elements mode: no pass in the search window / the planner refused
};
const char* to_string(TrackerError e);

struct TrackerConfig {
  std::uint32_t lead_s = 60;            // alarm this long before the first keyframe
  double home_rate_deg_s = 5.0;         // homing / parking speed (constant rate)
  std::int64_t home_timeout_us = 60'000'000;
  std::int64_t lookahead_us = 20'000;   // steps queued this far ahead of their time
  std::uint32_t legacy_step_gap_us = 200;  // spacing of the steps of one labosat word
  std::int64_t legacy_idle_timeout_us = 5'000'000;  // a silent labosat-v1 host: 02, back to native
  // A native (COBS) session or a partial Easycomm line that went silent this long: the port is
  // idle again and the next byte is classified anew (docs/protocol-easycomm.md).
  std::int64_t port_idle_timeout_us = 2'000'000;
};
inline constexpr const char* kFirmwareVersionText = "lazo-0.1.0";

// RAM sizes. No plan is held in RAM: a native plan is checked at commit/boot (open_plan) and
// executed from the EEPROM, its keyframes decoded as the executor reaches them (a PlanStream),
// and the on-board planner (elements mode) writes its plan into the EEPROM page by page
// (plan_onboard_stream), so plan length is bounded by the EEPROM slot, not by RAM.
// kPlanBytes: the labosat-v1 upload's block buffer (>= 4000); kWindows: the decoded emission
// windows; kKeyframes: unused since plans are streamed (kept so that existing configurations
// compile). kElementsMode: the board also plans its own passes from element records (RECORD +
// PLAN_ELEMENTS; core onboard.hpp).
template <std::size_t kPlanBytes, std::size_t kKeyframes, std::size_t kWindows, bool kElementsMode = false>
struct TrackerMemory {
  static constexpr std::size_t plan_bytes = kPlanBytes;
  static constexpr std::size_t keyframes = kKeyframes;
  static constexpr std::size_t windows = kWindows;
  static constexpr bool elements_mode = kElementsMode;
};

// Non-template parts (firmware/app/src/tracker_support.cpp).
// Parses the header of a stored labosat plan (kind kLabosat: 24-byte header, then the words,
// big-endian); length is the whole stored plan (must be 24 + 4 x words).
bool parse_labosat_slot_header(const std::uint8_t* in, std::uint32_t length, LabosatHeader* h);
void encode_labosat_slot_header(const LabosatHeader& h, std::uint8_t* out);
inline constexpr std::uint32_t kLabosatSlotHeaderBytes = 24;

template <Board B, class Mem>
class Tracker {
 public:
  static_assert(Mem::plan_bytes >= LegacyBoard::kBlockBytes, "the legacy upload's block buffer is the plan buffer");
  // gps: the optional GPS's configuration (used on a GpsBoard only; gps.hpp, docs/board.md).
  Tracker(B& board, const TrackerConfig& cfg, const GpsConfig& gps = GpsConfig{})
      : b_(board), cfg_(cfg), store_(board), gps_(gps) {
    legacy_.use_buffer(bytes_);  // free while a legacy upload runs (nothing moves; reloaded after)
  }

  // Boot: load the stored plan, arm. Call once.
  void boot() {
    store_.scan();
    load_active();
    // An aborted plan stays disarmed across a reset or power cycle (the abort mark, plan_store.hpp).
    disarmed_ = kind_ != PlanKind::kNone && store_.read_mark();
    if (disarmed_) {
      b_.rtc_clear_alarm();  // a latched alarm flag (STM32: ALRF survives a reset) is not a wake-up
      state_ = TrackerState::kAborted;
      return;
    }
    arm();
  }

  void poll() {
    service_serial();
    if (transfer_writing_) service_transfer();
    // A block boundary's hold ends after the input that came meanwhile was read (above).
    if (legacy_.holding() && b_.micros() - legacy_last_us_ >= kLegacyHoldUs) {
      legacy_.hold_over();
      emit_legacy();
    }
    if (legacy_.active() && legacy_.waiting_for_app()) service_legacy();
    // The original protocol has no timeout; ours ends a session whose host went silent (with a
    // 02, so that a host waiting for a byte learns it failed), so that line noise that looked
    // like a labosat-v1 start never locks the native protocol out.
    if (legacy_.active() && !legacy_.waiting_for_app() && b_.micros() - legacy_last_us_ > cfg_.legacy_idle_timeout_us) {
      legacy_.time_out();
      emit_legacy();
    }
    if (port_ != Port::kIdle && !legacy_.active() && b_.micros() - port_last_us_ > cfg_.port_idle_timeout_us) {
      port_ = Port::kIdle;
      ec_parser_.reset();
    }
    if (commit_stage_ != 0) service_commit();
    if constexpr (GpsBoard<B>) service_gps();
    switch (state_) {
      case TrackerState::kArmed: check_alarm(); break;
      case TrackerState::kHoming: run_homing(); break;
      case TrackerState::kTracking: run_tracking(); break;
      case TrackerState::kParking: run_parking(); break;
      case TrackerState::kSlewing: run_slew(); break;
      default: break;
    }
    flush_tx();
  }

  // The next time poll() has something to do without a new event (for Board::idle()).
  [[nodiscard]] std::int64_t next_deadline_us() const {
    const std::int64_t d = state_deadline_us();
    if (!legacy_.holding()) return d;
    const std::int64_t hold_end = legacy_last_us_ + kLegacyHoldUs;  // labosat-v1 boundary
    return hold_end < d ? hold_end : d;
  }
  [[nodiscard]] std::int64_t state_deadline_us() const {
    const std::int64_t now = b_.micros();
    switch (state_) {
      case TrackerState::kHoming:
      case TrackerState::kParking: return next_step_us_ > now ? next_step_us_ : now + 1000;
      case TrackerState::kSlewing:
        if (jog_) return next_step_us_ > now ? next_step_us_ : now + 1000;  // constant-rate steps
        return now + cfg_.lookahead_us / 2;
      case TrackerState::kTracking: return now + cfg_.lookahead_us / 2;
      case TrackerState::kArmed: {
        const std::int64_t until = alarm_utc_ - b_.rtc_now();
        return now + (until < 1000 ? 1000 : (until > 1'000'000 ? 1'000'000 : until));
      }
      default: return now + 100'000;
    }
  }

  [[nodiscard]] TrackerState state() const { return state_; }
  [[nodiscard]] TrackerError last_error() const { return error_; }
  [[nodiscard]] std::uint32_t passes_done() const { return passes_done_; }
  [[nodiscard]] const PlanStore<B>& store() const { return store_; }
  [[nodiscard]] const LegacyBoard& legacy() const { return legacy_; }
  [[nodiscard]] PlanKind plan_kind() const { return kind_; }
  [[nodiscard]] Instant pass_start() const { return pass_start_; }
  [[nodiscard]] Instant alarm_time() const { return alarm_utc_; }
  [[nodiscard]] const std::int32_t* position() const { return pos_; }
  [[nodiscard]] const ExecutorStatus& executor_status() const { return exec_.status(); }
  // The board's mount (docs/board.md "The board's mount"): the one Easycomm, parking and the
  // labosat-v1 replay move in, and whose soft limits bound every move but a native pass's.
  [[nodiscard]] const MountConfig& mount() const { return plan_.header.mount; }
  // The axes in degrees (STATUS bytes 104..119): the position, and while a native plan runs,
  // the executor's reference now (where the plan wants the axes).
  LinkMotionStatus motion_status() const {
    LinkMotionStatus m;
    const auto udeg = [](double deg) {
      const double u = deg * 1e6;
      return u > 2.1e9 || u < -2.1e9 ? kLinkNoAngle : static_cast<std::int32_t>(u < 0 ? u - 0.5 : u + 0.5);
    };
    const bool plan_running = state_ == TrackerState::kTracking && kind_ == PlanKind::kNative;
    const std::int64_t now_plan = b_.micros() - offset_;
    for (int i = 0; i < 2; ++i) {
      m.position_udeg[i] = udeg(deg_from_usteps(axis_cfg(i), static_cast<double>(pos_[i])));
      if (plan_running) m.target_udeg[i] = udeg(deg_from_usteps(axis_cfg(i), exec_.reference(i, now_plan).pos_usteps));
    }
    return m;
  }
  // The GPS block of STATUS (a board without GPS: state none, nothing measured).
  LinkGpsStatus gps_status() const {
    LinkGpsStatus g;
    if constexpr (GpsBoard<B>) {
      const std::int64_t now = b_.micros();
      g.state = static_cast<std::uint8_t>(gps_.d.state(now));
      g.quality = gps_.d.quality();
      g.satellites = gps_.d.satellites();
      if (gps_.d.pps_seen()) {
        const std::int64_t age_ms = (now - gps_.d.last_pps_us()) / 1000;
        g.pps_age_ms = age_ms >= 0xFFFFFFFELL ? 0xFFFFFFFEu : static_cast<std::uint32_t>(age_ms);
      }
      g.rtc_ppm_milli = gps_.d.ppm_milli();
      const std::int64_t e = gps_.d.last_error_us();
      g.last_error_us = static_cast<std::int32_t>(e > INT32_MAX ? INT32_MAX : (e < -INT32_MAX ? -INT32_MAX : e));
      g.pps_edges = gps_.d.pps_edges();
      Geodetic p;
      if (gps_.d.position(now, &p)) {
        g.flags = static_cast<std::uint8_t>(g.flags | kGpsFlagPosition);
        g.lat_e7_deg = static_cast<std::int32_t>(p.lat_deg * 1e7 + (p.lat_deg < 0 ? -0.5 : 0.5));
        g.lon_e7_deg = static_cast<std::int32_t>(p.lon_deg * 1e7 + (p.lon_deg < 0 ? -0.5 : 0.5));
        g.height_mm = static_cast<std::int32_t>(p.height_m * 1e3 + (p.height_m < 0 ? -0.5 : 0.5));
      }
      if (gps_.d.rtc_set_by_gps()) g.flags = static_cast<std::uint8_t>(g.flags | kGpsFlagRtcFromGps);
      if (gps_.station) g.flags = static_cast<std::uint8_t>(g.flags | kGpsFlagStationFromGps);
    }
    return g;
  }
  LinkBoardStatus status() const {
    LinkBoardStatus s;
    s.firmware_version = kFirmwareVersion;
    s.board_id = b_.board_id();
    s.clock_utc_us = b_.rtc_now().utc_us;
    s.clock_valid = b_.rtc_valid() ? 1 : 0;
    s.state = static_cast<std::uint8_t>(state_);
    s.last_error = static_cast<std::uint8_t>(error_);
    s.plan_kind = static_cast<std::uint8_t>(kind_ == PlanKind::kNative ? source_kind_ : kind_);
    s.plan_id = store_.active() >= 0 ? store_.active_header().crc : 0;
    s.plan_seq = store_.active() >= 0 ? store_.active_header().seq : 0;
    s.pass_start_utc_us = kind_ != PlanKind::kNone ? pass_start_.utc_us : 0;
    s.pass_end_utc_us = kind_ != PlanKind::kNone ? pass_end_.utc_us : 0;
    s.alarm_utc_us = state_ == TrackerState::kArmed ? alarm_utc_.utc_us : 0;
    s.lead_s = cfg_.lead_s;
    if (kind_ != PlanKind::kNone) {
      const EnergyEstimate e = estimate_pass_energy(static_cast<double>(pass_end_ - pass_start_) * 1e-6,
                                                    static_cast<double>(cfg_.lead_s));
      s.motor_on_ms = static_cast<std::uint32_t>(e.motor_on_s * 1000.0);
    }
    s.position_usteps[0] = pos_[0];
    s.position_usteps[1] = pos_[1];
    s.storage_bytes = store_.slot_data_capacity();
    return s;
  }

 private:
  // ---- serial: native frames or the legacy upload -------------------------------------------
  void service_serial() {
    std::uint8_t buf[64];
    for (;;) {
      if (server_.pending()) return;  // a request awaits its reply; keep further bytes queued
      if (legacy_.active() && legacy_.waiting_for_app()) return;
      const std::size_t got = rx_n_ > rx_pos_ ? 0 : b_.serial_read(buf, sizeof buf);
      if (rx_n_ <= rx_pos_) {
        if (got == 0) return;
        for (std::size_t i = 0; i < got; ++i) rx_[i] = buf[i];
        rx_n_ = got;
        rx_pos_ = 0;
      }
      while (rx_pos_ < rx_n_) {
        const std::uint8_t byte = rx_[rx_pos_++];
        if (legacy_.active()) {
          legacy_last_us_ = b_.micros();
          legacy_.on_byte(byte);
          emit_legacy();
          if (legacy_.waiting_for_app()) {
            handle_legacy();
            if (legacy_.waiting_for_app()) return;
          }
          continue;
        }
        // The silence is measured when a byte arrives, not only when poll() next looks: an armed
        // board wakes once a second, so otherwise a byte 2.3 s after a native session would go
        // to the native decoder (and restart its timeout) before the timeout was seen.
        if (port_ != Port::kIdle && b_.micros() - port_last_us_ > cfg_.port_idle_timeout_us) {
          port_ = Port::kIdle;
          ec_parser_.reset();
        }
        port_last_us_ = b_.micros();
        // No Easycomm line holds a control byte (but blanks and line ends) or an 8-bit byte: one
        // ends the partial line and is classified as the first byte of a new message.
        if (port_ == Port::kEasycomm && !(byte == '\t' || byte == '\n' || byte == '\r' || (byte >= 0x20 && byte < 0x7F))) {
          ec_parser_.reset();
          port_ = Port::kIdle;
        }
        if (byte == kLabosatAck && (port_ == Port::kIdle || (port_ == Port::kNative && at_frame_start_)) &&
            state_ != TrackerState::kTracking && state_ != TrackerState::kHoming) {
          port_ = Port::kIdle;  // the port is idle again when the session ends
          legacy_.start();
          legacy_last_us_ = b_.micros();
          emit_legacy();
          continue;
        }
        if (port_ == Port::kIdle) {
          // First byte of a message. The native host opens every frame with a 00 delimiter (a
          // COBS code byte may be a letter, so a letter only starts a line outside a session).
          if (byte == 0 || byte >= 0x80) {
            port_ = Port::kNative;
          } else if (easycomm::classify_first_byte(byte) == easycomm::FirstByte::kEasycomm) {
            port_ = Port::kEasycomm;
          } else {
            continue;  // line noise
          }
        }
        if (port_ == Port::kEasycomm) {
          on_easycomm_byte(byte);
          if (ec_tx_n_ > 0) return;  // the reply goes out before the next request is read
          continue;
        }
        at_frame_start_ = byte == 0;
        if (server_.on_byte(byte) == LinkServer::Event::kRequest) {
          handle_request();
          if (server_.pending()) return;
        }
      }
    }
  }

  // The three protocols share the port's output. A native frame ends with its 00 delimiter but
  // does not start with one, so a host's receiver (LinkReceiver: everything since the last 00 is
  // one frame) takes a frame written right after Easycomm text or labosat-v1 reply bytes as
  // damaged and drops it; the host only learns the answer from its retransmission, if it makes
  // one (fuzz_board_link: a PLAN_COMMIT ok after a refused labosat-v1 session went unread). So
  // a native frame that follows such bytes is opened with a 00 (as the host opens every frame),
  // and they are never written into the middle of a native frame the TX buffer took only in part.
  void flush_tx() {
    if (ec_tx_n_ > 0 && !tx_in_frame_) {
      // One write for the whole reply line (clients read it with one recv()).
      if (b_.serial_write(ec_tx_, ec_tx_n_) > 0) {
        ec_tx_n_ = 0;
        tx_after_other_ = true;
      }
    }
    if (server_.tx_size() > 0 && tx_after_other_) {
      const std::uint8_t delimiter = 0;
      if (b_.serial_write(&delimiter, 1) == 1) tx_after_other_ = false;
    }
    while (server_.tx_size() > 0 && !tx_after_other_) {
      const std::size_t n = b_.serial_write(server_.tx_data(), server_.tx_size());
      if (n == 0) break;
      tx_in_frame_ = server_.tx_data()[n - 1] != 0;
      server_.consume_tx(n);
    }
    while (legacy_tx_pos_ < legacy_tx_n_ && !tx_in_frame_) {
      const std::size_t n = b_.serial_write(legacy_tx_ + legacy_tx_pos_, legacy_tx_n_ - legacy_tx_pos_);
      if (n == 0) break;
      legacy_tx_pos_ += n;
      tx_after_other_ = true;
    }
    if (legacy_tx_pos_ >= legacy_tx_n_) legacy_tx_pos_ = legacy_tx_n_ = 0;
  }

  void reply(LinkStatus st, const std::uint8_t* body = nullptr, std::size_t n = 0) {
    server_.reply(st, body, n);
  }
  void reply_u32(LinkStatus st, std::uint32_t v) {
    std::uint8_t b[4];
    link_put_u32(b, v);
    reply(st, b, 4);
  }
  // Status 3 names what the board is doing: body u8 state (PLAN_DATA: after its u32 offset).
  void reply_busy() {
    const std::uint8_t b[1] = {static_cast<std::uint8_t>(state_)};
    reply(LinkStatus::kBusy, b, 1);
  }
  // The abort mark (plan_store.hpp) follows disarmed_; the request is answered after its write
  // cycle, so an acknowledged ABORT survives a power cut. A mark that cannot be written: error
  // "storage" (the abort itself holds until the next reboot).
  void persist_disarmed() {
    if (store_.active() < 0) return;
    const std::int64_t until = b_.micros() + 50'000;
    while (b_.eeprom_write_busy() && b_.micros() < until) b_.idle(until);
    bool ok = store_.write_mark(disarmed_);
    while (ok && b_.eeprom_write_busy() && b_.micros() < until) b_.idle(until);
    ok = ok && !b_.eeprom_write_busy() && !b_.eeprom_write_failed() && store_.read_mark() == disarmed_;
    if (!ok) error_ = TrackerError::kStorage;
  }
  // A stop (ABORT, Easycomm SA/SE): the stored plan, if any, is disarmed.
  void disarm() {
    const bool was = disarmed_;
    disarmed_ = kind_ != PlanKind::kNone;
    state_ = TrackerState::kAborted;
    if (disarmed_ && !was) persist_disarmed();
  }
  // A native plan is being executed from the EEPROM (the bus must stay free for its reads).
  [[nodiscard]] bool streaming() const {
    return kind_ == PlanKind::kNative && (state_ == TrackerState::kHoming || state_ == TrackerState::kTracking);
  }
  [[nodiscard]] bool moving() const {
    return state_ == TrackerState::kHoming || state_ == TrackerState::kTracking ||
           state_ == TrackerState::kParking || state_ == TrackerState::kSlewing;
  }

  // ---- Easycomm II (core/link/include/lazo/link/easycomm.hpp) -----------------------------------------------
  void on_easycomm_byte(std::uint8_t byte) {
    const char c = static_cast<char>(byte);
    easycomm::Request r;
    bool ready = false;
    ec_parser_.feed(&c, 1, &r, &ready);
    if (byte == '\n' || byte == '\r') port_ = Port::kIdle;  // between lines: classify again
    if (!ready) return;
    ++ec_lines_;
    const bool pass = state_ == TrackerState::kTracking || state_ == TrackerState::kHoming;
    const bool jog = r.move_up || r.move_down || r.move_left || r.move_right;
    if ((r.stop_az || r.stop_el || r.reset) && (state_ == TrackerState::kSlewing || state_ == TrackerState::kParking)) {
      if (jog_ && !r.reset && r.stop_az != r.stop_el) {
        // One axis of a jog stops; the other goes on (run_slew ends the move when neither moves).
        target_[r.stop_az ? 0 : 1] = pos_[r.stop_az ? 0 : 1];
      } else {
        // Immediate stop (like ABORT, no deceleration ramp; the stored plan is disarmed as by
        // ABORT). RESET stops too (docs).
        stop_motion();
        jog_ = false;
        ec_deferred_ = false;
        disarm();
      }
    }
    if (r.park && !pass) {
      jog_ = false;
      start_park();
    }
    if ((r.set_az || r.set_el) && !pass) {
      if (jog_) {  // a set point ends a jog: from where it stopped, as the state before the jog
        stop_motion();
        jog_ = false;
        state_ = before_move_;
      }
      start_slew(r);
    }
    if (jog && !pass && !r.park && !r.set_az && !r.set_el) start_jog(r);
    char out[easycomm::kMaxReplyBytes];
    const std::size_t k = easycomm::format_reply(r, position_deg(), kFirmwareVersionText, out, sizeof out);
    for (std::size_t i = 0; i < k; ++i) ec_tx_[i] = static_cast<std::uint8_t>(out[i]);
    ec_tx_n_ = k;
  }
  // The axis angles from the step counts; the azimuth as Easycomm clients expect it, 0..360
  // (a cable-wrap position -90 or 270 is written 270.0; one that rounds to 360.0 is 0.0).
  [[nodiscard]] easycomm::Position position_deg() const {
    double az = static_cast<double>(pos_[0]) * axis_cfg(0).deg_per_microstep();
    az -= 360.0 * static_cast<double>(static_cast<std::int64_t>(az / 360.0));
    if (az < 0) az += 360.0;
    if (az >= 359.95) az -= 360.0;
    return easycomm::Position{az, static_cast<double>(pos_[1]) * axis_cfg(1).deg_per_microstep()};
  }
  // The equivalent of an Easycomm azimuth (any turn) inside the soft limits nearest the present
  // position: the shorter way round when both ways are inside, never more than one turn. false:
  // no equivalent inside the limits.
  bool azimuth_target(double deg, double* out) const {
    const AxisConfig& a = axis_cfg(0);
    if (!(deg > -1e6 && deg < 1e6)) return false;
    const double now = static_cast<double>(pos_[0]) * a.deg_per_microstep();
    double t = deg - 360.0 * static_cast<double>(static_cast<std::int64_t>((deg - now) / 360.0));
    while (t - now > 180.0) t -= 360.0;
    while (t - now < -180.0) t += 360.0;
    // t is the nearest equivalent (|t - now| <= 180); if it is outside, the other way round.
    if (t >= a.min_deg && t <= a.max_deg) return *out = t, true;
    const double other = t > now ? t - 360.0 : t + 360.0;
    if (other >= a.min_deg && other <= a.max_deg) return *out = other, true;
    return false;
  }
  // The last microstep inside the soft limit of axis i (max: hi, min: !hi).
  [[nodiscard]] std::int32_t limit_usteps(int i, bool hi) const {
    const AxisConfig& a = axis_cfg(i);
    const double u = (hi ? a.max_deg : a.min_deg) / a.deg_per_microstep();
    const double lim = 2147483647.0;
    const double c = u > lim ? lim : (u < -lim ? -lim : u);
    auto k = static_cast<std::int32_t>(c);  // toward zero
    if (hi && static_cast<double>(k) > c + 1e-9) --k;
    if (!hi && static_cast<double>(k) < c - 1e-9) ++k;
    return k;
  }
  // A jog (Hamlib M: MU/MD/ML/MR): constant rate (the park rate, home_rate_deg_s) towards the
  // axis's soft limit, until SA/SE/RESET, a set point, PARK or the limit. A second jog while one
  // runs adds or turns that axis; one during a set-point move or a park stops it first.
  void start_jog(const easycomm::Request& r) {
    // Like a set point, no jog from outside the soft limits (error: the elevation is lost
    // after a homing timeout; PARK brings it back).
    for (int i = 0; i < 2; ++i)
      if (pos_[i] < limit_usteps(i, false) || pos_[i] > limit_usteps(i, true)) return;
    const bool cont = state_ == TrackerState::kSlewing && jog_;
    const bool was_moving = state_ == TrackerState::kSlewing || state_ == TrackerState::kParking;
    if (!cont && was_moving) {
      stop_motion();
      ec_deferred_ = false;
    }
    if (!was_moving) before_move_ = state_;  // the jog ends in the state it began in
    if (!cont) {
      target_[0] = pos_[0];
      target_[1] = pos_[1];
    }
    if (r.move_left != r.move_right) target_[0] = limit_usteps(0, r.move_right);
    if (r.move_up != r.move_down) target_[1] = limit_usteps(1, r.move_up);
    if (cont) return;
    if (target_[0] == pos_[0] && target_[1] == pos_[1]) {
      if (was_moving) end_move();  // at the limit already: the stopped move ends here
      return;
    }
    b_.drivers_on(true);
    next_step_us_ = b_.micros() + kDriverWakeUs;
    b_.rtc_clear_alarm();
    jog_ = true;
    state_ = TrackerState::kSlewing;
  }
  // A set-point move: the executor's pre-positioning (trapezoidal, 80 % of the axis limits) to a
  // one-keyframe plan at the target, inside the soft limits; a set outside them is ignored.
  void start_slew(const easycomm::Request& r) {
    if (state_ == TrackerState::kSlewing || state_ == TrackerState::kParking) {
      if (!b_.step_queue_empty()) {  // let the queued steps land, then start from rest
        ec_defer_ = r;
        ec_deferred_ = true;
        return;
      }
    }
    std::int32_t target[2] = {pos_[0], pos_[1]};
    const bool set[2] = {r.set_az, r.set_el};
    const double deg[2] = {r.az_deg, r.el_deg};
    double t_s = 0;
    for (int i = 0; i < 2; ++i) {
      if (!set[i]) continue;
      const AxisConfig& a = axis_cfg(i);
      double want = deg[i];
      if (i == 0 && !azimuth_target(deg[i], &want)) continue;  // any turn: the nearest inside
      if (!(want >= a.min_deg && want <= a.max_deg)) continue;
      const double u = want / a.deg_per_microstep();
      target[i] = static_cast<std::int32_t>(u < 0 ? u - 0.5 : u + 0.5);
      if (target[i] > limit_usteps(i, true)) target[i] = limit_usteps(i, true);
      if (target[i] < limit_usteps(i, false)) target[i] = limit_usteps(i, false);
      // time of the trapezoid at 80 % rate / accel, bounded above: d / v + v / a
      const double v = 0.8 * a.max_rate_deg_s, acc = 0.8 * a.max_accel_deg_s2;
      const double d = (want - static_cast<double>(pos_[i]) * a.deg_per_microstep());
      const double t = (d < 0 ? -d : d) / v + v / acc;
      if (t > t_s) t_s = t;
    }
    if (target[0] == pos_[0] && target[1] == pos_[1]) return;
    slew_kf_.t_us = static_cast<std::int64_t>(t_s * 1e6) + 100'000;
    slew_kf_.pos_usteps[0] = target[0];
    slew_kf_.pos_usteps[1] = target[1];
    slew_kf_.rate_usteps_s[0] = slew_kf_.rate_usteps_s[1] = 0.0f;
    slew_plan_ = PlanView{};
    if (kind_ == PlanKind::kNative) slew_plan_.header = plan_.header;
    else slew_plan_.header.mount = plan_.header.mount;  // the board's mount (load_mount)
    slew_plan_.header.time_bias_s = 0;
    slew_plan_.keyframes = &slew_kf_;
    slew_plan_.keyframe_count = 1;
    slew_plan_.windows = nullptr;
    slew_plan_.window_count = 0;
    const std::int32_t start[2] = {pos_[0], pos_[1]};
    if (!exec_.reset(slew_plan_, start, 0)) return;  // start outside the soft limits: no move
    if (state_ != TrackerState::kSlewing && state_ != TrackerState::kParking) before_move_ = state_;
    b_.drivers_on(true);
    offset_ = b_.micros() + kDriverWakeUs;
    b_.rtc_clear_alarm();
    jog_ = false;
    state_ = TrackerState::kSlewing;
  }
  void run_slew() {
    if (jog_) {
      if (move_towards_target() && b_.step_queue_empty()) {
        jog_ = false;
        end_move();
      }
      return;
    }
    const std::int64_t horizon = b_.micros() - offset_ + cfg_.lookahead_us;
    StepEvent ev{};
    while (b_.step_queue_free() > 0 && exec_.next(horizon, &ev)) push_step(ev.axis, ev.dir, ev.t_us + offset_);
    if (exec_.done() && b_.step_queue_empty()) end_move();
  }
  // A slew or a park reached its target: start the set-point that arrived meanwhile, if it
  // moves anything; otherwise drivers off and back to the state before the move: a pass that
  // was armed is re-armed (it still runs at its time); an aborted plan stays aborted and an
  // error stays (a move never arms a plan). (A deferred set that needs no move, e.g. the same
  // target again, must not leave the drivers on: fuzz_board_stream checks it.)
  void end_move() {
    b_.drivers_on(false);
    if (ec_deferred_) {
      ec_deferred_ = false;
      state_ = before_move_;
      start_slew(ec_defer_);
      if (state_ == TrackerState::kSlewing) return;
    }
    if (disarmed_ || before_move_ == TrackerState::kAborted) {
      state_ = TrackerState::kAborted;
      return;
    }
    if (before_move_ == TrackerState::kError) {
      state_ = TrackerState::kError;
      return;
    }
    arm();  // a stored pass still runs at its time
    if (state_ == TrackerState::kNoPlan && kind_ != PlanKind::kNone) state_ = TrackerState::kDone;
  }

  void handle_request() {
    const LinkFrame& f = server_.request();
    const std::uint8_t* p = f.payload;
    switch (static_cast<LinkType>(f.type)) {
      case LinkType::kHello: {
        LinkHello h;
        h.board_id = b_.board_id();
        h.storage_bytes = store_.slot_data_capacity();
        h.firmware_version = kFirmwareVersion;
        h.capabilities = kCapNativePlan | kCapLabosatPlan | kCapTimeSync | kCapResume | kCapLegacyProtocol |
                         (Mem::elements_mode ? kCapElements : 0u);
        std::uint8_t body[kLinkHelloBytes];
        link_encode_hello(h, body);
        reply(LinkStatus::kOk, body, sizeof body);
        return;
      }
      case LinkType::kTimeGet: {
        std::uint8_t body[9];
        link_put_i64(body, b_.rtc_now().utc_us);
        body[8] = b_.rtc_valid() ? 1 : 0;
        reply(LinkStatus::kOk, body, sizeof body);
        return;
      }
      case LinkType::kTimeSet: {
        if (f.size != 8) return reply(LinkStatus::kBadRequest);
        if (moving()) return reply_busy();
        b_.rtc_set(Instant{link_get_i64(p)});
        if constexpr (GpsBoard<B>) gps_.d.rtc_changed();
        if (state_ == TrackerState::kArmed || state_ == TrackerState::kNoPlan) arm();
        return reply(LinkStatus::kOk);
      }
      case LinkType::kStatus: {
        std::uint8_t body[kLinkStatusMotionOffset + kLinkStatusMotionBytes];
        link_encode_status(status(), body);
        link_encode_status_gps(gps_status(), body + kLinkStatusGpsOffset);
        link_encode_status_motion(motion_status(), body + kLinkStatusMotionOffset);
        return reply(LinkStatus::kOk, body, sizeof body);
      }
      case LinkType::kConfig: {
        if (f.size != 4) return reply(LinkStatus::kBadRequest);
        const std::uint32_t lead = link_get_u32(p);
        if (lead < 5 || lead > 3600) return reply(LinkStatus::kBadRequest);
        if (moving()) return reply_busy();
        cfg_.lead_s = lead;
        if (state_ == TrackerState::kArmed) arm();
        return reply(LinkStatus::kOk);
      }
      case LinkType::kPlanBegin: {
        if (f.size != 9) return reply(LinkStatus::kBadRequest);
        if (moving()) return reply_busy();
        const std::uint32_t len = link_get_u32(p), crc = link_get_u32(p + 4);
        const auto kind = static_cast<PlanKind>(p[8]);
        if (kind != PlanKind::kNative && kind != PlanKind::kLabosat) return reply(LinkStatus::kBadRequest);
        if (len > store_.slot_data_capacity()) return reply(LinkStatus::kTooLarge);
        // The same plan again after a disconnect: resume where the acknowledged data ended.
        if (transfer_ && store_.length() == len && store_.crc() == crc && store_.kind() == kind &&
            !store_.failed()) {
          return reply_u32(LinkStatus::kOk, acked_);
        }
        if (!store_.begin(len, crc, kind)) return reply(LinkStatus::kTooLarge);
        transfer_ = true;
        acked_ = 0;
        return reply_u32(LinkStatus::kOk, 0);
      }
      case LinkType::kPlanData: {
        if (!transfer_) return reply(LinkStatus::kNoTransfer);
        if (f.size < 5) return reply(LinkStatus::kBadRequest);
        // The running plan is read from the EEPROM: no page writes while it executes.
        if (streaming()) {
          std::uint8_t b[5];
          link_put_u32(b, acked_);
          b[4] = static_cast<std::uint8_t>(state_);
          return reply(LinkStatus::kBusy, b, sizeof b);
        }
        const std::uint32_t off = link_get_u32(p);
        const std::size_t n = f.size - 4;
        if (off != acked_ || off + n > store_.length()) return reply_u32(LinkStatus::kBadOffset, acked_);
        if (!store_.append(p + 4, n)) return reply_u32(LinkStatus::kBadOffset, acked_);
        transfer_writing_ = true;
        data_n_ = static_cast<std::uint32_t>(n);
        service_transfer();
        return;  // replied when the pages are written
      }
      case LinkType::kPlanCommit: {
        if (!transfer_) return reply(LinkStatus::kNoTransfer);
        // Loading the new plan replaces the one in RAM: never while it is being executed (the
        // bytes stay in the other slot; commit again after the pass or an abort).
        if (moving()) return reply_busy();
        if (acked_ != store_.length()) return reply_u32(LinkStatus::kIncomplete, acked_);
        commit_stage_ = 1;
        service_commit();
        return;
      }
      case LinkType::kStart: {
        if (moving()) return reply_busy();
        if (kind_ == PlanKind::kNone) return reply(LinkStatus::kNoPlan);
        if (!b_.rtc_valid()) return reply(LinkStatus::kClockNotSet);
        if (b_.rtc_now() >= pass_end_) return reply(LinkStatus::kPlanInPast);
        if (disarmed_) {
          disarmed_ = false;
          persist_disarmed();
        }
        arm();
        return reply(LinkStatus::kOk);
      }
      case LinkType::kAbort: {
        stop_motion();
        b_.rtc_clear_alarm();
        disarm();
        return reply(LinkStatus::kOk);
      }
      case LinkType::kPark: {
        if (state_ == TrackerState::kTracking || state_ == TrackerState::kHoming) return reply_busy();
        start_park();
        return reply(LinkStatus::kOk);
      }
      default:
        if constexpr (Mem::elements_mode) {
          if (handle_elements_request(f)) return;
        }
        return reply(LinkStatus::kUnknownType);
    }
  }

  void service_transfer() {
    store_.poll();
    if (store_.failed()) {
      transfer_writing_ = false;
      transfer_ = false;
      error_ = TrackerError::kStorage;
      return reply_u32(LinkStatus::kStorageFailed, acked_);
    }
    if (store_.busy() && store_.received() != store_.length()) return;
    if (store_.received() == store_.length() && !store_.all_written()) {
      store_.poll();
      if (!store_.all_written()) return;
    }
    transfer_writing_ = false;
    acked_ += data_n_;
    reply_u32(LinkStatus::kOk, acked_);
  }

  void service_commit() {
    if (commit_stage_ == 1) {
      if (!store_.all_written()) {
        store_.poll();
        if (store_.failed()) return commit_fail(LinkStatus::kStorageFailed);
        return;
      }
      if (store_.readback_crc() != store_.crc()) return commit_fail(LinkStatus::kCrcMismatch);
      // The plan must also load: decode it from the new slot before making it active.
      if (!load_from(false)) {
        load_active();  // back to the stored plan
        return commit_fail(LinkStatus::kBadPlan);
      }
      if (!store_.write_header()) {
        load_active();  // RAM holds the new plan decoded above: back to the stored one
        error_ = TrackerError::kStorage;
        return commit_fail(LinkStatus::kStorageFailed);
      }
      commit_stage_ = 2;
      return;
    }
    const int d = store_.header_done();
    if (d == 0) return;
    commit_stage_ = 0;
    transfer_ = false;
    if (d < 0) {
      load_active();
      error_ = TrackerError::kStorage;
      return reply(LinkStatus::kStorageFailed);
    }
    error_ = TrackerError::kNone;
    load_active();  // a native plan carries the mount: it becomes the board's (EEPROM)
    disarmed_ = false;  // a new plan (its own sequence number: the old abort mark does not apply)
    arm();
    std::uint8_t body[8 + sizeof commit_tail_];
    link_put_u32(body, store_.active_header().crc);
    link_put_u32(body + 4, store_.active_header().seq);
    for (std::size_t i = 0; i < commit_tail_n_; ++i) body[8 + i] = commit_tail_[i];
    reply(LinkStatus::kOk, body, 8 + commit_tail_n_);
    commit_tail_n_ = 0;
  }
  void commit_fail(LinkStatus st) {
    commit_stage_ = 0;
    commit_tail_n_ = 0;
    transfer_ = false;
    reply(st);
  }

  // ---- the board's mount (docs/board.md "The board's mount") ---------------------------------
  // The reference design's mount: 400 full steps x 1/16, direct drive, 30 deg/s, 20 deg/s^2,
  // az -270..270, el 0..90, homes 0 (= lazo::reference_mount_config(); test
  // EasycommMount.DefaultMountIsTheReferenceMount).
  static MountConfig default_mount() {
    MountConfig m;  // AxisConfig's defaults are the reference axis but for the limits
    m.axis[1].min_deg = 0;
    m.axis[1].max_deg = 90;
    return m;
  }
  // The active native plan's mount is the last one given (every later one came with a later
  // plan); it is kept in the EEPROM's mount area for when a labosat-v1 plan, or none, is active.
  // Otherwise the stored mount, else the default. It lives in plan_.header.mount (no native plan
  // is loaded then: the STM32 CB image has no RAM for a second MountConfig); called at the end
  // of every load_active().
  void load_mount() {
    if (kind_ == PlanKind::kNative) {
      // No write while the mount moves (the running plan's reads); none when it is there already.
      if (!moving() && store_.mount_area_free()) store_.write_mount(plan_.header.mount);
      return;
    }
    MountConfig m;
    plan_.header.mount = store_.read_mount(&m) ? m : default_mount();
  }

  // ---- the stored plan ------------------------------------------------------------------------
  void load_active() {
    kind_ = PlanKind::kNone;
    if (store_.active() >= 0 && !load_from(true)) {
      kind_ = PlanKind::kNone;
      error_ = TrackerError::kBadStoredPlan;
    }
    load_mount();
  }
  // Checks the active (true) or the newly written (false) plan. Both kinds stay in EEPROM: a
  // native plan is opened as a stream (every CRC, the header, every keyframe and the windows
  // checked; the executor then decodes the keyframes from the EEPROM as it goes), a labosat
  // plan is replayed from there a few words at a time.
  bool read_plan(bool active, std::uint32_t off, std::uint8_t* out, std::size_t n) {
    return active ? store_.read_active(off, out, n) : store_.read_new(off, out, n);
  }
  static bool read_stream(const void* ctx, std::size_t off, std::uint8_t* out, std::size_t n) {
    auto* t = static_cast<Tracker*>(const_cast<void*>(ctx));
    return t->read_plan(t->stream_active_, static_cast<std::uint32_t>(off), out, n);
  }
  bool load_from(bool active) {
    kind_ = PlanKind::kNone;
    const std::uint32_t len = active ? store_.active_header().length : store_.length();
    const PlanKind kind = active ? store_.active_header().kind : store_.kind();
    if (kind == PlanKind::kNative || kind == PlanKind::kElements) {
      stream_active_ = active;
      PlanSource src;
      src.read = &Tracker::read_stream;
      src.ctx = this;
      src.size = len;
      const auto v = open_plan(src, win_, Mem::windows);
      if (!v) return false;
      plan_ = *v;
      // The executor must accept it (limits, config) before it is stored.
      const std::int32_t start[2] = {0, 0};
      if (!exec_.reset(plan_, start, plan_.first.t_us - 1'000'000)) return false;
      pass_start_ = plan_.header.start + plan_.first.t_us;
      pass_end_ = plan_.header.start + plan_.last.t_us;
    } else if (kind == PlanKind::kLabosat) {
      std::uint8_t hdr[kLabosatSlotHeaderBytes];
      if (!read_plan(active, 0, hdr, sizeof hdr) || !parse_labosat_slot_header(hdr, len, &lab_)) return false;
      // Word times must not decrease (the replay relies on it).
      std::uint8_t buf[64];
      std::uint32_t prev = 0;
      for (std::uint32_t i = 0; i < lab_.word_count; i += 16) {
        const std::uint32_t k = lab_.word_count - i < 16 ? lab_.word_count - i : 16;
        if (!read_plan(active, kLabosatSlotHeaderBytes + 4 * i, buf, 4 * k)) return false;
        for (std::uint32_t j = 0; j < k; ++j) {
          const std::uint32_t t = get_u32_be(buf + 4 * j) >> 8;
          if (t < prev) return false;
          prev = t;
        }
      }
      pass_start_ = Instant::from_unix_s(lab_.reference_time_s);
      pass_end_ = pass_start_ + static_cast<std::int64_t>(prev) * 1000;
    } else {
      return false;
    }
    kind_ = kind == PlanKind::kElements ? PlanKind::kNative : kind;  // executed as a native plan
    source_kind_ = kind;
    return true;
  }

  void arm() {
    if (kind_ == PlanKind::kNone) {
      state_ = TrackerState::kNoPlan;
      return;
    }
    if (!b_.rtc_valid()) {
      error_ = TrackerError::kClockNotSet;
      state_ = TrackerState::kNoPlan;
      return;
    }
    alarm_utc_ = pass_start_ - static_cast<std::int64_t>(cfg_.lead_s) * kMicrosPerSecond;
    if (b_.rtc_now() >= pass_end_) {
      b_.rtc_clear_alarm();
      state_ = TrackerState::kNoPlan;
      return;
    }
    b_.rtc_set_alarm(alarm_utc_);
    state_ = TrackerState::kArmed;
  }

  void check_alarm() {
    if (!b_.rtc_alarm_fired() && b_.rtc_now() < alarm_utc_) return;
    b_.rtc_clear_alarm();
    if (b_.rtc_now() >= pass_end_) {
      error_ = TrackerError::kPassMissed;
      state_ = TrackerState::kError;
      return;
    }
    b_.drivers_on(true);
    motion_t0_ = b_.micros() + kDriverWakeUs;
    next_step_us_ = motion_t0_;
    state_ = TrackerState::kHoming;
  }

  // The native plan's mount while one is loaded, else the board's (labosat-v1 words are driver
  // steps of that mount: the default one has 0.05625 deg steps and direction +1, as before).
  [[nodiscard]] const AxisConfig& axis_cfg(int i) const { return plan_.header.mount.axis[i]; }
  [[nodiscard]] std::int64_t step_interval_us(int axis) const {
    const double per = axis_cfg(axis).deg_per_microstep();
    const double us = per / cfg_.home_rate_deg_s * 1e6;
    return us < 50.0 ? 50 : static_cast<std::int64_t>(us);
  }
  [[nodiscard]] std::int32_t home_usteps() const {
    const AxisConfig& a = axis_cfg(1);
    const double s = a.home_deg / a.deg_per_microstep();
    return static_cast<std::int32_t>(s < 0 ? s - 0.5 : s + 0.5);
  }
  bool push_step(int axis, int dir, std::int64_t t_us) {
    // The mount's soft limits bound every move (a step towards the inside is always allowed),
    // but homing (the elevation is unknown until the switch) and a native pass (its executor
    // keeps the plan's limits, which are this mount's).
    if (state_ != TrackerState::kHoming && !(state_ == TrackerState::kTracking && kind_ == PlanKind::kNative)) {
      const std::int32_t to = pos_[axis] + dir;
      if ((dir > 0 && to > limit_usteps(axis, true)) || (dir < 0 && to < limit_usteps(axis, false))) return false;
    }
    const int mdir = motor_direction(axis_cfg(axis), dir);
    if (!b_.step_push(BoardStep{t_us, static_cast<std::uint8_t>(axis), static_cast<std::int8_t>(mdir)})) return false;
    pos_[axis] += dir;
    return true;
  }

  void run_homing() {
    const std::int64_t now = b_.micros();
    if (b_.home_switch()) {
      if (!b_.step_queue_empty()) return;  // the step in flight lands first
      pos_[1] = home_usteps();
      begin_tracking();
      return;
    }
    if (now - motion_t0_ > cfg_.home_timeout_us) {
      stop_motion();
      error_ = TrackerError::kHomeTimeout;
      state_ = TrackerState::kError;
      return;
    }
    if (now < next_step_us_ || !b_.step_queue_empty()) return;
    push_step(1, -1, now);
    next_step_us_ = now + step_interval_us(1);
  }

  void begin_tracking() {
    const Instant utc0 = b_.rtc_now();
    const std::int64_t m0 = b_.micros();
    // micros = plan clock + offset_ (plan clock: us after the plan's start instant)
    const Instant origin = kind_ == PlanKind::kNative ? plan_.header.start : pass_start_;
    offset_ = m0 - (utc0 - origin);
    if (kind_ == PlanKind::kNative) {
      const std::int32_t start[2] = {pos_[0], pos_[1]};
      if (!exec_.reset(plan_, start, (utc0 - origin) + kDriverWakeUs)) {
        stop_motion();
        error_ = TrackerError::kExecutor;
        state_ = TrackerState::kError;
        return;
      }
    } else {
      // labosat: move to the start position at the homing rate, then replay the words.
      target_[0] = lab_.start_az_steps;
      target_[1] = lab_.start_el_steps;
      next_step_us_ = m0;
      lab_next_ = 0;
      lab_pending_[0] = lab_pending_[1] = 0;
      lab_next_t_ = 0;
    }
    state_ = TrackerState::kTracking;
  }

  void run_tracking() {
    if (kind_ == PlanKind::kNative) {
      const std::int64_t horizon = b_.micros() - offset_ + cfg_.lookahead_us;
      StepEvent ev{};
      while (b_.step_queue_free() > 0 && exec_.next(horizon, &ev)) {
        push_step(ev.axis, ev.dir, ev.t_us + offset_);
      }
      if (exec_.stream_failed()) {  // an EEPROM read of the running plan failed
        stop_motion();
        error_ = TrackerError::kBadStoredPlan;
        state_ = TrackerState::kError;
        return;
      }
      if (exec_.done() && b_.step_queue_empty()) finish_pass();
      return;
    }
    run_labosat();
  }

  // Constant-rate move towards target_ (both axes); true when there.
  bool move_towards_target() {
    const std::int64_t now = b_.micros();
    if (now < next_step_us_) return false;
    bool moved = false;
    for (int i = 0; i < 2; ++i) {
      if (pos_[i] == target_[i] || b_.step_queue_free() == 0) continue;
      if (!push_step(i, target_[i] > pos_[i] ? 1 : -1, now)) {
        target_[i] = pos_[i];  // the soft limit: no further
        continue;
      }
      moved = true;
    }
    if (!moved) return pos_[0] == target_[0] && pos_[1] == target_[1];
    next_step_us_ = now + (step_interval_us(0) > step_interval_us(1) ? step_interval_us(0) : step_interval_us(1));
    return false;
  }

  void run_labosat() {
    // Positioning first (before the reference time), then each word's steps at its time.
    if (lab_next_ == 0 && lab_pending_[0] == 0 && lab_pending_[1] == 0 &&
        (pos_[0] != target_[0] || pos_[1] != target_[1])) {
      move_towards_target();
      return;
    }
    const std::int64_t now_plan = b_.micros() - offset_;
    for (;;) {
      if (lab_pending_[0] == 0 && lab_pending_[1] == 0) {
        if (lab_next_ >= lab_.word_count) break;
        std::uint8_t w[4];
        if (!store_.read_active(kLabosatSlotHeaderBytes + 4 * lab_next_, w, 4)) {
          stop_motion();
          error_ = TrackerError::kBadStoredPlan;
          state_ = TrackerState::kError;
          return;
        }
        const LabosatSteps s = labosat_steps(lab_, get_u32_be(w));
        ++lab_next_;
        lab_pending_[0] = s.az;
        lab_pending_[1] = s.el;
        lab_next_t_ = static_cast<std::int64_t>(s.time_ms) * 1000;
        if (s.az == 0 && s.el == 0) continue;  // a word without steps: the next one (it held the replay a poll)
      }
      if (lab_next_t_ > now_plan + cfg_.lookahead_us) return;
      bool pushed = false;
      for (int i = 0; i < 2; ++i) {
        if (lab_pending_[i] == 0 || b_.step_queue_free() == 0) continue;
        const int dir = lab_pending_[i] > 0 ? 1 : -1;
        push_step(i, dir, lab_next_t_ + offset_);
        lab_pending_[i] -= dir;
        pushed = true;
      }
      if (!pushed) return;  // queue full
      lab_next_t_ += cfg_.legacy_step_gap_us;
    }
    if (b_.step_queue_empty()) finish_pass();
  }

  void finish_pass() {
    b_.drivers_on(false);
    ++passes_done_;
    state_ = TrackerState::kDone;
  }

  // Stops where the steps already queued end: they are at most the look-ahead ahead of their
  // time, so they are let run out before the drivers go off, and the position the app counted
  // (pos_, what STATUS and Easycomm report) stays the motors'. Dropping them (drivers off clears
  // the queue) left it up to lookahead_us of steps ahead of the motors (fuzz_board_stream).
  void stop_motion() {
    const std::int64_t until = b_.micros() + cfg_.lookahead_us + 2'000;
    while (!b_.step_queue_empty() && b_.micros() < until) b_.idle(until);
    b_.step_clear();  // nothing is left unless a step was queued beyond the look-ahead
    b_.drivers_on(false);
  }

  void start_park() {
    if (kind_ == PlanKind::kNone && !b_.rtc_valid()) {
      // Parking only needs positions; no plan is fine (labosat step size assumed).
    }
    if (state_ != TrackerState::kSlewing && state_ != TrackerState::kParking) before_move_ = state_;
    b_.drivers_on(true);
    jog_ = false;
    target_[0] = 0;
    target_[1] = home_usteps();
    next_step_us_ = b_.micros() + kDriverWakeUs;
    state_ = TrackerState::kParking;
  }
  void run_parking() {
    if (move_towards_target() && b_.step_queue_empty()) end_move();
  }

  // ---- elements mode: records in, the board plans the pass, the plan path stores it ----------
  // true: the request was an elements-mode request (answered or being answered).
  bool handle_elements_request(const LinkFrame& f) {
    const std::uint8_t* p = f.payload;
    if (f.type == static_cast<std::uint8_t>(LinkType::kRecord)) {
      if (f.size < kRecordFrameBytes) return reply(LinkStatus::kBadRequest), true;
      if (moving()) return reply_busy(), true;
      Result<std::size_t, RecordError> r = fail(RecordError{RecordErrorCode::kWrongKind});
      std::uint8_t bit = 0;
      if (p[3] == kRecordKindElements) {
        r = decode_element_record(p, f.size, &elements_);
        bit = 1;
      } else if (p[3] == kRecordKindStation) {
        r = decode_station_record(p, f.size, &station_rec_);
        bit = 2;
      } else if (p[3] == kRecordKindMount) {
        r = decode_mount_record(p, f.size, &mount_rec_);
        bit = 4;
      } else {
        r = decode_element_record(p, f.size, &elements_);  // reports the magic / kind error
      }
      if (!r || *r != f.size) {
        have_records_ = static_cast<std::uint8_t>(have_records_ & ~bit);
        const std::uint8_t body[2] = {static_cast<std::uint8_t>(r ? RecordErrorCode::kLengthMismatch : r.error().code),
                                      static_cast<std::uint8_t>(r ? RecordField::kNone : r.error().field)};
        return reply(LinkStatus::kBadRecord, body, sizeof body), true;
      }
      have_records_ = static_cast<std::uint8_t>(have_records_ | bit);
      return reply(LinkStatus::kOk), true;
    }
    if (f.type != static_cast<std::uint8_t>(LinkType::kPlanElements)) return false;
    if (f.size != 0) return reply(LinkStatus::kBadRequest), true;
    if (moving()) return reply_busy(), true;
    if (transfer_ || commit_stage_ != 0) return reply(LinkStatus::kBusy), true;
    if (have_records_ != 7) return reply(LinkStatus::kNoRecords), true;
    if (!b_.rtc_valid()) return reply(LinkStatus::kClockNotSet), true;
    // The planner streams the plan into the inactive slot, page by page (plan_onboard_stream:
    // no keyframe array, no plan buffer); its windows go to win_, so the stored plan is
    // reloaded afterwards. Nothing is committed unless the whole plan was written and patched.
    if (!store_.begin_stream(PlanKind::kElements)) return reply(LinkStatus::kStorageFailed), true;
    OnboardStreamOutput out;
    out.sink.write = &Tracker::elements_sink;
    out.sink.ctx = this;
    out.windows = win_;
    out.window_capacity = Mem::windows;
    const auto r = plan_onboard_stream(elements_, station_rec_, mount_rec_, b_.rtc_now(), OnboardSettings{}, &out);
    if (!r) {
      load_active();
      if (store_.failed()) {
        error_ = TrackerError::kStorage;
        return reply(LinkStatus::kStorageFailed), true;
      }
      error_ = TrackerError::kElementsPlan;
      const std::uint8_t body[1] = {static_cast<std::uint8_t>(r.error().code)};
      return reply(r.error().code == OnboardErrorCode::kNoPass ? LinkStatus::kNoPass : LinkStatus::kPlanFailed, body,
                   sizeof body), true;
    }
    // The last partial page, then the two length fields the encoder could only know at the end.
    bool stored = store_.finish_stream(static_cast<std::uint32_t>(r->plan_bytes)) && wait_store();
    for (const PlanPatch& pt : out.patches) {
      stored = stored && store_.patch(static_cast<std::uint32_t>(pt.offset), pt.bytes, 4) && wait_store();
    }
    if (!stored) {
      load_active();
      error_ = TrackerError::kStorage;
      return reply(LinkStatus::kStorageFailed), true;
    }
    store_.set_crc(store_.readback_crc());
    link_put_i64(commit_tail_, r->pass.aos.utc_us);
    link_put_i64(commit_tail_ + 8, r->pass.tca.utc_us);
    link_put_i64(commit_tail_ + 16, r->pass.los.utc_us);
    const double mdeg = r->pass.max_elevation_deg * 1000.0;
    link_put_u32(commit_tail_ + 24, static_cast<std::uint32_t>(static_cast<std::int32_t>(mdeg < 0 ? mdeg - 0.5 : mdeg + 0.5)));
    transfer_ = true;
    commit_tail_n_ = sizeof commit_tail_;
    commit_stage_ = 1;  // the PLAN_COMMIT path: read-back CRC, open_plan, header write, reply
    service_commit();
    return true;
  }
  // The on-board planner's sink: appends to the new slot and waits for the page writes
  // (Board::idle between polls; the planner runs synchronously anyway).
  bool wait_store() {
    for (;;) {
      store_.poll();
      if (store_.failed()) return false;
      if (!store_.busy() && !b_.eeprom_write_busy()) return true;
      b_.idle(b_.micros() + 1000);
    }
  }
  static bool elements_sink(void* ctx, const std::uint8_t* data, std::size_t n) {
    auto* t = static_cast<Tracker*>(ctx);
    return t->store_.append(data, n) && t->wait_store();
  }

  // ---- GPS (a GpsBoard only; gps.hpp) --------------------------------------------------------
  // The PPS edge first, then the bytes: a sentence read in this poll came after the edges seen
  // before it, and is associated with the next one. When both come in the same poll, their
  // order is unknown and the edge gets no sentence; after a stalled loop (> 250 ms, e.g. an
  // on-board pass search) the sentences read are not associated at all.
  void service_gps() {
    const std::int64_t now = b_.micros();
    const bool stalled = gps_.poll_us >= 0 && now - gps_.poll_us > 250'000;
    gps_.poll_us = now;
    std::int64_t edge_us = 0;
    const bool edge = b_.gps_pps(&edge_us);
    std::uint8_t buf[64];
    std::size_t got = b_.gps_read(buf, sizeof buf);
    if (edge) {
      const std::int64_t since = b_.micros() - edge_us;
      const GpsDiscipline::Correction c =
          gps_.d.on_pps(edge_us, b_.rtc_now() - since, b_.rtc_valid(), got > 0 || stalled);
      // A step of the clock is refused while the mount moves (as TIME_SET is); a phase
      // correction is not (the motion runs on micros(), anchored when homing ended).
      const bool ok = c.set && !(c.coarse && moving());
      if (ok) b_.rtc_set(c.utc_at_edge + (b_.micros() - edge_us));
      gps_.d.applied(c, ok, b_.micros());
      if (ok && c.coarse && (state_ == TrackerState::kArmed || state_ == TrackerState::kNoPlan)) arm();
    }
    for (int k = 0; got > 0; ++k) {
      gps_.d.on_bytes(buf, got, now);
      if (k == 7) break;  // at most 512 bytes a poll; the rest stays in the board's ring
      got = b_.gps_read(buf, sizeof buf);
    }
    if (stalled) gps_.d.timing_lost();
    if constexpr (Mem::elements_mode) {
      Geodetic p;
      if (gps_.station_from_gps && gps_.d.position(now, &p)) {
        station_rec_.station = p;
        have_records_ = static_cast<std::uint8_t>(have_records_ | 2);
        gps_.station = true;
      }
    }
  }

  // ---- legacy (labosat-v1) upload -------------------------------------------------------------
  void emit_legacy() {
    if (legacy_.reply_byte() >= 0 && legacy_tx_n_ < sizeof legacy_tx_) {
      legacy_tx_[legacy_tx_n_++] = static_cast<std::uint8_t>(legacy_.reply_byte());
      legacy_.reply_sent();
    }
  }
  // Starts the action legacy_.need() asks for; service_legacy() completes it.
  void handle_legacy() {
    lw_pos_ = 0;
    switch (legacy_.need()) {
      case LegacyBoard::Need::kSetClock:
        b_.rtc_set(Instant::from_unix_s(legacy_.clock_s()));
        if constexpr (GpsBoard<B>) gps_.d.rtc_changed();
        legacy_.done(true);
        break;
      case LegacyBoard::Need::kBegin: {
        const LabosatHeader& h = legacy_.header();
        const std::uint32_t len = kLabosatSlotHeaderBytes + 4 * h.word_count;
        bool ok = !legacy_.failed() && len <= store_.slot_data_capacity() &&
                  !moving() && store_.begin(len, 0, PlanKind::kLabosat);
        legacy_crc_ = crc32_init();
        if (ok) {
          encode_labosat_slot_header(h, lw_hdr_);
          legacy_crc_ = crc32_update(legacy_crc_, lw_hdr_, sizeof lw_hdr_);
        }
        legacy_ok_ = ok;
        lw_src_ = ok ? lw_hdr_ : nullptr;
        lw_n_ = ok ? sizeof lw_hdr_ : 0;
        break;
      }
      case LegacyBoard::Need::kWords:
        if (streaming()) legacy_ok_ = false;  // no page writes while a plan runs from the EEPROM
        lw_src_ = legacy_.words_bytes();
        lw_n_ = legacy_ok_ ? legacy_.words_size() : 0;
        if (legacy_ok_) legacy_crc_ = crc32_update(legacy_crc_, lw_src_, lw_n_);
        break;
      case LegacyBoard::Need::kFinish:
        lw_n_ = 0;
        lw_commit_ = 0;
        break;
      default: break;
    }
    service_legacy();
  }
  void service_legacy() {
    if (!legacy_.waiting_for_app()) return emit_legacy();
    const LegacyBoard::Need need = legacy_.need();
    if (need == LegacyBoard::Need::kBegin || need == LegacyBoard::Need::kWords) {
      if (!legacy_ok_) {
        legacy_.done(false);
        return emit_legacy();
      }
      for (;;) {
        store_.poll();
        if (store_.failed()) {
          legacy_ok_ = false;
          legacy_.done(false);
          return emit_legacy();
        }
        if (store_.busy()) return;
        if (lw_pos_ >= lw_n_) break;
        const std::size_t k = lw_n_ - lw_pos_ < kLinkMaxPayload ? lw_n_ - lw_pos_ : kLinkMaxPayload;
        if (!store_.append(lw_src_ + lw_pos_, k)) {
          legacy_ok_ = false;
          legacy_.done(false);
          return emit_legacy();
        }
        lw_pos_ += k;
      }
      legacy_.done(true);
      return emit_legacy();
    }
    if (need != LegacyBoard::Need::kFinish) return;
    if (lw_commit_ == 0) {
      if (legacy_ok_) {
        store_.poll();
        if (store_.failed()) legacy_ok_ = false;
        else if (!store_.all_written()) return;
      }
      if (moving()) legacy_ok_ = false;  // the alarm fired during the upload: keep the running plan
      if (legacy_ok_) {
        // The CRC of the stored bytes was computed on the way; verify the read-back and the
        // parse, then commit.
        store_.set_crc(crc32_final(legacy_crc_));
        if (store_.readback_crc() != store_.crc() || !load_from(false)) {
          legacy_ok_ = false;
          load_active();
        } else if (!store_.write_header()) {
          legacy_ok_ = false;
          load_active();
        }
      }
      if (!legacy_ok_) {
        legacy_.done(false);
        return emit_legacy();
      }
      lw_commit_ = 1;
    }
    const int d = store_.header_done();
    if (d == 0) return;
    lw_commit_ = 0;
    load_active();
    if (d > 0) {
      error_ = TrackerError::kNone;
      disarmed_ = false;  // a new plan
      arm();
    } else {
      error_ = TrackerError::kStorage;
    }
    legacy_.done(d > 0);
    emit_legacy();
  }

 private:
  B& b_;
  TrackerConfig cfg_;
  PlanStore<B> store_;
  LinkServer server_;
  LegacyBoard legacy_;
  std::uint8_t rx_[64] = {};
  std::size_t rx_n_ = 0;
  std::size_t rx_pos_ = 0;
  bool at_frame_start_ = true;
  bool tx_in_frame_ = false;     // the last byte written is inside a native frame (not its 00)
  bool tx_after_other_ = false;  // the last bytes written are Easycomm / labosat-v1 replies
  enum class Port : std::uint8_t { kIdle, kEasycomm, kNative };
  Port port_ = Port::kIdle;
  std::int64_t port_last_us_ = 0;
  easycomm::Parser ec_parser_{};
  std::uint8_t ec_tx_[easycomm::kMaxReplyBytes] = {};
  std::size_t ec_tx_n_ = 0;
  std::uint32_t ec_lines_ = 0;
  easycomm::Request ec_defer_{};
  bool ec_deferred_ = false;
  bool jog_ = false;            // the kSlewing move is a jog (constant rate to target_)
  Keyframe slew_kf_{};
  PlanView slew_plan_{};
  std::uint8_t legacy_tx_[16] = {};
  std::size_t legacy_tx_n_ = 0;
  std::size_t legacy_tx_pos_ = 0;
  std::uint32_t legacy_crc_ = 0;
  std::int64_t legacy_last_us_ = 0;
  bool legacy_ok_ = false;
  std::uint8_t lw_hdr_[kLabosatSlotHeaderBytes] = {};
  const std::uint8_t* lw_src_ = nullptr;
  std::size_t lw_n_ = 0;
  std::size_t lw_pos_ = 0;
  int lw_commit_ = 0;

  // transfer
  bool transfer_ = false;
  bool transfer_writing_ = false;
  std::uint32_t acked_ = 0;
  std::uint32_t data_n_ = 0;
  int commit_stage_ = 0;

  // the plan in RAM
  std::uint8_t bytes_[Mem::plan_bytes] = {};
  EmissionWindow win_[Mem::windows] = {};
  PlanStream plan_{};        // the native plan, streamed from the EEPROM; its header's mount is
                             // the board's mount when no native plan is loaded (load_mount)
  bool stream_active_ = true;  // plan_ reads the active slot (false: the new one, at commit)
  PlanKind kind_ = PlanKind::kNone;
  PlanKind source_kind_ = PlanKind::kNone;  // kElements: planned on the board (STATUS)
  LabosatHeader lab_{};
  std::uint8_t commit_tail_[kLinkPlanElementsBytes - 8] = {};  // extra PLAN_COMMIT reply bytes
  std::size_t commit_tail_n_ = 0;

  // elements mode (RECORD, PLAN_ELEMENTS)
  ElementSet elements_{};
  StationRecord station_rec_{};
  MountConfig mount_rec_{};
  std::uint8_t have_records_ = 0;  // bits: 1 elements, 2 station, 4 mount
  Instant pass_start_{};
  Instant pass_end_{};
  Instant alarm_utc_{};

  // motion
  TrackerState state_ = TrackerState::kNoPlan;
  TrackerState before_move_ = TrackerState::kNoPlan;  // the state a park / slew returns to
  bool disarmed_ = false;  // the stored plan was aborted: armed only by START or a new plan
  TrackerError error_ = TrackerError::kNone;
  Executor exec_{};
  std::int64_t offset_ = 0;
  std::int64_t motion_t0_ = 0;
  std::int64_t next_step_us_ = 0;
  std::int32_t pos_[2] = {0, 0};
  std::int32_t target_[2] = {0, 0};
  std::uint32_t lab_next_ = 0;
  std::int32_t lab_pending_[2] = {0, 0};
  std::int64_t lab_next_t_ = 0;
  std::uint32_t passes_done_ = 0;

  // GPS (an empty member on a board without one: the RAM of such an image is unchanged)
  struct NoGps {
    explicit NoGps(const GpsConfig&) {}
  };
  struct GpsPart {
    explicit GpsPart(const GpsConfig& c) : d(c), station_from_gps(c.station_from_gps) {}
    GpsDiscipline d;
    bool station_from_gps;
    std::int64_t poll_us = -1;  // the previous service_gps()
    bool station = false;       // the elements-mode station came from the fix
  };
  [[no_unique_address]] std::conditional_t<GpsBoard<B>, GpsPart, NoGps> gps_;
};

}  // namespace lazo::fw
