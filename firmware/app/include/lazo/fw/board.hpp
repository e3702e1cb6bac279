// The board the portable tracker app (firmware/app) runs on, as a C++20 concept: no virtual
// functions (the firmware must not need __cxa_pure_virtual or vtables), every call resolved at
// compile time. Implementations: firmware/boards/stm32f103 (register level) and
// firmware/boards/virtual (host build: pty / TCP serial, file EEPROM, simulated clock, step log).
//
// Interface version 3. Changes are listed here, newest first:
//   v3  primary_home_switch(): the primary (azimuth) axis's home switch. Every board has the
//       call; a board without the switch wired returns false (the input's pull-up level).
//   v2  the optional GPS (GpsBoard below): receiver bytes and PPS edge timestamps. Additive:
//       a board without them is a Board as before and the app leaves the GPS out.
//   v1  first version.
//
// Rules every implementation follows:
//   * Nothing blocks except eeprom_read() (a bounded bus transfer) and idle().
//   * Calls come from the app's main loop only (never from an interrupt); the board's own
//     interrupt handlers (USART RX, step timer, RTC alarm) communicate with these calls
//     through ring buffers / flags the board owns.
//   * Times: `micros()` is a monotonic microsecond counter from boot (int64, never wraps in
//     practice); UTC is lazo::Instant (int64 us, core/time/include/lazo/time/instant.hpp).
//
// ---- Serial ---------------------------------------------------------------------------------
//   serial_read(buf, cap)   copies up to cap received bytes (from the RX ring) into buf and
//                           returns how many (0: none waiting). Never blocks.
//   serial_write(data, n)   queues up to n bytes for transmission and returns how many it
//                           took (less than n when the TX buffer is full; the app retries).
//   serial_tx_idle()        true when every queued byte has left the wire (or the host
//                           connection is gone): the app waits for it before it reconfigures.
//   The line is 115200 8N1 on the real board. Bytes arriving while the RX ring is full are
//   dropped (the protocols recover: CRC + retransmission, or the legacy ACK pacing).
//
// ---- EEPROM (the plan store) ----------------------------------------------------------------
//   eeprom_capacity()       bytes, from address 0 (STM32: 4 x AT24C256 = 131072).
//   eeprom_page_bytes()     write page (AT24C256: 64). A power of two.
//   eeprom_read(addr, buf, n)   reads n bytes (may cross pages and devices); false on a bus
//                           error or addr + n > capacity. Blocks for the transfer only; must not
//                           be called while a write is in progress (eeprom_write_busy()).
//   eeprom_write(addr, data, n) STARTS writing n bytes, 1 <= n, all inside one page
//                           (addr / page == (addr + n - 1) / page). The board copies the data
//                           (the caller's buffer may change right after) and returns false if a
//                           write is still in progress, the range is bad, or the bus fails.
//   eeprom_write_busy()     true while the write cycle runs (AT24C256: ACK polling, <= 5 ms).
//   eeprom_write_failed()   true if the last write was not acknowledged / did not complete;
//                           cleared by the next eeprom_write().
//   A power cut during a write may leave that page partly written; other pages are untouched.
//
// ---- RTC (battery backed: keeps UTC with the board unpowered) -------------------------------
//   rtc_valid()             false when the backup domain lost power and the time was never
//                           set since (the app then refuses to arm an alarm).
//   rtc_now()               UTC now. Resolution at least 1 ms (STM32: counter + RTC_DIV).
//   rtc_set(t)              sets the clock so that rtc_now() == t at the moment of the call.
//   rtc_set_alarm(t)        one alarm at UTC t (second resolution is allowed: the board may
//                           round t DOWN to its resolution, never up). Replaces any previous.
//   rtc_clear_alarm()       disarms and clears the fired flag.
//   rtc_alarm_fired()       latched true once the alarm time is reached (also across a
//                           reset / wake from standby), until rtc_clear_alarm().
//
// ---- Clock --------------------------------------------------------------------------------
//   micros()                monotonic microseconds since boot.
//
// ---- Step output: two axes (0 primary / azimuth, 1 secondary / elevation) ---------------------
//   drivers_on(on)          on: release SLEEP and assert ENABLE of both drivers; off: the
//                           reverse (motors unpowered; the step queue is cleared).
//                           After drivers_on(true) the app waits kDriverWakeUs before its
//                           first step (A4988: 1 ms charge pump).
//   step_push(ev)           queues one step: at micros() == ev.t_us (clamped to "now" if already
//                           past) the board sets DIR of ev.axis to ev.dir (+1 = positive motor
//                           direction, DIR high), keeps DIR >= 200 ns before the STEP rising edge
//                           and STEP high >= 1 us. Events must be pushed in non-decreasing t_us
//                           order (over both axes). false: queue full (nothing queued).
//   step_queue_free()       how many more events step_push() accepts now.
//   step_queue_empty()      true when every queued step has been issued.
//   step_clear()            drops every queued (not yet issued) step.
//   Direction in the event is the MOTOR direction (the app applies AxisConfig::direction).
//
// ---- Inputs -----------------------------------------------------------------------------------
//   home_switch()           the elevation limit switch, debounced (>= 5 ms stable); true
//                           = pressed (the axis is at its home position).
//   primary_home_switch()   the primary (azimuth) axis's home switch, debounced (>= 5 ms
//                           stable); true = closed. It is closed from the axis's home angle
//                           down to its lower soft limit and open above (a cam or flag over
//                           that sector), so its state tells the app which way home is; the
//                           app homes on it only when the mount says it has one
//                           (PointingModel::flags, kModelFlagPrimaryHomeSwitch). false when
//                           the board has none wired.
//
// ---- Identity, power --------------------------------------------------------------------------
//   board_id()              a number unique to the board (STM32: hash of the 96-bit UID).
//   idle(until_us)          sleep until an event (serial byte received, RTC alarm, step queue
//                           at least half free, a write cycle done) or until micros() >=
//                           until_us, whichever comes first; returning early is always
//                           allowed (the app re-checks everything). STM32: WFI.
//
// ---- GPS (optional: the GpsBoard concept; docs/board.md "GPS") ---------------------------
//   gps_read(buf, cap)      like serial_read, from the GPS receiver's port (NMEA 0183;
//                           STM32: USART2 RX ring, 9600 8N1). Never blocks.
//   gps_pps(edge_us)        true when a PPS edge (rising) came since the last call; *edge_us
//                           is its micros() time, taken when it happened (STM32: in the EXTI
//                           interrupt, from the TIM2 timebase). Several edges since the last
//                           call: the newest. idle() also wakes on a GPS byte or PPS edge.
#pragma once

