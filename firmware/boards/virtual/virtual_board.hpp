// The virtual board: a host implementation of lazo::fw::Board (firmware/app/include/lazo/fw/
// board.hpp) for the `lazo-board` executable and the tests (docs/board.md, "Virtual board").
//
//   serial   a pseudo-terminal (its slave path is printed) or a TCP listener, or in-process
//            byte queues (tests)
//   EEPROM   a file (written through at every page write) or memory; AT24C256 timing (5 ms
//            write cycle); optional simulated power cut at the N-th page write
//   clock    simulated: micros() advances only in idle(), paced to real time x speed, and never
//            jumps over a queued step, the alarm or a write cycle (so every step is issued at
//            exactly its time, whatever the host's scheduling); while in-process input waits,
//            idle() does not sleep but moves the clock 1 us
//   steps    issued at their time into a step log "utc_us axis dir" and a position counter
//   switch   the elevation limit switch closes when the elevation motor position reaches 0;
//            the axis starts `el_above_switch_steps` above it. Optional primary home switch
//            (`az_switch`): closed while the azimuth motor position is at or below
//            `az_switch_steps` (board.hpp: closed from home down); the azimuth motor starts at
//            `az_start_steps` (motor positions count from where the axis stood at the first
//            boot: a power cycle that left the axis elsewhere restarts with that position)
//   GPS      optional (fw::GpsBoard): NMEA replayed from lines (one second of sentences per
//            PPS edge) or written by a user to a second pty; PPS edges once per GPS second,
//            on a board clock that runs `gps_ppm` fast (docs/board.md "GPS")
#pragma once

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <deque>
#include <string>
#include <vector>

#include "lazo/fw/board.hpp"
#include "lazo/time/instant.hpp"

namespace lazo::vboard {

struct VirtualBoardOptions {
  std::uint32_t eeprom_bytes = 4 * 32768;
  std::uint32_t eeprom_page = 64;
  std::int64_t eeprom_write_us = 5000;
  std::string eeprom_file;                   // empty: memory only
  std::vector<std::uint8_t> eeprom_initial;  // memory only: initial content (empty: erased)
  double speed = 1.0;  // simulated seconds per real second; 0: no pacing at all
  bool rtc_valid = true;
  Instant rtc_start{};   // UTC at boot (when rtc_valid)
  std::string step_log;  // empty: none
  std::int32_t el_above_switch_steps = 1000;
  bool az_switch = false;  // a primary home switch is wired
  std::int32_t az_switch_steps = 0;
  std::int32_t az_start_steps = 0;
  std::uint32_t board_id = 0x4C415A4Fu;      // "LAZO"
  std::int64_t power_cut_after_writes = -1;  // -1: never
  std::int64_t fail_write_at =
      -1;  // this page write (0-based) is not acknowledged: nothing written, false; -1: never
  std::size_t step_queue = 64;
  // GPS (see gps_seconds()): replayed NMEA, grouped into seconds by the time field of their
  // RMC / GGA sentences; the group of second k is readable gps_sentence_delay_us after edge k.
  std::vector<std::string> gps_lines;  // one sentence a line (without CR LF); empty: no replay
  bool gps_pty = false;                // a second pty for NMEA (edges every board second)
  double gps_ppm = 0;                  // the board's clock (micros and RTC) runs this fast vs GPS
  std::int64_t gps_first_edge_us = 437'000;  // board micros of the first PPS edge
  std::int64_t gps_sentence_delay_us = 120'000;
  std::string gps_log;  // "pps k board_us gps_utc_us rtc_utc_us" at every edge
};

class VirtualBoard {
 public:
  explicit VirtualBoard(const VirtualBoardOptions& o);
  ~VirtualBoard();
  VirtualBoard(const VirtualBoard&) = delete;
  VirtualBoard& operator=(const VirtualBoard&) = delete;

  // Serial endpoints (pick one; without any, in-process queues are used).
  std::string open_pty();                                     // returns the slave path
  std::string gps_pty_path() const { return gps_pty_path_; }  // with gps_pty
  void listen_tcp(int port);                                  // 0: any; returns via tcp_port()
  [[nodiscard]] int tcp_port() const { return tcp_port_; }

  // ---- Board concept --------------------------------------------------------------------------
  std::size_t serial_read(std::uint8_t* buf, std::size_t cap);
  std::size_t serial_write(const std::uint8_t* data, std::size_t n);
  [[nodiscard]] bool serial_tx_idle() const { return true; }
  [[nodiscard]] std::uint32_t eeprom_capacity() const { return opt_.eeprom_bytes; }
  [[nodiscard]] std::uint32_t eeprom_page_bytes() const { return opt_.eeprom_page; }
  bool eeprom_read(std::uint32_t addr, std::uint8_t* buf, std::size_t n);
  bool eeprom_write(std::uint32_t addr, const std::uint8_t* data, std::size_t n);
  bool eeprom_write_busy() { return powered_ && now_us_ < write_done_us_; }
  [[nodiscard]] bool eeprom_write_failed() const { return false; }
  [[nodiscard]] bool rtc_valid() const { return rtc_valid_; }
  [[nodiscard]] Instant rtc_now() const { return Instant{rtc_at_zero_us_ + now_us_}; }
  void rtc_set(Instant t);
  void rtc_set_alarm(Instant t);
  void rtc_clear_alarm();
  [[nodiscard]] bool rtc_alarm_fired() const { return alarm_fired_; }
  [[nodiscard]] std::int64_t micros() const { return now_us_; }
  void drivers_on(bool on);
  bool step_push(fw::BoardStep ev);
  [[nodiscard]] std::size_t step_queue_free() const { return opt_.step_queue - queue_.size(); }
  [[nodiscard]] bool step_queue_empty() const { return queue_.empty(); }
  void step_clear() { queue_.clear(); }
  [[nodiscard]] bool home_switch() const { return motor_pos_[1] <= 0; }
  [[nodiscard]] bool primary_home_switch() const {
    return opt_.az_switch && motor_pos_[0] <= opt_.az_switch_steps;
  }
  [[nodiscard]] std::uint32_t board_id() const { return opt_.board_id; }
  void idle(std::int64_t until_us);
  // GPS (fw::GpsBoard)
  std::size_t gps_read(std::uint8_t* buf, std::size_t cap);
  bool gps_pps(std::int64_t* edge_us);

