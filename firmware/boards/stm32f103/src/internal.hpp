// Helpers shared by the STM32F103 board sources (not part of the board's interface).
#pragma once

#include <cstddef>
#include <cstdint>

#include "lazo/fw/stm32f103/board_data.hpp"
#include "lazo/fw/stm32f103/regs.hpp"

namespace lazo::fw::stm32::detail {

inline Gpio& port(Port p) {
  switch (p) {
    case Port::kA: return GPIOA();
    case Port::kB: return GPIOB();
    case Port::kC: break;
  }
  return GPIOC();
}
// CNF/MODE nibble of one pin (9.2.1 / 9.2.2).
inline void pin_mode(Pin p, std::uint32_t nibble) {
  Gpio& g = port(p.port);
  reg& cr = p.pin < 8 ? g.crl : g.crh;
  const unsigned shift = (p.pin % 8u) * 4u;
  cr = (cr & ~(0xFu << shift)) | (nibble << shift);
}
inline void pin_write(Pin p, bool high) {
  port(p.port).bsrr = high ? (1u << p.pin) : (1u << (p.pin + 16u));
}
inline bool pin_read(Pin p) { return (port(p.port).idr >> p.pin) & 1u; }

// A receive ring between a USART's RXNE interrupt (the only writer of head and dropped) and the
// main loop (the only writer of tail): single producer / single consumer, so no lock is needed
// (32-bit loads and stores are atomic on the Cortex-M3). N a power of two: index & (N - 1).
template <std::uint32_t N>
struct RxRing {
  static_assert(N != 0 && (N & (N - 1)) == 0, "RxRing size must be a power of two");
  std::uint8_t buf[N];
  volatile std::uint32_t head;
  volatile std::uint32_t tail;
  volatile std::uint32_t dropped;

  // The USART's handler: take the received byte (reading DR also clears ORE); a full ring
  // drops it and counts it.
  void on_usart_irq(Usart& u) {
    const std::uint32_t sr = u.sr;
    if ((sr & (usart::kSrRxne | usart::kSrOre)) == 0) return;
    const auto byte = static_cast<std::uint8_t>(u.dr);
    const std::uint32_t h = head;
    if (h - tail < N) {
      buf[h & (N - 1)] = byte;
      head = h + 1;
    } else {
      dropped = dropped + 1;
    }
  }
  // The main loop: up to cap bytes, oldest first.
  std::size_t read(std::uint8_t* out, std::size_t cap) {
    std::size_t n = 0;
    std::uint32_t t = tail;
    const std::uint32_t h = head;
    while (n < cap && t != h) out[n++] = buf[t++ & (N - 1)];
    tail = t;
    return n;
  }
};

// The clock tree init() chose (kClockHse72 normally).
const ClockTree& clock();
// Busy wait on the DWT cycle counter (enabled by init()).
inline void delay_cycles(std::uint32_t cycles) {
  const std::uint32_t start = DWT().cyccnt;
  while (DWT().cyccnt - start < cycles) {
  }
}
inline std::uint32_t ns_to_cycles(std::uint32_t ns) {
  return static_cast<std::uint32_t>(
      (static_cast<std::uint64_t>(ns) * clock().hclk_hz() + 999'999'999ull) / 1'000'000'000ull);
}

// Per-driver init entry points, called by Stm32Board::init() in this order.
const ClockTree& clock_init();
void serial_init(const ClockTree& c);
void i2c_init(const ClockTree& c);
struct RtcInit {
  bool lse_ok;
  bool kept;
};
RtcInit rtc_init();
void timebase_init(const ClockTree& c);
void steps_init();

std::int64_t micros_now();

}  // namespace lazo::fw::stm32::detail
