// Reset and the vector table of the STM32F103 (medium density, RM0008 table 63: 16 system
// exceptions + 60 interrupts). Reset: paint the stack reserve (for the high-water mark),
// copy .data from flash, zero .bss, run the C++ initialisers (.init_array; lazo code has none,
// but whatever a library brings is run properly), then main(). A fault or an unexpected
// interrupt switches both drivers off (ENABLE high, SLEEP low), records its vector number in
// BKP_DR6 and resets: the board always restarts into a consistent state.
#include <cstdint>

#include "internal.hpp"

extern "C" {
extern std::uint32_t __data_load, __data_start, __data_end, __bss_start, __bss_end;
extern std::uint32_t __stack_limit, __stack_top;
extern void (*__init_array_start[])();
extern void (*__init_array_end[])();
// main() under another name: C++ forbids calling main by name.
int lazo_entry_main() __asm__("main");
void Reset_Handler();
void Default_Handler();
}

namespace lazo::fw::stm32 {
extern const std::uint32_t kStackPaint;
const std::uint32_t kStackPaint = 0x5A5AA5A5u;
}  // namespace lazo::fw::stm32

extern "C" __attribute__((naked, noreturn)) void Reset_Handler() {
  // Naked: no stack frame yet; the real work is in reset_body, called on the initial SP.
  __asm__ volatile("bl lazo_reset_body\n b .");
}

extern "C" __attribute__((used, noreturn)) void lazo_reset_body() {
  std::uint32_t sp = 0;
  __asm__ volatile("mov %0, sp" : "=r"(sp));
  for (std::uint32_t* p = &__stack_limit; reinterpret_cast<std::uintptr_t>(p) + 64 < sp; ++p) {
    *p = lazo::fw::stm32::kStackPaint;
  }
  const std::uint32_t* src = &__data_load;
  for (std::uint32_t* dst = &__data_start; dst < &__data_end;) *dst++ = *src++;
  for (std::uint32_t* dst = &__bss_start; dst < &__bss_end;) *dst++ = 0;
  for (auto* f = __init_array_start; f < __init_array_end; ++f) (*f)();
  (void)lazo_entry_main();
  for (;;) {
    __asm__ volatile("wfi");
  }
}

extern "C" void Default_Handler() {
  using namespace lazo::fw::stm32;
  for (const DriverPins& d : kDriver) {
    detail::pin_write(d.enable_n, true);
    detail::pin_write(d.sleep_n, false);
  }
  std::uint32_t ipsr = 0;
  __asm__ volatile("mrs %0, ipsr" : "=r"(ipsr));
  BKP().dr[5] = 0xFA00u | (ipsr & 0xFFu);     // BKP_DR6 (writable once rtc_init ran)
  SCB().aircr = (0x05FAu << 16) | (1u << 2);  // VECTKEY, SYSRESETREQ
  for (;;) {
  }
}

// Every handler is weak: a driver file that defines it (USART1_IRQHandler, ...) replaces it.
#define LAZO_WEAK_HANDLER(name) \
  extern "C" void name() __attribute__((weak, alias("Default_Handler")));
LAZO_WEAK_HANDLER(NMI_Handler)
LAZO_WEAK_HANDLER(HardFault_Handler)
LAZO_WEAK_HANDLER(MemManage_Handler)
LAZO_WEAK_HANDLER(BusFault_Handler)
LAZO_WEAK_HANDLER(UsageFault_Handler)
LAZO_WEAK_HANDLER(SVC_Handler)
LAZO_WEAK_HANDLER(DebugMon_Handler)
LAZO_WEAK_HANDLER(PendSV_Handler)
LAZO_WEAK_HANDLER(SysTick_Handler)
LAZO_WEAK_HANDLER(TIM2_IRQHandler)
LAZO_WEAK_HANDLER(USART1_IRQHandler)
LAZO_WEAK_HANDLER(RTCAlarm_IRQHandler)
LAZO_WEAK_HANDLER(EXTI1_IRQHandler)
LAZO_WEAK_HANDLER(USART2_IRQHandler)
#undef LAZO_WEAK_HANDLER

namespace {
using Vector = void (*)();
constexpr unsigned kSystemVectors = 16;
struct VectorTable {
  const void* initial_sp;
  Vector v[kSystemVectors - 1 + lazo::fw::stm32::kIrqCount];
};

constexpr VectorTable make_table() {
  VectorTable t{&__stack_top, {}};
  for (Vector& v : t.v) v = Default_Handler;
  // system exceptions: index = exception number - 1
  t.v[0] = Reset_Handler;
  t.v[1] = NMI_Handler;
  t.v[2] = HardFault_Handler;
  t.v[3] = MemManage_Handler;
  t.v[4] = BusFault_Handler;
  t.v[5] = UsageFault_Handler;
  t.v[6] = t.v[7] = t.v[8] = t.v[9] = nullptr;  // reserved
  t.v[10] = SVC_Handler;
  t.v[11] = DebugMon_Handler;
  t.v[12] = nullptr;
  t.v[13] = PendSV_Handler;
  t.v[14] = SysTick_Handler;
  // interrupts: index = 15 + IRQ number
  t.v[15 + lazo::fw::stm32::kIrqTim2] = TIM2_IRQHandler;
  t.v[15 + lazo::fw::stm32::kIrqUsart1] = USART1_IRQHandler;
  t.v[15 + lazo::fw::stm32::kIrqRtcAlarm] = RTCAlarm_IRQHandler;
  t.v[15 + lazo::fw::stm32::kIrqExti1] = EXTI1_IRQHandler;
  t.v[15 + lazo::fw::stm32::kIrqUsart2] = USART2_IRQHandler;
  return t;
}
}  // namespace

__attribute__((section(".isr_vector"), used)) constinit const VectorTable kVectorTable =
    make_table();