  // ---- Simulation / test access ---------------------------------------------------------------
  [[nodiscard]] bool powered() const { return powered_; }
  [[nodiscard]] std::int64_t page_writes() const { return page_writes_; }
  [[nodiscard]] const std::vector<std::uint8_t>& eeprom() const { return mem_; }
  [[nodiscard]] std::int32_t motor_position(int axis) const { return motor_pos_[axis]; }
  // micros() of the last step issued (0: none yet): the axes are at rest after it.
  [[nodiscard]] std::int64_t last_step_us() const { return last_step_us_; }
  [[nodiscard]] bool drivers() const { return drivers_; }
  [[nodiscard]] std::uint64_t steps_while_off() const { return steps_off_; }
  // In-process serial (no pty / TCP): what the board wrote, and bytes for it to read.
  std::vector<std::uint8_t> take_output();
  void feed_input(const std::uint8_t* data, std::size_t n);
  // Advance the simulated clock directly (tests without pacing).
  void advance_to(std::int64_t t_us);
  // Change the pacing from now on (0: unpaced); the clock keeps its time, so the steps, the
  // alarm and the GPS edges fall on the same simulated microseconds at any speed.
  void set_speed(double speed);
  [[nodiscard]] double speed() const { return opt_.speed; }
  // The PPS edges so far: board micros, the GPS time the edge marks, and the RTC at the edge
  // (before the app saw it). The truth the discipline tests compare against.
  struct GpsEdge {
    std::int64_t board_us;
    std::int64_t gps_utc_us;
    std::int64_t rtc_utc_us;
  };
  [[nodiscard]] const std::vector<GpsEdge>& gps_edges() const { return gps_edges_; }
  [[nodiscard]] std::size_t gps_seconds() const { return gps_groups_.size(); }

 private:
  void issue_due_steps(std::int64_t upto_us);
  void accept_client();
  void drop_client();
  void wait_real(std::int64_t sim_wait_us);
  [[nodiscard]] std::int64_t gps_next_event_us() const;
  void gps_fire(std::int64_t upto_us);
  [[nodiscard]] std::int64_t gps_edge_us(std::size_t k) const;

  VirtualBoardOptions opt_;
  std::vector<std::uint8_t> mem_;
  int eeprom_fd_ = -1;
  std::int64_t now_us_ = 0;
  std::int64_t rtc_at_zero_us_ = 0;  // UTC us at micros() == 0
  bool rtc_valid_ = true;
  bool alarm_set_ = false;
  bool alarm_fired_ = false;
  std::int64_t alarm_us_ = 0;  // UTC
  std::int64_t write_done_us_ = 0;
  std::int64_t page_writes_ = 0;
  bool powered_ = true;
  bool drivers_ = false;
  std::deque<fw::BoardStep> queue_;
  std::int32_t motor_pos_[2] = {0, 0};
  std::int64_t last_step_us_ = 0;
  std::uint64_t steps_off_ = 0;
  std::FILE* step_log_ = nullptr;
  // serial
  int pty_master_ = -1;
  int pty_slave_ = -1;
  int listen_fd_ = -1;
  int client_fd_ = -1;
  int tcp_port_ = 0;
  std::deque<std::uint8_t> in_;
  std::vector<std::uint8_t> out_;
  std::chrono::steady_clock::time_point real_ref_;
  std::int64_t sim_ref_us_ = 0;
  // GPS
  struct GpsGroup {
    std::string bytes;
    std::int64_t utc_us;  // the second the sentences carry (-1: none: extrapolated)
  };
  std::vector<GpsGroup> gps_groups_;
  bool gps_on_ = false;
  std::size_t gps_next_edge_ = 0;   // index of the next edge
  std::size_t gps_next_bytes_ = 0;  // index of the next group to deliver
  bool gps_pps_pending_ = false;
  std::int64_t gps_pps_us_ = 0;
  std::deque<std::uint8_t> gps_in_;
  std::vector<GpsEdge> gps_edges_;
  std::FILE* gps_log_ = nullptr;
  int gps_master_ = -1;
  int gps_slave_ = -1;
  std::string gps_pty_path_;
};

static_assert(fw::Board<VirtualBoard>);

}  // namespace lazo::vboard
