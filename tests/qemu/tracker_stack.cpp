// lazo_tracker_stack (Cortex-M3 only, run on qemu-system-arm -M mps2-an385 with semihosting):
// the deepest main-loop stack of the STM32F103CB tracker image (measured, not
// guessed). It runs the firmware's own lazo::fw::Tracker<QemuBoard, StmCbMemory> -- the CB
// image's memory configuration, both modes -- on an in-memory board (QemuBoard below) through
// a whole elements-mode session as a host drives it:
//
//   HELLO, TIME_SET, RECORD element (ISS), RECORD station (San Martin), RECORD mount (the
//   reference mount), PLAN_ELEMENTS (the on-board planner streams its plan into the EEPROM
//   page by page: elements_sink -> PlanStore append -> wait_store -> idle), STATUS,
//
// then lets the RTC alarm fire, homes the elevation axis on the (simulated) switch and tracks
// until 5 s after the pass start, with a STATUS request during tracking; then, measured on its
// own, a deep-space session (ABORT, TIME_SET, RECORD element: a Molniya orbit on SDP4,
// PLAN_ELEMENTS). Every response must be OK (the deep-space plan may also be refused as no
// pass / too long: the planner ran on SDP4 either way; the status is written). The request frames
// are built with core's link code (link_build_frame, the element / station / mount record encoders:
// what host/io/board_link.cpp sends) BEFORE the stack is repainted, so only the tracker's frames
// (plus this harness's few) are in the measurement.
//
//   lazo_tracker_stack OUT   writes "name value" lines: stack_high_water_bytes (from the top
//                            of the stack: reset + harness + tracker, the whole session),
//                            stack_high_water_to_armed_bytes (the same up to the armed plan),
//                            loop_sp_depth_bytes (the stack in use in the harness before the
//                            tracker runs), the stored plan's length, the EEPROM page writes up
//                            to the armed plan and the steps issued. Exits non-zero when any
//                            step of the session fails (the output says which request).
//
// Freestanding: no heap, static buffers.
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "io.hpp"
#include "lazo/elements/tle.hpp"
#include "lazo/fw/memory_configs.hpp"
#include "lazo/fw/tracker.hpp"
#include "lazo/link/link.hpp"
#include "lazo/mount/mount.hpp"
#include "lazo/sky/refraction.hpp"
#include "lazo/time/instant.hpp"
#include "lazo/wire/element_record.hpp"

namespace {

// ---- The board: serial from / to byte buffers, EEPROM in RAM (4 x AT24C256 = 128 KiB, 64-byte
// pages, 5 ms write cycle), RTC = UTC at micros() 0 + micros(), a simulated clock that idle()
// advances to the next event, a 64-entry step queue issued at its times, the home switch closed
// once the elevation axis has come down `kElAboveSwitchSteps`.
constexpr std::uint32_t kEepromBytes = 4 * 32768;
constexpr std::uint32_t kEepromPage = 64;
constexpr std::int64_t kEepromWriteUs = 5000;
constexpr std::size_t kStepQueue = 64;
constexpr std::int32_t kElAboveSwitchSteps = 1000;

std::uint8_t g_eeprom[kEepromBytes];

class QemuBoard {
 public:
  // serial (the harness feeds the host's bytes and drains the board's)
  std::size_t serial_read(std::uint8_t* buf, std::size_t cap) {
    std::size_t n = 0;
    while (n < cap && in_pos_ < in_len_) buf[n++] = in_[in_pos_++];
    return n;
  }
  std::size_t serial_write(const std::uint8_t* data, std::size_t n) {
    std::size_t k = 0;
    while (k < n && out_len_ < sizeof out_) out_[out_len_++] = data[k++];
    return k;
  }
  [[nodiscard]] bool serial_tx_idle() const { return true; }
  void feed(const std::uint8_t* data, std::size_t n) {
    in_ = data;
    in_len_ = n;
    in_pos_ = 0;
  }
  [[nodiscard]] const std::uint8_t* output() const { return out_; }
  [[nodiscard]] std::size_t output_size() const { return out_len_; }
  void clear_output() { out_len_ = 0; }

