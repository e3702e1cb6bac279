// lazo_stm32_tracker: the tracker firmware (firmware/app, lazo::fw::Tracker) on the
// STM32F103C8. Reset brings the board up (clocks, USART1 115200 8N1, RTC, I2C EEPROM, step
// timer, limit switch: Stm32Board::init), the tracker loads the newest stored plan and arms
// the RTC alarm, then poll() runs forever with WFI between events (Stm32Board::idle: any
// interrupt -- USART byte, TIM2, the 1 ms SysTick, the RTC alarm -- wakes it). The LED is lit
// while the mount moves (homing, tracking, parking, slewing).
//
// Plan mode only: elements mode (RECORD / PLAN_ELEMENTS) does not fit 64 KiB of flash
// (docs/board-stm32f103.md). RAM: StmC8Memory (memory_configs.hpp; native plans are executed
// from the EEPROM, so their length is not bounded by RAM); .data + .bss + the 4 KiB stack
// reserve must fit 20 KiB (the link fails otherwise).
//
// LAZO_STM32_GPS (the lazo_stm32_tracker_gps image): the board is Stm32GpsBoard (NMEA on
// USART2, PPS on PA1) and the tracker disciplines the RTC from the GPS (firmware/app gps.hpp).
#include "lazo/fw/memory_configs.hpp"
#include "lazo/fw/stm32f103/stm32_board.hpp"
#include "lazo/fw/tracker.hpp"
#if LAZO_STM32_GPS
#include "lazo/fw/stm32f103/stm32_gps_board.hpp"
#endif

namespace {
using lazo::fw::stm32::Stm32Board;

// LAZO_TRACKER_CB: the lazo_stm32_tracker_cb image (STM32F103CB, 128 KiB flash): plan mode and
// elements mode (RECORD / PLAN_ELEMENTS, the on-board planner of core onboard.hpp).
#ifdef LAZO_TRACKER_CB
using C8Memory = lazo::fw::StmCbMemory;
#else
using C8Memory = lazo::fw::StmC8Memory;
#endif
#if LAZO_STM32_GPS
using BoardType = lazo::fw::stm32::Stm32GpsBoard;
#else
using BoardType = Stm32Board;
#endif
using C8Tracker = lazo::fw::Tracker<BoardType, C8Memory>;

BoardType g_board;

bool moving(lazo::fw::TrackerState s) {
  using lazo::fw::TrackerState;
  return s == TrackerState::kHoming || s == TrackerState::kTracking ||
         s == TrackerState::kParking || s == TrackerState::kSlewing;
}
}  // namespace

int main() {
  (void)g_board.init();
  // Function-local static: in .bss (it is far larger than the stack), constructed here, after
  // the board is up (-fno-threadsafe-statics: a plain guard, no __cxa_guard; the destructor is
  // trivial, so nothing is registered for exit).
  static C8Tracker tracker(g_board, lazo::fw::TrackerConfig{});
  tracker.boot();
  bool lit = false;
  for (;;) {
    tracker.poll();
    const bool m = moving(tracker.state());
    if (m != lit) {
      lit = m;
      g_board.led(lit);
    }
    g_board.idle(tracker.next_deadline_us());
  }
}
