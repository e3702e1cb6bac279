// The tracker's vocabulary, shared by its parts (tracker.hpp): its states and errors, its
// configuration, the RAM configuration of an image, the firmware version, the stored
// labosat-v1 plan's header.
#pragma once

#include <cstddef>
#include <cstdint>

#include "lazo/wire/labosat.hpp"

namespace lazo::fw {

inline constexpr std::uint32_t kFirmwareVersion = (0u << 16) | (1u << 8) | 0u;  // 0.1.0

enum class TrackerState : std::uint8_t {
  kNoPlan = 0,    // nothing stored (or the stored pass is over)
  kArmed = 1,     // alarm set, waiting
  kHoming = 2,    // drivers on, elevation moving down to the switch (then the primary axis to
                  // its switch, on a mount with one)
  kTracking = 3,  // executor running: pre-positioning, waiting for the start, the pass
  kDone = 4,      // the pass was executed; drivers off
  kParking = 5,
  kError = 6,    // see last_error; drivers off
  kAborted = 7,  // stopped by the host: the stored plan is disarmed (kept across a move and a
                 // reboot) until START or a new plan (docs/board.md "State machine")
  kSlewing = 8,  // an Easycomm set-point move (executor), not a pass
};
const char* to_string(TrackerState s);

enum class TrackerError : std::uint8_t {
  kNone = 0,
  kHomeTimeout = 1,    // a home switch (elevation, primary) was not found in time / travel
  kStorage = 2,        // EEPROM failure while storing
  kBadStoredPlan = 3,  // the stored plan does not decode / does not fit RAM
  kClockNotSet = 4,    // RTC invalid: cannot arm
  kExecutor = 5,       // the executor refused the plan
  kPassMissed = 6,     // woke up after the pass had ended
  kElementsPlan = 7,   // elements mode: no pass in the search window / the planner refused
};
const char* to_string(TrackerError e);

struct TrackerConfig {
  std::uint32_t lead_s = 60;     // alarm this long before the first keyframe
  double home_rate_deg_s = 5.0;  // homing / parking speed (constant rate)
  std::int64_t home_timeout_us = 60'000'000;
  std::int64_t lookahead_us = 20'000;               // steps queued this far ahead of their time
  std::uint32_t legacy_step_gap_us = 200;           // spacing of the steps of one labosat word
  std::int64_t legacy_idle_timeout_us = 5'000'000;  // a silent labosat-v1 host: 02, back to native
  // A native (COBS) session or a partial Easycomm line that went silent this long: the port is
  // idle again and the next byte is classified anew (docs/protocol-easycomm.md).
  std::int64_t port_idle_timeout_us = 2'000'000;
};
inline constexpr const char* kFirmwareVersionText = "lazo-0.1.0";

// RAM sizes. No plan is held in RAM: a native plan is checked at commit/boot (open_plan) and
// executed from the EEPROM, its keyframes decoded as the executor reaches them (a PlanStream),
// and the on-board planner (elements mode) writes its plan into the EEPROM page by page
// (plan_onboard_stream), so plan length is bounded by the EEPROM slot, not by RAM.
// kPlanBytes: the labosat-v1 upload's block buffer (>= 4000); kWindows: the decoded emission
// windows; kKeyframes: unused since plans are streamed (kept so that existing configurations
// compile). kElementsMode: the board also plans its own passes from element records (RECORD +
// PLAN_ELEMENTS; core onboard.hpp). kSkyEasycomm: on a calibrated mount (a pointing model)
// Easycomm set points and replies are sky az/el, converted through MountModel
// (easycomm_port.hpp); it needs MountModel's code, which only elements-mode images link.
template <std::size_t kPlanBytes, std::size_t kKeyframes, std::size_t kWindows,
          bool kElementsMode = false, bool kSkyEasycomm = kElementsMode>
struct TrackerMemory {
  static constexpr std::size_t plan_bytes = kPlanBytes;
  static constexpr std::size_t keyframes = kKeyframes;
  static constexpr std::size_t windows = kWindows;
  static constexpr bool elements_mode = kElementsMode;
  static constexpr bool sky_easycomm = kSkyEasycomm;
};

// The stored labosat-v1 plan (firmware/app/src/app_support.cpp).
// Parses the header of a stored labosat plan (kind kLabosat: 24-byte header, then the words,
// big-endian); length is the whole stored plan (must be 24 + 4 x words).
bool parse_labosat_slot_header(const std::uint8_t* in, std::uint32_t length, LabosatHeader* h);
void encode_labosat_slot_header(const LabosatHeader& h, std::uint8_t* out);
inline constexpr std::uint32_t kLabosatSlotHeaderBytes = 24;

}  // namespace lazo::fw