  // EEPROM
  [[nodiscard]] std::uint32_t eeprom_capacity() const { return kEepromBytes; }
  [[nodiscard]] std::uint32_t eeprom_page_bytes() const { return kEepromPage; }
  bool eeprom_read(std::uint32_t addr, std::uint8_t* buf, std::size_t n) {
    if (eeprom_write_busy() || addr + n > kEepromBytes) return false;
    std::memcpy(buf, g_eeprom + addr, n);
    return true;
  }
  bool eeprom_write(std::uint32_t addr, const std::uint8_t* data, std::size_t n) {
    if (eeprom_write_busy() || n == 0 || addr + n > kEepromBytes) return false;
    if (addr / kEepromPage != (addr + n - 1) / kEepromPage) return false;
    std::memcpy(g_eeprom + addr, data, n);
    write_done_us_ = now_us_ + kEepromWriteUs;
    ++page_writes_;
    return true;
  }
  bool eeprom_write_busy() { return now_us_ < write_done_us_; }
  [[nodiscard]] bool eeprom_write_failed() const { return false; }
  [[nodiscard]] std::uint32_t page_writes() const { return page_writes_; }

  // RTC
  [[nodiscard]] bool rtc_valid() const { return rtc_valid_; }
  [[nodiscard]] lazo::Instant rtc_now() const { return lazo::Instant{rtc_at_zero_us_ + now_us_}; }
  void rtc_set(lazo::Instant t) {
    rtc_at_zero_us_ = t.utc_us - now_us_;
    rtc_valid_ = true;
  }
  void rtc_set_alarm(lazo::Instant t) {
    alarm_us_ = t.utc_us -
                (t.utc_us % 1'000'000 + 1'000'000) % 1'000'000;  // second resolution, down
    alarm_set_ = true;
    alarm_fired_ = rtc_now().utc_us >= alarm_us_;
  }
  void rtc_clear_alarm() {
    alarm_set_ = false;
    alarm_fired_ = false;
  }
  [[nodiscard]] bool rtc_alarm_fired() const { return alarm_fired_; }

  // clock
  [[nodiscard]] std::int64_t micros() const { return now_us_; }

  // steps
  void drivers_on(bool on) {
    drivers_ = on;
    if (!on) q_n_ = 0;
  }
  bool step_push(lazo::fw::BoardStep ev) {
    if (q_n_ >= kStepQueue || ev.axis > 1 || (ev.dir != 1 && ev.dir != -1)) return false;
    if (ev.t_us < now_us_) ev.t_us = now_us_;
    q_[(q_head_ + q_n_) % kStepQueue] = ev;
    ++q_n_;
    issue_due_steps();
    return true;
  }
  [[nodiscard]] std::size_t step_queue_free() const { return kStepQueue - q_n_; }
  [[nodiscard]] bool step_queue_empty() const { return q_n_ == 0; }
  void step_clear() { q_n_ = 0; }
  [[nodiscard]] std::uint32_t steps_issued() const { return steps_; }

  // inputs, identity, power
  [[nodiscard]] bool home_switch() const { return el_pos_ <= 0; }
  // No primary home switch wired (the stack's mounts have none: the app never asks).
  [[nodiscard]] bool primary_home_switch() const { return false; }
  [[nodiscard]] std::uint32_t board_id() const { return 0x4C415A4Fu; }
  void idle(std::int64_t until_us) {
    if (in_pos_ < in_len_) return;
    std::int64_t target = until_us;
    if (q_n_ > 0 && q_[q_head_].t_us < target) target = q_[q_head_].t_us;
    if (now_us_ < write_done_us_ && write_done_us_ < target) target = write_done_us_;
    if (alarm_set_ && !alarm_fired_ && alarm_us_ - rtc_at_zero_us_ > now_us_ &&
        alarm_us_ - rtc_at_zero_us_ < target)
      target = alarm_us_ - rtc_at_zero_us_;
    if (target > now_us_) now_us_ = target;
    issue_due_steps();
    if (alarm_set_ && rtc_now().utc_us >= alarm_us_) alarm_fired_ = true;
  }
  // The harness's own time step between polls (the host's bytes take time on the wire).
  void advance(std::int64_t dt_us) {
    now_us_ += dt_us;
    issue_due_steps();
    if (alarm_set_ && rtc_now().utc_us >= alarm_us_) alarm_fired_ = true;
  }