#include <concepts>
#include <cstddef>
#include <cstdint>

#include "lazo/time/instant.hpp"

namespace lazo::fw {

inline constexpr std::int64_t kDriverWakeUs = 2000;

// One queued step, in the board's micros() time base and MOTOR direction.
struct BoardStep {
  std::int64_t t_us;
  std::uint8_t axis;  // 0 or 1
  std::int8_t dir;    // +1 / -1
};

template <class B>
concept Board = requires(B& b, const B& cb, std::uint8_t* buf, const std::uint8_t* data,
                         std::size_t n, std::uint32_t addr, Instant t, bool on, BoardStep ev,
                         std::int64_t until_us) {
  // serial
  { b.serial_read(buf, n) } -> std::same_as<std::size_t>;
  { b.serial_write(data, n) } -> std::same_as<std::size_t>;
  { cb.serial_tx_idle() } -> std::same_as<bool>;
  // EEPROM
  { cb.eeprom_capacity() } -> std::same_as<std::uint32_t>;
  { cb.eeprom_page_bytes() } -> std::same_as<std::uint32_t>;
  { b.eeprom_read(addr, buf, n) } -> std::same_as<bool>;
  { b.eeprom_write(addr, data, n) } -> std::same_as<bool>;
  { b.eeprom_write_busy() } -> std::same_as<bool>;
  { cb.eeprom_write_failed() } -> std::same_as<bool>;
  // RTC
  { cb.rtc_valid() } -> std::same_as<bool>;
  { cb.rtc_now() } -> std::same_as<Instant>;
  { b.rtc_set(t) } -> std::same_as<void>;
  { b.rtc_set_alarm(t) } -> std::same_as<void>;
  { b.rtc_clear_alarm() } -> std::same_as<void>;
  { cb.rtc_alarm_fired() } -> std::same_as<bool>;
  // clock
  { cb.micros() } -> std::same_as<std::int64_t>;
  // steps
  { b.drivers_on(on) } -> std::same_as<void>;
  { b.step_push(ev) } -> std::same_as<bool>;
  { cb.step_queue_free() } -> std::same_as<std::size_t>;
  { cb.step_queue_empty() } -> std::same_as<bool>;
  { b.step_clear() } -> std::same_as<void>;
  // inputs, identity, power
  { cb.home_switch() } -> std::same_as<bool>;
  { cb.primary_home_switch() } -> std::same_as<bool>;
  { cb.board_id() } -> std::same_as<std::uint32_t>;
  { b.idle(until_us) } -> std::same_as<void>;
};

// A Board with a GPS receiver (interface v2).
template <class B>
concept GpsBoard = Board<B> &&
    requires(B& b, std::uint8_t* buf, std::size_t n, std::int64_t* edge_us) {
  { b.gps_read(buf, n) } -> std::same_as<std::size_t>;
  { b.gps_pps(edge_us) } -> std::same_as<bool>;
};

}  // namespace lazo::fw
