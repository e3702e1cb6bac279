// lazo_stm32_footprint: not a firmware to flash. Until firmware/app exists, this image links
// the board drivers with every core entry point the tracker needs in its two modes, so that
// the flash and RAM they take on the STM32F103 are measured rather than guessed:
//   plan mode                plan decoding and checks, labosat-v1, CRC-32, the executor
//   elements mode            SGP4/SDP4, station frame, sidereal time, look angles, the pass
//                            search and the planner that turns a pass into keyframes
// Each entry point is kept by taking its address into a volatile table, and main() calls
// through it so that nothing is discarded. Two images: lazo_stm32_footprint_plan (plan mode
// only, linked for the 64 KiB C8: the build fails if the plan-mode firmware cannot fit) and, with
// LAZO_FOOTPRINT_ELEMENTS defined, lazo_stm32_footprint_both (linked for the 128 KiB CB).
// With LAZO_FOOTPRINT_ONBOARD instead: plan mode + the on-board elements mode of onboard.hpp
// (element/station/mount records, next pass, keyframes, native plan encoder), which replaces
// the pass search and the host planner: lazo_stm32_footprint_onboard.
#include <cstdint>

#include "lazo/base/crc32.hpp"
#include "lazo/executor/executor.hpp"
#include "lazo/fw/stm32f103/stm32_board.hpp"
#include "lazo/onboard/onboard.hpp"
#include "lazo/passes/passes.hpp"
#include "lazo/plan/planner.hpp"
#include "lazo/sgp4/sgp4.hpp"
#include "lazo/sky/frames.hpp"
#include "lazo/wire/element_record.hpp"
#include "lazo/wire/labosat.hpp"
#include "lazo/wire/plan_format.hpp"

namespace {
using Fn = void (*)();
template <class F>
Fn keep(F f) {
  return reinterpret_cast<Fn>(f);
}

// Every Board call of the app (the concept's whole surface).
void use_board(lazo::fw::stm32::Stm32Board* b, std::uint8_t* buf) {
  (void)b->serial_read(buf, 16);
  (void)b->serial_write(buf, 16);
  (void)b->serial_tx_idle();
  (void)b->eeprom_read(0, buf, 16);
  (void)b->eeprom_write(0, buf, 16);
  (void)b->eeprom_write_busy();
  (void)b->eeprom_write_failed();
  (void)b->rtc_valid();
  b->rtc_set(b->rtc_now());
  b->rtc_set_alarm(b->rtc_now());
  b->rtc_clear_alarm();
  (void)b->rtc_alarm_fired();
  b->drivers_on(true);
  (void)b->step_push(lazo::fw::BoardStep{0, 0, 1});
  (void)b->step_queue_free();
  (void)b->step_queue_empty();
  b->step_clear();
  (void)b->home_switch();
  (void)b->primary_home_switch();
  (void)b->board_id();
  (void)b->stack_used_bytes();
}

const volatile Fn kEntryPoints[] = {
    keep(&use_board),
    // plan mode
    keep(static_cast<lazo::Result<lazo::PlanView, lazo::PlanFormatError> (*)(
             const std::uint8_t*, std::size_t, lazo::Keyframe*, std::size_t, lazo::EmissionWindow*,
             std::size_t)>(&lazo::decode_plan)),
    keep(&lazo::inspect_plan),
    keep(&lazo::validate_plan_header),
    keep(&lazo::labosat_validate),
    keep(&lazo::labosat_position_at),
    keep(&lazo::crc32_bytes),
    keep(+[](lazo::Executor* e, const lazo::PlanView* p) {
      const std::int32_t start[2] = {0, 0};
      (void)e->reset(*p, start, 0);
      while (e->next(1'000'000)) {
      }
    }),
#ifdef LAZO_FOOTPRINT_ELEMENTS
    // elements mode
    keep(&lazo::sgp4::Propagator::create),
    keep(&lazo::sgp4::Propagator::propagate_at),
    keep(+[](const lazo::Geodetic* g) { return lazo::make_station_frame(*g).has_value(); }),
    keep(&lazo::earth_rotation_at),
    keep(static_cast<lazo::LookAngles (*)(const lazo::StationFrame&, const lazo::EarthRotation&,
                                          const lazo::StateVector&)>(&lazo::look_angles)),
    keep(&lazo::find_passes),
    keep(&lazo::plan_pass),
    keep(&lazo::make_plan_view),
#endif
#ifdef LAZO_FOOTPRINT_ONBOARD
    // elements mode, on-board planner (onboard.hpp)
    keep(&lazo::decode_element_record),
    keep(&lazo::decode_station_record),
    keep(&lazo::decode_mount_record),
    keep(&lazo::plan_onboard),
#endif
};

lazo::fw::stm32::Stm32Board g_board;
}  // namespace

int main() {
  (void)g_board.init();
  // Call every entry point with null arguments only if an impossible condition holds: the
  // compiler cannot prove it false (volatile), so all of them stay linked.
  for (const volatile Fn& f : kEntryPoints) {
    if (g_board.micros() < 0) f();
  }
  for (;;) g_board.idle(g_board.micros() + 1'000'000);
}
