// The microsecond timebase and the step output (RM0008 15): TIM2 counts at 1 MHz; its update
// interrupt extends the 16-bit counter to 64 bits (micros) and its compare channel 1 is set to
// the low 16 bits of the next queued step when that is less than half a wrap away. The handler
// issues every step that is due: DIR first, kDirSetupNs later the STEP rising edge, kStepHighNs
// later the falling edge (A4988: >= 200 ns and >= 1 us). TIM2 has the highest priority, so a
// step is late only by the interrupt latency plus the pulses of same-microsecond steps.
#include "internal.hpp"
#include "lazo/fw/stm32f103/stm32_board.hpp"

namespace lazo::fw::stm32 {
namespace {
constexpr std::uint32_t kQueueSize = 64;  // power of two
BoardStep g_queue[kQueueSize];
volatile std::uint32_t g_head = 0;    // written by step_push (main loop)
volatile std::uint32_t g_tail = 0;    // written by the TIM2 handler (and step_clear, irq off)
volatile std::uint32_t g_wraps = 0;   // TIM2 update events: micros = wraps * 65536 + CNT
std::int8_t g_dir_level[2] = {0, 0};  // last DIR written per axis (0: never)

// micros with interrupts off or from the handler: accounts for a pending, unserviced wrap.
std::int64_t micros_locked() {
  Tim& t = TIM2();
  std::uint32_t cnt = t.cnt;
  std::uint32_t wraps = g_wraps;
  if ((t.sr & tim::kSrUif) != 0) {
    cnt = t.cnt;  // the wrap happened: take a count after it
    ++wraps;
  }
  return (static_cast<std::int64_t>(wraps) << 16) + static_cast<std::int64_t>(cnt & 0xFFFF);
}

void issue_due(std::int64_t now) {
  std::uint32_t tail = g_tail;
  while (tail != g_head && g_queue[tail & (kQueueSize - 1)].t_us <= now) {
    // All steps due now, at most one per axis per pulse.
    bool step_axis[2] = {false, false};
    bool dir_changed = false;
    while (tail != g_head) {
      const BoardStep& ev = g_queue[tail & (kQueueSize - 1)];
      if (ev.t_us > now || ev.axis > 1 || step_axis[ev.axis]) break;
      step_axis[ev.axis] = true;
      if (g_dir_level[ev.axis] != ev.dir) {
        detail::pin_write(kDriver[ev.axis].dir, ev.dir > 0);
        g_dir_level[ev.axis] = ev.dir;
        dir_changed = true;
      }
      ++tail;
    }
    if (!step_axis[0] && !step_axis[1]) {  // a malformed event (axis > 1): drop it
      ++tail;
      continue;
    }
    if (dir_changed) detail::delay_cycles(detail::ns_to_cycles(kDirSetupNs));
    for (int a = 0; a < 2; ++a) {
      if (step_axis[a]) detail::pin_write(kDriver[a].step, true);
    }
    detail::delay_cycles(detail::ns_to_cycles(kStepHighNs));
    for (int a = 0; a < 2; ++a) {
      if (step_axis[a]) detail::pin_write(kDriver[a].step, false);
    }
    // STEP low >= 1 us before the same axis steps again (the executor spaces them far more).
    detail::delay_cycles(detail::ns_to_cycles(1000));
  }
  g_tail = tail;
}

// Issues what is due and programs CC1 for the next event within reach (call with irq off or
// from the handler).
void schedule() {
  Tim& t = TIM2();
  for (;;) {
    const std::int64_t now = micros_locked();
    issue_due(now);
    if (g_tail == g_head) {
      t.dier = t.dier & ~tim::kDierCc1ie;
      return;
    }
    const std::int64_t next = g_queue[g_tail & (kQueueSize - 1)].t_us;
    if (next - now >= 0x8000) {  // the update interrupt comes first and reschedules
      t.dier = t.dier & ~tim::kDierCc1ie;
      return;
    }
    t.ccr1 = static_cast<std::uint32_t>(next) & 0xFFFF;
    t.sr = ~tim::kSrCc1if;
    t.dier = t.dier | tim::kDierCc1ie;
    // If the counter passed the compare value while it was being written, issue it now.
    if (micros_locked() < next) return;
  }
}
}  // namespace

namespace detail {
void timebase_init(const ClockTree& c) {
  RCC().apb1enr = RCC().apb1enr | rcc::kApb1Tim2;
  Tim& t = TIM2();
  t.cr1 = tim::kCr1Urs;
  t.psc = c.tim2_hz() / kTimebaseHz - 1;
  t.arr = 0xFFFF;
  t.egr = tim::kEgrUg;  // load PSC
  t.sr = 0;
  t.dier = tim::kDierUie;
  nvic_priority(kIrqTim2, 0);
  nvic_clear_pending(kIrqTim2);
  nvic_enable(kIrqTim2);
  t.cr1 = tim::kCr1Urs | tim::kCr1Cen;
}

void steps_init() {
  RCC().apb2enr = RCC().apb2enr | rcc::kApb2Gpioa | rcc::kApb2Gpiob;
  for (const DriverPins& d : kDriver) {
    pin_write(d.step, false);
    pin_write(d.dir, false);
    pin_write(d.enable_n, true);  // disabled
    pin_write(d.sleep_n, false);  // asleep
    pin_mode(d.step, gpio::kOutPushPull50MHz);
    pin_mode(d.dir, gpio::kOutPushPull50MHz);
    pin_mode(d.enable_n, gpio::kOutPushPull2MHz);
    pin_mode(d.sleep_n, gpio::kOutPushPull2MHz);
  }
}

std::int64_t micros_now() {
  IrqGuard guard;
  return micros_locked();
}
}  // namespace detail

extern "C" void TIM2_IRQHandler() {
  Tim& t = TIM2();
  const std::uint32_t sr = t.sr;
  if ((sr & tim::kSrUif) != 0) {
    t.sr = ~tim::kSrUif;
    g_wraps = g_wraps + 1;
  }
  if ((sr & tim::kSrCc1if) != 0) t.sr = ~tim::kSrCc1if;
  schedule();
}

std::int64_t Stm32Board::micros() const { return detail::micros_now(); }

void Stm32Board::drivers_on(bool on) {
  if (!on) step_clear();
  for (const DriverPins& d : kDriver) {
    detail::pin_write(d.sleep_n, on);
    detail::pin_write(d.enable_n, !on);
  }
}

bool Stm32Board::step_push(BoardStep ev) {
  IrqGuard guard;
  const std::uint32_t head = g_head;
  if (head - g_tail >= kQueueSize) return false;
  // Non-decreasing order is the caller's contract; an earlier time is issued at once.
  g_queue[head & (kQueueSize - 1)] = ev;
  g_head = head + 1;
  schedule();
  return true;
}

std::size_t Stm32Board::step_queue_free() const { return kQueueSize - (g_head - g_tail); }
bool Stm32Board::step_queue_empty() const { return g_head == g_tail; }

void Stm32Board::step_clear() {
  IrqGuard guard;
  g_tail = g_head;
  TIM2().dier = TIM2().dier & ~tim::kDierCc1ie;
}

}  // namespace lazo::fw::stm32
