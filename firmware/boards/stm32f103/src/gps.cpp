// The GPS receiver of Stm32GpsBoard (stm32_gps_board.hpp): USART2 RX (RM0008 27) into a ring,
// and the PPS edge on EXTI line 1 (RM0008 10.2) timestamped from the TIM2 microsecond timebase.
// Linked only into images that use Stm32GpsBoard: the handlers below then replace the weak
// defaults of startup.cpp.
#include "internal.hpp"
#include "lazo/fw/stm32f103/stm32_gps_board.hpp"

namespace lazo::fw::stm32 {
namespace {
constexpr std::uint32_t kRxSize = 256;  // > 1 s of NMEA at 9600 baud (960 B/s) is not needed:
                                        // the main loop reads the ring every poll
constexpr std::int64_t kMinEdgeGapUs = 500'000;
constinit detail::RxRing<kRxSize> g_rx{};
// PPS: written by the EXTI1 handler, read with interrupts masked (64-bit)
std::int64_t g_pps_us = 0;
std::int64_t g_pps_prev_us = -kMinEdgeGapUs;
volatile std::uint32_t g_pps_count = 0;
std::uint32_t g_pps_seen = 0;
volatile std::uint32_t g_pps_glitches = 0;
constexpr std::uint32_t kExtiLine1 = 1u << 1;
}  // namespace

BootInfo Stm32GpsBoard::init() {
  const BootInfo info = Stm32Board::init();
  const ClockTree& c = *info.clock;
  RCC().apb2enr = RCC().apb2enr | rcc::kApb2Gpioa | rcc::kApb2Afio;
  RCC().apb1enr = RCC().apb1enr | rcc::kApb1Usart2;
  // USART2: RX only, 9600 8N1 on PCLK1 (36 MHz: BRR 3750, exact)
  detail::pin_mode(kUsart2Rx, gpio::kInPull);
  detail::pin_write(kUsart2Rx, true);  // pull-up: no receiver fitted reads idle
  Usart& u = USART2();
  u.cr1 = 0;
  u.brr = usart_brr(c.pclk1_hz(), kGpsBaud);
  u.cr2 = 0;
  u.cr3 = 0;
  u.cr1 = usart::kCr1Ue | usart::kCr1Re | usart::kCr1Rxneie;
  nvic_priority(kIrqUsart2, 1);
  nvic_enable(kIrqUsart2);
  // PPS: PA1 input with pull-down (no receiver: no edges), EXTI1 on PA, rising edge
  detail::pin_mode(kGpsPps, gpio::kInPull);
  detail::pin_write(kGpsPps, false);
  AFIO().exticr[0] = (AFIO().exticr[0] & ~(0xFu << 4)) | (0u << 4);  // EXTI1 <- port A
  EXTI().rtsr = EXTI().rtsr | kExtiLine1;
  EXTI().ftsr = EXTI().ftsr & ~kExtiLine1;
  EXTI().pr = kExtiLine1;
  EXTI().imr = EXTI().imr | kExtiLine1;
  nvic_priority(kIrqExti1, 0);
  nvic_clear_pending(kIrqExti1);
  nvic_enable(kIrqExti1);
  return info;
}
static_assert(usart_brr(36'000'000, 9'600) == 3750);

extern "C" void USART2_IRQHandler() { g_rx.on_usart_irq(USART2()); }

extern "C" void EXTI1_IRQHandler() {
  const std::int64_t t = detail::micros_now();
  EXTI().pr = kExtiLine1;  // write 1 to clear
  if (t - g_pps_prev_us < kMinEdgeGapUs) {
    g_pps_glitches = g_pps_glitches + 1;
    return;
  }
  g_pps_prev_us = t;
  g_pps_us = t;
  g_pps_count = g_pps_count + 1;
}

std::size_t Stm32GpsBoard::gps_read(std::uint8_t* buf, std::size_t cap) {
  return g_rx.read(buf, cap);
}

bool Stm32GpsBoard::gps_pps(std::int64_t* edge_us) {
  IrqGuard guard;  // g_pps_us is 64-bit: read it with the handler held off
  if (g_pps_count == g_pps_seen) return false;
  g_pps_seen = g_pps_count;
  *edge_us = g_pps_us;
  return true;
}

std::uint32_t Stm32GpsBoard::gps_rx_dropped() const { return g_rx.dropped; }
std::uint32_t Stm32GpsBoard::gps_pps_glitches() const { return g_pps_glitches; }

}  // namespace lazo::fw::stm32
