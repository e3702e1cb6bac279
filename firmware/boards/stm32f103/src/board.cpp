// Stm32Board::init and the small parts: SysTick (1 ms: the two switches' debounce, idle wake-up),
// board id, idle, LED, stack high-water mark.
#include "internal.hpp"
#include "lazo/fw/stm32f103/stm32_board.hpp"

extern "C" {
extern std::uint32_t __stack_limit;  // lowest word of the stack reserve (linker script)
extern std::uint32_t __stack_top;
}

namespace lazo::fw::stm32 {
namespace {
volatile bool g_switch = false;            // debounced: pressed
volatile std::uint32_t g_switch_run = 0;   // consecutive samples differing from g_switch
volatile bool g_primary = false;           // the primary home switch, debounced: closed
volatile std::uint32_t g_primary_run = 0;  // consecutive samples differing from g_primary

bool switch_raw() { return detail::pin_read(kHomeSwitch) != kHomeSwitchActiveLow; }
bool primary_raw() { return detail::pin_read(kPrimaryHomeSwitch) != kPrimaryHomeSwitchActiveLow; }
}  // namespace

// Startup fills the stack reserve with this pattern (startup.cpp).
extern const std::uint32_t kStackPaint;

extern "C" void SysTick_Handler() {
  const bool raw = switch_raw();
  if (raw == g_switch) {
    g_switch_run = 0;
  } else {
    g_switch_run = g_switch_run + 1;
    if (g_switch_run >= kDebounceMs) {
      g_switch = raw;
      g_switch_run = 0;
    }
  }
  const bool praw = primary_raw();  // the same rule: kDebounceMs samples in a row
  if (praw == g_primary) {
    g_primary_run = 0;
  } else {
    g_primary_run = g_primary_run + 1;
    if (g_primary_run >= kDebounceMs) {
      g_primary = praw;
      g_primary_run = 0;
    }
  }
}

BootInfo Stm32Board::init() {
  const ClockTree& c = detail::clock_init();
  RCC().apb2enr = RCC().apb2enr | rcc::kApb2Afio | rcc::kApb2Gpioa | rcc::kApb2Gpiob |
                  rcc::kApb2Gpioc;
  detail::steps_init();                    // driver pins to their safe levels first
  detail::pin_write(kLed, kLedActiveLow);  // off
  detail::pin_mode(kLed, gpio::kOutPushPull2MHz);
  detail::pin_mode(kHomeSwitch, gpio::kInPull);
  detail::pin_write(kHomeSwitch, kHomeSwitchActiveLow);  // pull-up for a switch to GND
  detail::pin_mode(kPrimaryHomeSwitch, gpio::kInPull);
  detail::pin_write(kPrimaryHomeSwitch, kPrimaryHomeSwitchActiveLow);
  detail::timebase_init(c);
  __asm__ volatile("cpsie i" ::: "memory");
  g_switch = switch_raw();
  g_primary = primary_raw();
  SysTick& st = SYSTICK();
  st.rvr = c.hclk_hz() / kSysTickHz - 1;
  st.cvr = 0;
  SCB().shpr[2] = (SCB().shpr[2] & 0x00FFFFFFu) | (2u << 28);  // SysTick priority 2
  st.csr = 0x7;                                                // processor clock, interrupt, enable
  detail::serial_init(c);
  detail::i2c_init(c);
  const detail::RtcInit r = detail::rtc_init();
  return BootInfo{&c, r.lse_ok, r.kept};
}

bool Stm32Board::home_switch() const { return g_switch; }
bool Stm32Board::primary_home_switch() const { return g_primary; }

std::uint32_t Stm32Board::board_id() const {
  std::uint32_t h = 2166136261u;  // FNV-1a over the 12 bytes of the unique ID
  for (int w = 0; w < 3; ++w) {
    const std::uint32_t v = unique_id()[w];
    for (int b = 0; b < 4; ++b) {
      h ^= (v >> (8 * b)) & 0xFFu;
      h *= 16777619u;
    }
  }
  return h;
}

void Stm32Board::idle(std::int64_t until_us) {
  if (micros() >= until_us) return;
  // Any interrupt wakes it: USART byte, TIM2 (steps, every 65 ms), SysTick (1 ms), RTC alarm.
  __asm__ volatile("wfi" ::: "memory");
}

void Stm32Board::led(bool on) { detail::pin_write(kLed, on != kLedActiveLow); }

std::uint32_t Stm32Board::stack_used_bytes() const {
  const std::uint32_t* p = &__stack_limit;
  while (p < &__stack_top && *p == kStackPaint) ++p;
  return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(&__stack_top) -
                                    reinterpret_cast<std::uintptr_t>(p));
}
std::uint32_t Stm32Board::stack_reserved_bytes() const {
  return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(&__stack_top) -
                                    reinterpret_cast<std::uintptr_t>(&__stack_limit));
}

}  // namespace lazo::fw::stm32