 private:
  void issue_due_steps() {
    while (q_n_ > 0 && q_[q_head_].t_us <= now_us_) {
      const lazo::fw::BoardStep s = q_[q_head_];
      q_head_ = (q_head_ + 1) % kStepQueue;
      --q_n_;
      if (drivers_ && s.axis == 1) el_pos_ += s.dir;
      ++steps_;
    }
  }
  const std::uint8_t* in_ = nullptr;
  std::size_t in_len_ = 0;
  std::size_t in_pos_ = 0;
  std::uint8_t out_[1024] = {};
  std::size_t out_len_ = 0;
  std::int64_t now_us_ = 0;
  std::int64_t write_done_us_ = 0;
  std::uint32_t page_writes_ = 0;
  bool rtc_valid_ = false;
  std::int64_t rtc_at_zero_us_ = 0;
  bool alarm_set_ = false;
  bool alarm_fired_ = false;
  std::int64_t alarm_us_ = 0;
  bool drivers_ = false;
  lazo::fw::BoardStep q_[kStepQueue] = {};
  std::size_t q_head_ = 0;
  std::size_t q_n_ = 0;
  std::uint32_t steps_ = 0;
  std::int32_t el_pos_ = kElAboveSwitchSteps;
};
static_assert(lazo::fw::Board<QemuBoard>);

using CbTracker = lazo::fw::Tracker<QemuBoard, lazo::fw::StmCbMemory>;

const char* const kIss1 = "1 25544U 98067A   22234.80516302  .00007508  00000+0  13799-3 0  9999";
const char* const kIss2 = "2 25544  51.6443   6.5497 0005169 147.0432 333.3572 15.50290805355518";
const char* const kBootUtc = "2022-08-22T19:20:00Z";  // 25 min before the pass
// A deep-space set (SDP4: Molniya orbit, 12 h), case 09880 of Vallado's verification set, and a
// clock half an hour after its epoch: the second PLAN_ELEMENTS runs the planner on SDP4.
const char* const kDeep1 = "1 09880U 77021A   06176.56157475  .00000421  00000-0  10000-3 0  9814";
const char* const kDeep2 = "2 09880  64.5968 349.3786 7069051 270.0229  16.3320  2.00813614112380";
const char* const kDeepUtc = "2006-06-25T14:00:00Z";

// ---- The host's requests, as wire bytes.
struct Request {
  std::uint8_t type = 0;
  std::size_t offset = 0;  // into g_wire
  std::size_t size = 0;
};
constexpr std::size_t kMaxRequests = 12;
Request g_req[kMaxRequests];
std::size_t g_req_n = 0;
std::uint8_t g_wire[kMaxRequests * (1 + lazo::kLinkMaxEncoded)];
std::size_t g_wire_n = 0;
std::uint8_t g_seq = 0;

bool add_request(lazo::LinkType type, const std::uint8_t* payload, std::size_t n) {
  if (g_req_n >= kMaxRequests) return false;
  // As LinkClient transmits: a leading 00 (ends any partial frame), then the frame.
  g_wire[g_wire_n] = 0;
  const std::size_t w = lazo::link_build_frame(static_cast<std::uint8_t>(type), ++g_seq, payload, n,
                                               g_wire + g_wire_n + 1);
  if (w == 0) return false;
  g_req[g_req_n++] = Request{static_cast<std::uint8_t>(type), g_wire_n, w + 1};
  g_wire_n += w + 1;
  return true;
}

// HELLO, TIME_SET, the three records, PLAN_ELEMENTS, STATUS; then the STATUS sent while tracking.
bool build_requests(lazo::Instant boot_utc) {
  static std::uint8_t rec[512];
  if (!add_request(lazo::LinkType::kHello, nullptr, 0)) return false;
  std::uint8_t t[8];
  lazo::link_put_i64(t, boot_utc.utc_us);
  if (!add_request(lazo::LinkType::kTimeSet, t, sizeof t)) return false;
  const auto e = lazo::parse_tle(kIss1, std::strlen(kIss1), kIss2, std::strlen(kIss2));
  if (!e.has_value()) return false;
  const auto ne = lazo::encode_element_record(*e, rec, sizeof rec);
  if (!ne.has_value() || !add_request(lazo::LinkType::kRecord, rec, *ne)) return false;
  lazo::StationRecord s{};
  s.station = lazo::Geodetic{-34.587353, -58.520116, 25.0};
  s.dut1_s = -0.0214;
  s.refraction = lazo::refraction_standard();
  s.min_elevation_deg = 0.0;
  s.sun_exclusion_deg = 30.0;
  const auto ns = lazo::encode_station_record(s, rec, sizeof rec);
  if (!ns.has_value() || !add_request(lazo::LinkType::kRecord, rec, *ns)) return false;
  const auto nm = lazo::encode_mount_record(lazo::reference_mount_config(), rec, sizeof rec);
  if (!nm.has_value() || !add_request(lazo::LinkType::kRecord, rec, *nm)) return false;
  if (!add_request(lazo::LinkType::kPlanElements, nullptr, 0)) return false;
  if (!add_request(lazo::LinkType::kStatus, nullptr, 0)) return false;
  if (!add_request(lazo::LinkType::kStatus, nullptr, 0)) return false;  // sent during tracking
  // The deep-space session: ABORT (the pass), TIME_SET, RECORD element, PLAN_ELEMENTS.
  if (!add_request(lazo::LinkType::kAbort, nullptr, 0)) return false;
  const auto dt = lazo::parse_iso8601(kDeepUtc, std::strlen(kDeepUtc));
  if (!dt.has_value()) return false;
  lazo::link_put_i64(t, dt->utc_us);
  if (!add_request(lazo::LinkType::kTimeSet, t, sizeof t)) return false;
  const auto d = lazo::parse_tle(kDeep1, std::strlen(kDeep1), kDeep2, std::strlen(kDeep2));
  if (!d.has_value()) return false;
  const auto nd = lazo::encode_element_record(*d, rec, sizeof rec);
  if (!nd.has_value() || !add_request(lazo::LinkType::kRecord, rec, *nd)) return false;
  return add_request(lazo::LinkType::kPlanElements, nullptr, 0);
}
constexpr std::size_t kSetupRequests = 7;  // HELLO .. the first STATUS
constexpr std::size_t kTrackingStatus = 7;
constexpr std::size_t kDeepFirst = 8;  // ABORT .. PLAN_ELEMENTS
constexpr std::size_t kDeepPlan = 11;

QemuBoard g_board;
lazo::LinkReceiver g_rx;  // the host's receiver of the board's responses
lazo::qemu::Output g_out;

void put(const char* name, std::int64_t v) {
  g_out.put(name);
  g_out.put(' ');
  g_out.put_int(v);
  g_out.put('\n');
}

int fail(const char* why) {
  lazo::qemu::log("lazo_tracker_stack: ");
  lazo::qemu::log(why);
  lazo::qemu::log("\n");
  return 1;
}

// One poll + the board's idle, as the STM32 main loop does; then the host reads what came out.
// Returns 1 when a response arrived (*status, *type), 0 if none, -1 on a bad frame.
int step(CbTracker& tracker, std::uint8_t* type, std::uint8_t* status) {
  tracker.poll();
  g_board.idle(tracker.next_deadline_us());
  int got = 0;
  for (std::size_t i = 0; i < g_board.output_size(); ++i) {
    const auto r = g_rx.push(g_board.output()[i]);
    if (r == lazo::LinkReceiver::Result::kBadFrame) return -1;
    if (r == lazo::LinkReceiver::Result::kFrame && g_rx.frame().size >= 1) {
      *type = g_rx.frame().type;
      *status = g_rx.frame().payload[0];
      got = 1;
    }
  }
  g_board.clear_output();
  return got;
}

// Sends request k and polls until its response; false unless it is a response to it with status
// OK (or, with `also`, that status).
std::uint8_t g_last_type = 0;
std::uint8_t g_last_status = 0xFF;
bool transact(CbTracker& tracker, std::size_t k, const lazo::LinkStatus* also = nullptr,
              std::size_t n_also = 0) {
  g_last_type = 0;
  g_last_status = 0xFF;
  g_board.feed(g_wire + g_req[k].offset, g_req[k].size);
  for (int it = 0; it < 2'000'000; ++it) {
    std::uint8_t type = 0;
    std::uint8_t status = 0xFF;
    const int r = step(tracker, &type, &status);
    if (r < 0) return false;
    if (r == 1) {
      g_last_type = type;
      g_last_status = status;
      if (type != (g_req[k].type | lazo::kLinkResponseBit)) return false;
      bool ok = status == 0;
      for (std::size_t i = 0; i < n_also; ++i)
        ok = ok || status == static_cast<std::uint8_t>(also[i]);
      return ok;
    }
    g_board.advance(100);
  }
  return false;
}

std::uint32_t current_sp_depth() {
  extern std::uint32_t __stack_top __asm__("__stack_top");
  std::uint32_t sp = 0;
  __asm__ volatile("mov %0, sp" : "=r"(sp));
  return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(&__stack_top) - sp);
}

}  // namespace

