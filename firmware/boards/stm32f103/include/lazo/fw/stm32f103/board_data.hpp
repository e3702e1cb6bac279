// The lazo tracker board on an STM32F103C8 "Blue Pill": pins and clock tree as constexpr data.
// Everything the drivers derive (baud divisor, timer prescaler, I2C timing, flash wait states)
// is computed from these at compile time; docs/board-stm32f103.md has the wiring table.
#pragma once

#include <cstdint>

namespace lazo::fw::stm32 {

enum class Port : std::uint8_t { kA, kB, kC };
struct Pin {
  Port port;
  std::uint8_t pin;  // 0..15
};

// ---- Pins -----------------------------------------------------------------------------------
inline constexpr Pin kUsart1Tx{Port::kA, 9};   // to the FT232RL RXD
inline constexpr Pin kUsart1Rx{Port::kA, 10};  // from the FT232RL TXD
inline constexpr Pin kI2c1Scl{Port::kB, 6};    // AT24C256 x 4, 4.7 kOhm pull-ups to 3.3 V
inline constexpr Pin kI2c1Sda{Port::kB, 7};
inline constexpr Pin kLed{Port::kC, 13};  // Blue Pill LED, lit when low
inline constexpr bool kLedActiveLow = true;
inline constexpr Pin kHomeSwitch{Port::kB, 1};  // elevation limit switch to GND, internal pull-up
inline constexpr bool kHomeSwitchActiveLow = true;
// Primary (azimuth) home switch to GND, internal pull-up: open (unwired) reads not closed.
inline constexpr Pin kPrimaryHomeSwitch{Port::kB, 0};
inline constexpr bool kPrimaryHomeSwitchActiveLow = true;

// One A4988 per axis. ENABLE is active low, SLEEP is active low (low = asleep).
struct DriverPins {
  Pin step;
  Pin dir;
  Pin enable_n;
  Pin sleep_n;
};
inline constexpr DriverPins kDriver[2] = {
    {{Port::kB, 12}, {Port::kB, 13}, {Port::kA, 4}, {Port::kA, 6}},  // axis 0: azimuth
    {{Port::kB, 14}, {Port::kB, 15}, {Port::kA, 5}, {Port::kA, 7}},  // axis 1: elevation
};
// The optional GPS receiver (images built with it: Stm32GpsBoard): NMEA on USART2
// RX (PA3; PA2, USART2 TX, stays an input: the firmware sends nothing to the receiver), PPS on
// PA1 (EXTI line 1, rising edge). Reserved: PA13/PA14 SWD, PC14/PC15 the 32.768 kHz LSE
// crystal, PD0/PD1 the 8 MHz HSE crystal.
inline constexpr Pin kUsart2Rx{Port::kA, 3};  // from the GPS TXD (3.3 V level)
inline constexpr Pin kGpsPps{Port::kA, 1};    // GPS 1PPS, rising edge = start of the UTC second

// ---- A4988 timing (datasheet: STEP high >= 1 us, low >= 1 us, DIR set-up/hold >= 200 ns,
//      1 ms after leaving sleep before the first step) --------------------------------------
inline constexpr std::uint32_t kStepHighNs = 2000;  // with margin over the 1 us minimum
inline constexpr std::uint32_t kDirSetupNs = 500;   // over the 200 ns minimum

// ---- Clocks ---------------------------------------------------------------------------------
struct ClockTree {
  std::uint32_t sysclk_hz;
  std::uint32_t pll_mul;   // 2..16
  bool pll_from_hse;       // else HSI / 2
  std::uint32_t apb1_div;  // 1, 2, 4, 8, 16 (APB1 <= 36 MHz)
  std::uint32_t apb2_div;
  std::uint32_t flash_wait_states;  // 0: <= 24 MHz, 1: <= 48 MHz, 2: <= 72 MHz (3.3.3)

  [[nodiscard]] constexpr std::uint32_t hclk_hz() const { return sysclk_hz; }
  [[nodiscard]] constexpr std::uint32_t pclk1_hz() const { return sysclk_hz / apb1_div; }
  [[nodiscard]] constexpr std::uint32_t pclk2_hz() const { return sysclk_hz / apb2_div; }
  // Timers on APB1 run at 2 x PCLK1 when the APB1 prescaler is not 1 (7.2).
  [[nodiscard]] constexpr std::uint32_t tim2_hz() const {
    return apb1_div == 1 ? pclk1_hz() : 2 * pclk1_hz();
  }
};
inline constexpr std::uint32_t kHseHz = 8'000'000;
inline constexpr std::uint32_t kHsiHz = 8'000'000;
inline constexpr std::uint32_t kLseHz = 32'768;
// The normal tree: HSE 8 MHz x 9 = 72 MHz, APB1 36 MHz, APB2 72 MHz, USB 48 MHz (/1.5).
inline constexpr ClockTree kClockHse72{72'000'000, 9, true, 2, 1, 2};
// Fallback when the crystal does not start: HSI / 2 x 16 = 64 MHz (the RTC keeps its LSE).
inline constexpr ClockTree kClockHsi64{64'000'000, 16, false, 2, 1, 2};
static_assert(kHseHz * kClockHse72.pll_mul == kClockHse72.sysclk_hz);
static_assert(kHsiHz / 2 * kClockHsi64.pll_mul == kClockHsi64.sysclk_hz);
static_assert(kClockHse72.pclk1_hz() <= 36'000'000 && kClockHsi64.pclk1_hz() <= 36'000'000);

// ---- Peripheral settings --------------------------------------------------------------------
inline constexpr std::uint32_t kBaud = 115'200;
inline constexpr std::uint32_t kGpsBaud = 9'600;         // NMEA 0183 default (u-blox, MTK)
inline constexpr std::uint32_t kI2cHz = 400'000;         // AT24C256: 400 kHz at 2.7..5.5 V
inline constexpr std::uint32_t kTimebaseHz = 1'000'000;  // TIM2 tick: 1 us
inline constexpr std::uint32_t kSysTickHz = 1'000;       // debounce + idle wake-up
inline constexpr std::uint32_t kDebounceMs = 5;

// BRR of USART (27.3.4): USARTDIV = f / (16 baud), mantissa.fraction(4 bits), rounded.
constexpr std::uint32_t usart_brr(std::uint32_t pclk_hz, std::uint32_t baud) {
  return (pclk_hz + baud / 2) / baud;  // = 16 * USARTDIV, the register layout exactly
}
static_assert(usart_brr(72'000'000, 115'200) == 625);  // 39 + 1/16: 115 200 baud exactly

// ---- EEPROM ---------------------------------------------------------------------------------
inline constexpr std::uint8_t kEepromFirstAddress = 0x50;  // A2 A1 A0 strapped 000..011
inline constexpr std::uint32_t kEepromDevices = 4;
inline constexpr std::uint32_t kEepromDeviceBytes = 32 * 1024;  // AT24C256
inline constexpr std::uint32_t kEepromPageBytes = 64;
inline constexpr std::uint32_t kEepromWriteCycleMaxUs = 10'000;  // datasheet 5 ms, margin 2x

// ---- Memory (the linker script has the same numbers) ---------------------------------------
inline constexpr std::uint32_t kFlashBytes = 64 * 1024;
inline constexpr std::uint32_t kRamBytes = 20 * 1024;

}  // namespace lazo::fw::stm32
