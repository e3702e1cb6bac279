// lazo::fw::Board (firmware/app/include/lazo/fw/board.hpp) on the STM32F103C8, register level.
//
//   serial   USART1 115200 8N1, RX and TX interrupt driven through ring buffers (512 / 256 B)
//   eeprom   I2C1 at 400 kHz, 4 x AT24C256 at 0x50..0x53 (128 KiB), 64-byte page writes,
//            write cycle by ACK polling. eeprom_write() transfers the page on the bus before it
//            returns (<= 1.8 ms at 400 kHz); the write cycle (<= 5 ms) is what
//            eeprom_write_busy() polls.
//   rtc      the RTC counter on the 32.768 kHz LSE in the battery-backed domain; sub-second
//            from RTC_DIV (30.5 us); the UTC offset lives in backup registers; alarm on RTC_ALR
//            (EXTI 17, wakes WFI), second resolution, rounded down.
//   micros   TIM2 at 1 MHz, 16-bit counter extended by its update interrupt.
//   steps    a 64-entry queue; TIM2 compare channel 1 fires at the next event's microsecond;
//            the handler sets DIR, waits kDirSetupNs, raises STEP for kStepHighNs (DWT cycle
//            counter delays). Steps due at the same microsecond on both axes share the pulse.
//   switch   sampled every 1 ms by SysTick, debounced over 5 ms.
//   board_id FNV-1a of the 96-bit unique ID.   idle  WFI (SysTick wakes it every 1 ms).
//
// One instance (the peripherals are single); construct it, call init() once, then use it
// from the main loop only.
#pragma once

#include <cstddef>
#include <cstdint>

#include "lazo/fw/board.hpp"
#include "lazo/fw/stm32f103/board_data.hpp"
#include "lazo/time/instant.hpp"

namespace lazo::fw::stm32 {

struct BootInfo {
  const ClockTree* clock;   // kClockHse72, or kClockHsi64 when the HSE did not start
  bool lse_ok;              // the 32.768 kHz crystal runs (else the RTC is not valid)
  bool backup_domain_kept;  // the RTC was already running (kept by VBAT)
};

class Stm32Board {
 public:
  // Clocks, GPIO, USART1, I2C1, RTC, TIM2, SysTick; interrupts on. Call once after reset.
  BootInfo init();

  std::size_t serial_read(std::uint8_t* buf, std::size_t cap);
  std::size_t serial_write(const std::uint8_t* data, std::size_t n);
  [[nodiscard]] bool serial_tx_idle() const;

  [[nodiscard]] std::uint32_t eeprom_capacity() const {
    return kEepromDevices * kEepromDeviceBytes;
  }
  [[nodiscard]] std::uint32_t eeprom_page_bytes() const { return kEepromPageBytes; }
  bool eeprom_read(std::uint32_t addr, std::uint8_t* buf, std::size_t n);
  bool eeprom_write(std::uint32_t addr, const std::uint8_t* data, std::size_t n);
  bool eeprom_write_busy();
  [[nodiscard]] bool eeprom_write_failed() const { return write_failed_; }

  [[nodiscard]] bool rtc_valid() const;
  [[nodiscard]] Instant rtc_now() const;
  void rtc_set(Instant t);
  void rtc_set_alarm(Instant t);
  void rtc_clear_alarm();
  [[nodiscard]] bool rtc_alarm_fired() const;

  [[nodiscard]] std::int64_t micros() const;

  void drivers_on(bool on);
  bool step_push(BoardStep ev);
  [[nodiscard]] std::size_t step_queue_free() const;
  [[nodiscard]] bool step_queue_empty() const;
  void step_clear();

  [[nodiscard]] bool home_switch() const;
  [[nodiscard]] bool primary_home_switch() const;
  [[nodiscard]] std::uint32_t board_id() const;
  void idle(std::int64_t until_us);

  // Board extras (not in the concept): the LED, and the deepest stack use since reset (the
  // stack is filled with a pattern at reset; this scans for the first overwritten word).
  void led(bool on);
  [[nodiscard]] std::uint32_t stack_used_bytes() const;
  [[nodiscard]] std::uint32_t stack_reserved_bytes() const;

 private:
  bool write_busy_ = false;
  bool write_failed_ = false;
  std::uint8_t write_device_ = 0;
  std::int64_t write_started_us_ = 0;
};

static_assert(Board<Stm32Board>);

}  // namespace lazo::fw::stm32