int lazo_numerics_main(int argc, char** argv) {
  using lazo::fw::TrackerState;
  if (argc != 2) return fail("usage: lazo_tracker_stack OUT");
  if (!g_out.open(argv[1])) return fail("cannot open the output file");
  const auto boot = lazo::parse_iso8601(kBootUtc, std::strlen(kBootUtc));
  if (!boot.has_value() || !build_requests(*boot)) return fail("cannot build the requests");
  std::memset(g_eeprom, 0xFF, sizeof g_eeprom);  // erased
  const std::uint32_t loop_depth = current_sp_depth();

  // From here on: the tracker's stack (the requests are ready; the output is only written at
  // the end).
  lazo::qemu::stack_repaint();
  static CbTracker tracker(g_board, lazo::fw::TrackerConfig{});
  tracker.boot();
  for (std::size_t k = 0; k < kSetupRequests; ++k) {
    if (!transact(tracker, k)) {
      put("failed_request_type", g_req[k].type);
      put("response_type", g_last_type);
      put("response_status", g_last_status);
      (void)g_out.close();
      return fail("a setup request did not get an OK response (see the output file)");
    }
    if (g_req[k].type == static_cast<std::uint8_t>(lazo::LinkType::kPlanElements) &&
        tracker.state() != TrackerState::kArmed)
      return fail("PLAN_ELEMENTS answered OK but the tracker is not armed");
  }
  const std::uint32_t page_writes = g_board.page_writes();
  const std::uint32_t plan_bytes = tracker.store().active() >= 0
                                       ? tracker.store().active_header().length
                                       : 0;
  if (tracker.store().active() < 0 ||
      tracker.store().active_header().kind != lazo::PlanKind::kElements)
    return fail("no elements plan stored");
  const std::uint32_t after_plan = lazo::qemu::stack_high_water_bytes();

  // Alarm, homing, tracking until 5 s after the pass start (STATUS once tracking).
  bool homed = false;
  bool status_sent = false;
  std::uint8_t type = 0;
  std::uint8_t status = 0;
  for (long it = 0;; ++it) {
    if (it > 20'000'000) return fail("the pass did not start");
    if (step(tracker, &type, &status) < 0) return fail("bad frame from the board");
    const TrackerState s = tracker.state();
    if (s == TrackerState::kHoming) homed = true;
    if (s == TrackerState::kError || s == TrackerState::kNoPlan || s == TrackerState::kDone)
      return fail("the tracker left the pass before 5 s of tracking");
    if (s == TrackerState::kTracking && !status_sent) {
      if (!transact(tracker, kTrackingStatus)) return fail("STATUS during tracking failed");
      status_sent = true;
    }
    if (s == TrackerState::kTracking &&
        g_board.rtc_now().utc_us >= tracker.pass_start().utc_us + 5'000'000)
      break;
  }
  if (!homed) return fail("the tracker never homed");
  const std::uint32_t near_earth = lazo::qemu::stack_high_water_bytes();

  // The deep-space session (SDP4), measured on its own: the planner may find a pass (OK) or
  // refuse it (no pass in the window, too long for a slot); either way it ran on SDP4.
  lazo::qemu::stack_repaint();
  for (std::size_t k = kDeepFirst; k < kDeepPlan; ++k) {
    if (!transact(tracker, k)) return fail("a deep-space setup request did not get an OK response");
  }
  const lazo::LinkStatus refusals[] = {lazo::LinkStatus::kNoPass, lazo::LinkStatus::kPlanFailed,
                                       lazo::LinkStatus::kTooLarge};
  if (!transact(tracker, kDeepPlan, refusals, sizeof refusals / sizeof refusals[0]))
    return fail("PLAN_ELEMENTS (deep space): no answer, or an unexpected status");
  const std::uint32_t deep = lazo::qemu::stack_high_water_bytes();
  const std::uint32_t total = near_earth > deep ? near_earth : deep;

  put("stack_high_water_bytes", total);
  put("stack_high_water_to_armed_bytes", after_plan);
  put("stack_high_water_near_earth_session_bytes", near_earth);
  put("stack_high_water_deep_space_plan_bytes", deep);
  put("deep_space_plan_elements_status", g_last_status);
  put("loop_sp_depth_bytes", loop_depth);
  put("plan_bytes", plan_bytes);
  put("eeprom_page_writes_to_armed", page_writes);
  put("steps_issued", g_board.steps_issued());
  put("tracked_until_pass_start_plus_s", 5);
  if (!g_out.close()) return fail("output write failed");
  return 0;
}
