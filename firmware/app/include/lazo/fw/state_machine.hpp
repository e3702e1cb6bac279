// The tracker's state machine (docs/board.md "State machine"): the stored plan and the motion.
//
//   boot: scan the two EEPROM slots, load the newest consistent plan, arm the RTC alarm
//         `lead_s` before its first keyframe.
//   pass: at the alarm - drivers on, home elevation on the switch (timeout: error, motors
//         off), then, when the mount has a primary home switch, the primary axis on its own
//         (run_primary_homing), then the core executor pre-positions both axes, waits for the start
//         instant and executes the plan (a labosat-v1 plan: its words replayed); drivers off, done.
//   moves: park, an Easycomm set point (the executor's pre-positioning to a one-keyframe
//         plan), a jog (constant rate towards a soft limit); each returns to the state it
//         began in.
//
// The protocol parts (native_server.hpp, easycomm_port.hpp, labosat_port.hpp,
// elements_mode.hpp) and the GPS (gps_port.hpp) drive it through its public members; it knows
// none of them. run() advances the motion; it never blocks.
#pragma once

#include <cstddef>
#include <cstdint>

#include "lazo/executor/energy.hpp"
#include "lazo/executor/executor.hpp"
#include "lazo/fw/board.hpp"
#include "lazo/fw/plan_store.hpp"
#include "lazo/fw/tracker_types.hpp"
#include "lazo/link/link.hpp"
#include "lazo/wire/labosat.hpp"
#include "lazo/wire/plan_format.hpp"

namespace lazo::fw {

// A set-point move (Easycomm AZ/EL): the axes to move and their angles in degrees (the
// azimuth any turn: the nearest equivalent inside the soft limits is taken). axes (native
// POINT): the angles are the axes' own, the azimuth's turn included (none is chosen).
struct SetPoint {
  bool set[2] = {false, false};
  double deg[2] = {0.0, 0.0};
  bool axes = false;
};
// A jog (Easycomm MU/MD/ML/MR) per axis: +1 towards the upper soft limit (right, up), -1
// towards the lower one, 0 no change.
struct Jog {
  int az = 0;
  int el = 0;
};

template <Board B, class Mem>
class TrackerMachine {
 public:
  // Easycomm set points in sky az/el on a calibrated mount (easycomm_port.hpp, TrackerMemory).
  static constexpr bool kSkyEasycomm = Mem::sky_easycomm;

  TrackerMachine(B& board, const TrackerConfig& cfg) : b_(board), cfg_(cfg), store_(board) {}

  // Boot: load the stored plan, arm. Call once.
  void boot() {
    store_.scan();
    load_active();
    // An aborted plan stays disarmed across a reset or power cycle (the abort mark,
    // plan_store.hpp).
    disarmed_ = kind_ != PlanKind::kNone && store_.read_mark();
    if (disarmed_) {
      b_.rtc_clear_alarm();  // a latched alarm flag (STM32: ALRF survives a reset) is not a wake-up
      state_ = TrackerState::kAborted;
      return;
    }
    arm();
  }

  // Advances the motion of the present state.
  void run() {
    switch (state_) {
      case TrackerState::kArmed: check_alarm(); break;
      case TrackerState::kHoming: run_homing(); break;
      case TrackerState::kTracking: run_tracking(); break;
      case TrackerState::kParking: run_parking(); break;
      case TrackerState::kSlewing: run_slew(); break;
      default: break;
    }
  }

  // The next time run() has something to do without a new event.
  [[nodiscard]] std::int64_t state_deadline_us() const {
    const std::int64_t now = b_.micros();
    switch (state_) {
      case TrackerState::kHoming:
      case TrackerState::kParking: return next_step_us_ > now ? next_step_us_ : now + 1000;
      case TrackerState::kSlewing:
        if (jog_) return next_step_us_ > now ? next_step_us_ : now + 1000;  // constant-rate steps
        return now + cfg_.lookahead_us / 2;
      case TrackerState::kTracking: return now + cfg_.lookahead_us / 2;
      case TrackerState::kArmed: {
        const std::int64_t until = alarm_utc_ - b_.rtc_now();
        return now + (until < 1000 ? 1000 : (until > 1'000'000 ? 1'000'000 : until));
      }
      default: return now + 100'000;
    }
  }

  [[nodiscard]] B& board() const { return b_; }
  [[nodiscard]] const TrackerConfig& config() const { return cfg_; }
  [[nodiscard]] TrackerState state() const { return state_; }
  [[nodiscard]] TrackerError last_error() const { return error_; }
  void set_error(TrackerError e) { error_ = e; }
  [[nodiscard]] std::uint32_t passes_done() const { return passes_done_; }
  [[nodiscard]] PlanStore<B>& store() { return store_; }
  [[nodiscard]] const PlanStore<B>& store() const { return store_; }
  [[nodiscard]] PlanKind plan_kind() const { return kind_; }
  [[nodiscard]] Instant pass_start() const { return pass_start_; }
  [[nodiscard]] Instant pass_end() const { return pass_end_; }
  [[nodiscard]] Instant alarm_time() const { return alarm_utc_; }
  [[nodiscard]] const std::int32_t* position() const { return pos_; }
  [[nodiscard]] const ExecutorStatus& executor_status() const { return exec_.status(); }
  // The emission windows of the plan being opened (elements mode: the on-board planner's).
  [[nodiscard]] EmissionWindow* windows() { return win_; }
  // The board's mount (docs/board.md "The board's mount"): the one Easycomm, parking and the
  // labosat-v1 replay move in, and whose soft limits bound every move but a native pass's.
  [[nodiscard]] const MountConfig& mount() const { return plan_.header.mount; }
  // The station latitude of the last native plan opened (0 before any): what places an
  // equatorial mount's polar axis for the Easycomm conversion of a calibrated board.
  [[nodiscard]] double station_lat_deg() const { return plan_.header.station.lat_deg; }

  // The axes in degrees (STATUS bytes 104..119): the position, and while a native plan runs,
  // the executor's reference now (where the plan wants the axes).
  LinkMotionStatus motion_status() const {
    LinkMotionStatus m;
    const auto udeg = [](double deg) {
      const double u = deg * 1e6;
      return u > 2.1e9 || u < -2.1e9 ? kLinkNoAngle
                                     : static_cast<std::int32_t>(u < 0 ? u - 0.5 : u + 0.5);
    };
    const bool plan_running = state_ == TrackerState::kTracking && kind_ == PlanKind::kNative;
    const std::int64_t now_plan = b_.micros() - offset_;
    for (int i = 0; i < 2; ++i) {
      m.position_udeg[i] = udeg(deg_from_usteps(axis_cfg(i), static_cast<double>(pos_[i])));
      if (plan_running)
        m.target_udeg[i] = udeg(
            deg_from_usteps(axis_cfg(i), exec_.reference(i, now_plan).pos_usteps));
    }
    return m;
  }
  LinkBoardStatus status() const {
    LinkBoardStatus s;
    s.firmware_version = kFirmwareVersion;
    s.board_id = b_.board_id();
    s.clock_utc_us = b_.rtc_now().utc_us;
    s.clock_valid = b_.rtc_valid() ? 1 : 0;
    s.state = static_cast<std::uint8_t>(state_);
    s.last_error = static_cast<std::uint8_t>(error_);
    s.plan_kind = static_cast<std::uint8_t>(kind_ == PlanKind::kNative ? source_kind_ : kind_);
    s.plan_id = store_.active() >= 0 ? store_.active_header().crc : 0;
    s.plan_seq = store_.active() >= 0 ? store_.active_header().seq : 0;
    s.pass_start_utc_us = kind_ != PlanKind::kNone ? pass_start_.utc_us : 0;
    s.pass_end_utc_us = kind_ != PlanKind::kNone ? pass_end_.utc_us : 0;
    s.alarm_utc_us = state_ == TrackerState::kArmed ? alarm_utc_.utc_us : 0;
    s.lead_s = cfg_.lead_s;
    if (kind_ != PlanKind::kNone) {
      const EnergyEstimate e = estimate_pass_energy(
          static_cast<double>(pass_end_ - pass_start_) * 1e-6, static_cast<double>(cfg_.lead_s));
      s.motor_on_ms = static_cast<std::uint32_t>(e.motor_on_s * 1000.0);
    }
    s.position_usteps[0] = pos_[0];
    s.position_usteps[1] = pos_[1];
    s.storage_bytes = store_.slot_data_capacity();
    return s;
  }

  // A native plan is being executed from the EEPROM (the bus must stay free for its reads).
  [[nodiscard]] bool streaming() const {
    return kind_ == PlanKind::kNative &&
           (state_ == TrackerState::kHoming || state_ == TrackerState::kTracking);
  }
  [[nodiscard]] bool moving() const {
    return state_ == TrackerState::kHoming || state_ == TrackerState::kTracking ||
           state_ == TrackerState::kParking || state_ == TrackerState::kSlewing;
  }
  // A pass is homing or running (no park, set point or jog then).
  [[nodiscard]] bool in_pass() const {
    return state_ == TrackerState::kTracking || state_ == TrackerState::kHoming;
  }

  // ---- the host's commands ------------------------------------------------------------------
  // The lead time changed (CONFIG): an armed plan's alarm moves with it.
  void set_lead_s(std::uint32_t lead) {
    cfg_.lead_s = lead;
    if (state_ == TrackerState::kArmed) arm();
  }
  // The RTC was set (TIME_SET, a GPS step): a plan waiting for its alarm, or for a valid clock,
  // is armed anew.
  void clock_changed() {
    if (state_ == TrackerState::kArmed || state_ == TrackerState::kNoPlan) arm();
  }
  // START: the stored plan armed again, a disarmed one too (its abort mark cleared).
  void start_stored_plan() {
    if (disarmed_) {
      disarmed_ = false;
      persist_disarmed();
    }
    arm();
  }
  // ABORT: the motion stopped, no alarm, the stored plan disarmed.
  void abort() {
    stop_motion();
    b_.rtc_clear_alarm();
    disarm();
  }
  // A new plan was stored and loaded (its own sequence number: the old abort mark does not
  // apply): armed.
  void arm_new_plan() {
    disarmed_ = false;
    arm();
  }
  // Easycomm SA/SE/RESET during a move: an immediate stop (like ABORT, no deceleration ramp;
  // the stored plan is disarmed as by ABORT), a set point waiting for the move is dropped.
  void halt() {
    stop_motion();
    jog_ = false;
    deferred_ = false;
    disarm();
  }
  [[nodiscard]] bool jogging() const { return jog_; }
  // One axis of a jog stops; the other goes on (run_slew ends the move when neither moves).
  void stop_jog_axis(int i) { target_[i] = pos_[i]; }
  // A set point ends a jog (from where it stopped, as the state before the jog), then moves.
  void set_point(const SetPoint& sp) {
    if (jog_) {
      stop_motion();
      jog_ = false;
      state_ = before_move_;
    }
    start_slew(sp);
  }

  // ---- moves: park, set point, jog ----------------------------------------------------------
  void start_park() {
    if (state_ != TrackerState::kSlewing && state_ != TrackerState::kParking) before_move_ = state_;
    b_.drivers_on(true);
    jog_ = false;
    deferred_ = false;  // a set point waiting for the queued steps: PARK is newer
    target_[0] = 0;
    target_[1] = home_usteps();
    next_step_us_ = b_.micros() + kDriverWakeUs;
    state_ = TrackerState::kParking;
  }
  // The equivalent of an Easycomm azimuth (any turn) inside the soft limits nearest the present
  // position: the shorter way round when both ways are inside, never more than one turn. false:
  // no equivalent inside the limits.
  bool azimuth_target(double deg, double* out) const {
    const AxisConfig& a = axis_cfg(0);
    if (!(deg > -1e6 && deg < 1e6)) return false;
    const double now = static_cast<double>(pos_[0]) * a.deg_per_microstep();
    double t = deg - 360.0 * static_cast<double>(static_cast<std::int64_t>((deg - now) / 360.0));
    while (t - now > 180.0) t -= 360.0;
    while (t - now < -180.0) t += 360.0;
    // t is the nearest equivalent (|t - now| <= 180); if it is outside, the other way round.
    if (t >= a.min_deg && t <= a.max_deg) return *out = t, true;
    const double other = t > now ? t - 360.0 : t + 360.0;
    if (other >= a.min_deg && other <= a.max_deg) return *out = other, true;
    return false;
  }
  // The last microstep inside the soft limit of axis i (max: hi, min: !hi).
  [[nodiscard]] std::int32_t limit_usteps(int i, bool hi) const {
    const AxisConfig& a = axis_cfg(i);
    const double u = (hi ? a.max_deg : a.min_deg) / a.deg_per_microstep();
    const double lim = 2147483647.0;
    const double c = u > lim ? lim : (u < -lim ? -lim : u);
    auto k = static_cast<std::int32_t>(c);  // toward zero
    if (hi && static_cast<double>(k) > c + 1e-9) --k;
    if (!hi && static_cast<double>(k) < c - 1e-9) ++k;
    return k;
  }
  // The microstep a set point of axis i at deg goes to: the nearest, inside the soft limits.
  [[nodiscard]] std::int32_t setpoint_usteps(int i, double deg) const {
    const double u = deg / axis_cfg(i).deg_per_microstep();
    const auto k = static_cast<std::int32_t>(u < 0 ? u - 0.5 : u + 0.5);
    if (k > limit_usteps(i, true)) return limit_usteps(i, true);
    if (k < limit_usteps(i, false)) return limit_usteps(i, false);
    return k;
  }
  // A jog (Hamlib M: MU/MD/ML/MR): constant rate (the park rate, home_rate_deg_s) towards the
  // axis's soft limit, until SA/SE/RESET, a set point, PARK or the limit. A second jog while one
  // runs adds or turns that axis; one during a set-point move or a park stops it first.
  void start_jog(const Jog& j) {
    // Like a set point, no jog from outside the soft limits (error: the elevation is lost
    // after a homing timeout; PARK brings it back).
    for (int i = 0; i < 2; ++i)
      if (pos_[i] < limit_usteps(i, false) || pos_[i] > limit_usteps(i, true)) return;
    const bool cont = state_ == TrackerState::kSlewing && jog_;
    const bool was_moving = state_ == TrackerState::kSlewing || state_ == TrackerState::kParking;
    if (!cont && was_moving) {
      stop_motion();
      deferred_ = false;
    }
    if (!was_moving) before_move_ = state_;  // the jog ends in the state it began in
    if (!cont) {
      target_[0] = pos_[0];
      target_[1] = pos_[1];
    }
    if (j.az != 0) target_[0] = limit_usteps(0, j.az > 0);
    if (j.el != 0) target_[1] = limit_usteps(1, j.el > 0);
    if (cont) return;
    if (target_[0] == pos_[0] && target_[1] == pos_[1]) {
      if (was_moving) end_move();  // at the limit already: the stopped move ends here
      return;
    }
    b_.drivers_on(true);
    next_step_us_ = b_.micros() + kDriverWakeUs;
    b_.rtc_clear_alarm();
    jog_ = true;
    state_ = TrackerState::kSlewing;
  }

 private:
  // A set-point move: the executor's pre-positioning (trapezoidal, 80 % of the axis limits) to a
  // one-keyframe plan at the target, inside the soft limits; a set outside them is ignored.
  // Not inlined: its one-keyframe plan view (a whole PlanHeader) is a local that must not join
  // the frame of the tracker's poll, which is on the stack of the deepest (planner) path.
  [[gnu::noinline]] void start_slew(const SetPoint& sp) {
    if (state_ == TrackerState::kSlewing || state_ == TrackerState::kParking) {
      if (!b_.step_queue_empty()) {  // let the queued steps land, then start from rest
        defer_ = sp;
        deferred_ = true;
        return;
      }
    }
    std::int32_t target[2] = {pos_[0], pos_[1]};
    double t_s = 0;
    for (int i = 0; i < 2; ++i) {
      if (!sp.set[i]) continue;
      const AxisConfig& a = axis_cfg(i);
      double want = sp.deg[i];
      // any turn: the nearest inside (POINT's axis angles: as given)
      if (i == 0 && !sp.axes && !azimuth_target(sp.deg[i], &want)) continue;
      if (!(want >= a.min_deg && want <= a.max_deg)) continue;
      target[i] = setpoint_usteps(i, want);
      // time of the trapezoid at 80 % rate / accel, bounded above: d / v + v / a
      const double v = 0.8 * a.max_rate_deg_s, acc = 0.8 * a.max_accel_deg_s2;
      const double d = (want - static_cast<double>(pos_[i]) * a.deg_per_microstep());
      const double t = (d < 0 ? -d : d) / v + v / acc;
      if (t > t_s) t_s = t;
    }
    // No axis took its angle (each that does adds v / acc > 0): ignored, whatever moves goes on.
    if (!(t_s > 0)) return;
    // This set point is the newest: one still waiting for queued steps must not follow it (at
    // the end of this move end_move would start it, and the axes would stop at the older one).
    deferred_ = false;
    if (target[0] == pos_[0] && target[1] == pos_[1]) {
      // There already: a move under way ends here (else it goes on to its older target).
      if (state_ == TrackerState::kSlewing || state_ == TrackerState::kParking) end_move();
      return;
    }
    slew_kf_.t_us = static_cast<std::int64_t>(t_s * 1e6) + 100'000;
    slew_kf_.pos_usteps[0] = target[0];
    slew_kf_.pos_usteps[1] = target[1];
    slew_kf_.rate_usteps_s[0] = slew_kf_.rate_usteps_s[1] = 0.0f;
    // The executor reads a plan view's header only in reset() (its mount and time bias) and
    // keeps a pointer to the keyframe: the view is a local, slew_kf_ the member that outlives it.
    // Copied whole from plan_ (its mount is the board's, load_mount): no default-initialised
    // header first.
    PlanView slew{plan_.header, &slew_kf_, 1, nullptr, 0};
    slew.header.time_bias_s = 0;
    const std::int32_t start[2] = {pos_[0], pos_[1]};
    if (!exec_.reset(slew, start, 0)) return;  // start outside the soft limits: no move
    if (state_ != TrackerState::kSlewing && state_ != TrackerState::kParking) before_move_ = state_;
    b_.drivers_on(true);
    offset_ = b_.micros() + kDriverWakeUs;
    b_.rtc_clear_alarm();
    jog_ = false;
    state_ = TrackerState::kSlewing;
  }
  void run_slew() {
    if (jog_) {
      if (move_towards_target() && b_.step_queue_empty()) {
        jog_ = false;
        end_move();
      }
      return;
    }
    const std::int64_t horizon = b_.micros() - offset_ + cfg_.lookahead_us;
    while (b_.step_queue_free() > 0) {
      const auto ev = exec_.next(horizon);
      if (!ev) break;
      push_step(ev->axis, ev->dir, ev->t_us + offset_);
    }
    if (exec_.done() && b_.step_queue_empty()) end_move();
  }
  void run_parking() {
    if (move_towards_target() && b_.step_queue_empty()) end_move();
  }
  // A slew or a park reached its target: start the set point that arrived meanwhile, if it
  // moves anything; otherwise drivers off and back to the state before the move: a pass that
  // was armed is re-armed (it still runs at its time); an aborted plan stays aborted and an
  // error stays (a move never arms a plan). A deferred set point that needs no move (the same
  // target again) ends the move too, drivers off.
  void end_move() {
    b_.drivers_on(false);
    if (deferred_) {
      deferred_ = false;
      state_ = before_move_;
      start_slew(defer_);
      if (state_ == TrackerState::kSlewing) return;
    }
    if (disarmed_ || before_move_ == TrackerState::kAborted) {
      state_ = TrackerState::kAborted;
      return;
    }
    if (before_move_ == TrackerState::kError) {
      state_ = TrackerState::kError;
      return;
    }
    arm();  // a stored pass still runs at its time
    if (state_ == TrackerState::kNoPlan && kind_ != PlanKind::kNone) state_ = TrackerState::kDone;
  }

  // The abort mark (plan_store.hpp) follows disarmed_; the request is answered after its write
  // cycle, so an acknowledged ABORT survives a power cut. A mark that cannot be written: error
  // "storage" (the abort itself holds until the next reboot).
  void persist_disarmed() {
    if (store_.active() < 0) return;
    const std::int64_t until = b_.micros() + 50'000;
    while (b_.eeprom_write_busy() && b_.micros() < until) b_.idle(until);
    bool ok = store_.write_mark(disarmed_);
    while (ok && b_.eeprom_write_busy() && b_.micros() < until) b_.idle(until);
    ok = ok && !b_.eeprom_write_busy() && !b_.eeprom_write_failed() &&
         store_.read_mark() == disarmed_;
    if (!ok) error_ = TrackerError::kStorage;
  }
  // A stop (ABORT, Easycomm SA/SE): the stored plan, if any, is disarmed.
  void disarm() {
    const bool was = disarmed_;
    disarmed_ = kind_ != PlanKind::kNone;
    state_ = TrackerState::kAborted;
    if (disarmed_ && !was) persist_disarmed();
  }

  // ---- the board's mount (docs/board.md "The board's mount") ---------------------------------
  // The reference design's mount: 400 full steps x 1/16, direct drive, 30 deg/s, 20 deg/s^2,
  // az -270..270, el 0..90, homes 0 (= lazo::reference_mount_config(); test
  // EasycommMount.DefaultMountIsTheReferenceMount).
  static MountConfig default_mount() {
    MountConfig m;  // AxisConfig's defaults are the reference axis but for the limits
    m.axis[1].min_deg = 0;
    m.axis[1].max_deg = 90;
    return m;
  }
  // The active native plan's mount is the last one given (every later one came with a later
  // plan); it is kept in the EEPROM's mount area for when a labosat-v1 plan, or none, is active.
  // Otherwise the stored mount, else the default. It lives in plan_.header.mount (no native plan
  // is loaded then: the STM32 CB image has no RAM for a second MountConfig); called at the end
  // of every load_active().
  void load_mount() {
    if (kind_ == PlanKind::kNative) {
      // No write while the mount moves (the running plan's reads); none when it is there already.
      if (!moving() && store_.mount_area_free()) store_.write_mount(plan_.header.mount);
      return;
    }
    // read straight into the board's mount (no second MountConfig on the stack)
    if (!store_.read_mount(&plan_.header.mount)) plan_.header.mount = default_mount();
  }

 public:
  // ---- the stored plan ------------------------------------------------------------------------
  void load_active() {
    kind_ = PlanKind::kNone;
    if (store_.active() >= 0 && !load_from(true)) {
      kind_ = PlanKind::kNone;
      error_ = TrackerError::kBadStoredPlan;
    }
    load_mount();
  }
  // Checks the active (true) or the newly written (false) plan. Both kinds stay in EEPROM: a
  // native plan is opened as a stream (every CRC, the header, every keyframe and the windows
  // checked; the executor then decodes the keyframes from the EEPROM as it goes), a labosat
  // plan is replayed from there a few words at a time.
  bool load_from(bool active) {
    kind_ = PlanKind::kNone;
    const std::uint32_t len = active ? store_.active_header().length : store_.length();
    const PlanKind kind = active ? store_.active_header().kind : store_.kind();
    if (kind == PlanKind::kNative || kind == PlanKind::kElements) {
      stream_active_ = active;
      PlanSource src;
      src.read = &TrackerMachine::read_stream;
      src.ctx = this;
      src.size = len;
      // Into plan_ itself: a PlanStream through a Result would be ~600 bytes more of stack.
      if (!open_plan(src, win_, Mem::windows, &plan_)) return false;
      // The executor must accept it (limits, config) before it is stored.
      const std::int32_t start[2] = {0, 0};
      if (!exec_.reset(plan_, start, plan_.first.t_us - 1'000'000)) return false;
      pass_start_ = plan_.header.start + plan_.first.t_us;
      pass_end_ = plan_.header.start + plan_.last.t_us;
    } else if (kind == PlanKind::kLabosat) {
      std::uint8_t hdr[kLabosatSlotHeaderBytes];
      if (!read_plan(active, 0, hdr, sizeof hdr) || !parse_labosat_slot_header(hdr, len, &lab_))
        return false;
      // Word times must not decrease (the replay relies on it).
      std::uint8_t buf[64];
      std::uint32_t prev = 0;
      for (std::uint32_t i = 0; i < lab_.word_count; i += 16) {
        const std::uint32_t k = lab_.word_count - i < 16 ? lab_.word_count - i : 16;
        if (!read_plan(active, kLabosatSlotHeaderBytes + 4 * i, buf, 4 * k)) return false;
        for (std::uint32_t j = 0; j < k; ++j) {
          const std::uint32_t t = get_u32_be(buf + 4 * j) >> 8;
          if (t < prev) return false;
          prev = t;
        }
      }
      pass_start_ = Instant::from_unix_s(lab_.reference_time_s);
      pass_end_ = pass_start_ + static_cast<std::int64_t>(prev) * 1000;
    } else {
      return false;
    }
    kind_ = kind == PlanKind::kElements ? PlanKind::kNative : kind;  // executed as a native plan
    source_kind_ = kind;
    return true;
  }

 private:
  bool read_plan(bool active, std::uint32_t off, std::uint8_t* out, std::size_t n) {
    return active ? store_.read_active(off, out, n) : store_.read_new(off, out, n);
  }
  static bool read_stream(const void* ctx, std::size_t off, std::uint8_t* out, std::size_t n) {
    auto* t = static_cast<TrackerMachine*>(const_cast<void*>(ctx));
    return t->read_plan(t->stream_active_, static_cast<std::uint32_t>(off), out, n);
  }

  // ---- the pass ---------------------------------------------------------------------------------
  void arm() {
    if (kind_ == PlanKind::kNone) {
      state_ = TrackerState::kNoPlan;
      return;
    }
    if (!b_.rtc_valid()) {
      error_ = TrackerError::kClockNotSet;
      state_ = TrackerState::kNoPlan;
      return;
    }
    alarm_utc_ = pass_start_ - static_cast<std::int64_t>(cfg_.lead_s) * kMicrosPerSecond;
    if (b_.rtc_now() >= pass_end_) {
      b_.rtc_clear_alarm();
      state_ = TrackerState::kNoPlan;
      return;
    }
    b_.rtc_set_alarm(alarm_utc_);
    state_ = TrackerState::kArmed;
  }

  void check_alarm() {
    if (!b_.rtc_alarm_fired() && b_.rtc_now() < alarm_utc_) return;
    b_.rtc_clear_alarm();
    if (b_.rtc_now() >= pass_end_) {
      error_ = TrackerError::kPassMissed;
      state_ = TrackerState::kError;
      return;
    }
    b_.drivers_on(true);
    motion_t0_ = b_.micros() + kDriverWakeUs;
    next_step_us_ = motion_t0_;
    homing_primary_ = false;
    state_ = TrackerState::kHoming;
  }

  // The native plan's mount while one is loaded, else the board's (labosat-v1 words are driver
  // steps of that mount: the default one has 0.05625 deg steps and direction +1).
  [[nodiscard]] const AxisConfig& axis_cfg(int i) const { return plan_.header.mount.axis[i]; }
  [[nodiscard]] std::int64_t step_interval_us(int axis) const {
    const double per = axis_cfg(axis).deg_per_microstep();
    const double us = per / cfg_.home_rate_deg_s * 1e6;
    return us < 50.0 ? 50 : static_cast<std::int64_t>(us);
  }
  [[nodiscard]] std::int32_t home_usteps(int axis = 1) const {
    const AxisConfig& a = axis_cfg(axis);
    const double s = a.home_deg / a.deg_per_microstep();
    return static_cast<std::int32_t>(s < 0 ? s - 0.5 : s + 0.5);
  }
  bool push_step(int axis, int dir, std::int64_t t_us) {
    // The mount's soft limits bound every move (a step towards the inside is always allowed),
    // but homing (the elevation is unknown until the switch) and a native pass (its executor
    // keeps the plan's limits, which are this mount's).
    if (state_ != TrackerState::kHoming &&
        !(state_ == TrackerState::kTracking && kind_ == PlanKind::kNative)) {
      const std::int32_t to = pos_[axis] + dir;
      if ((dir > 0 && to > limit_usteps(axis, true)) || (dir < 0 && to < limit_usteps(axis, false)))
        return false;
    }
    const int mdir = motor_direction(axis_cfg(axis), dir);
    if (!b_.step_push(
            BoardStep{t_us, static_cast<std::uint8_t>(axis), static_cast<std::int8_t>(mdir)}))
      return false;
    pos_[axis] += dir;
    return true;
  }

  void run_homing() {
    const std::int64_t now = b_.micros();
    if (homing_primary_) {
      run_primary_homing(now);
      return;
    }
    if (b_.home_switch()) {
      if (!b_.step_queue_empty()) return;  // the step in flight lands first
      pos_[1] = home_usteps();
      if (mount().model.primary_home_switch()) {  // then the primary axis on its switch
        homing_primary_ = true;
        home_dir_ = b_.primary_home_switch() ? 1 : -1;
        home_travel_ = 0;
        motion_t0_ = now;
        next_step_us_ = now;
        return;
      }
      begin_tracking();
      return;
    }
    if (now - motion_t0_ > cfg_.home_timeout_us) {
      stop_motion();
      error_ = TrackerError::kHomeTimeout;
      state_ = TrackerState::kError;
      return;
    }
    if (now < next_step_us_ || !b_.step_queue_empty()) return;
    push_step(1, -1, now);
    next_step_us_ = now + step_interval_us(1);
  }

  // The primary axis on its home switch (board.hpp primary_home_switch()): the switch is closed
  // from the home angle down to the lower soft limit and open above it, so its state says which
  // way home is. Open: down until it closes. Closed: up until it opens, then down onto the edge,
  // so the edge is always found moving down (the same backlash side). The axis is then at its
  // home angle (AxisConfig::home_deg of axis 0). Bounded like the elevation's seek (the homing
  // timeout, counted from the start of this seek) and by the travel: an axis inside its soft
  // limits finds the edge within their span plus one step; more is a switch that never
  // changes (broken, unwired): error kHomeTimeout, motors off.
  void run_primary_homing(std::int64_t now) {
    const bool closed = b_.primary_home_switch();
    if (closed == (home_dir_ < 0)) {
      if (!b_.step_queue_empty()) return;  // the step in flight lands first
      if (home_dir_ < 0) {
        pos_[0] = home_usteps(0);
        begin_tracking();
        return;
      }
      home_dir_ = -1;  // off the closed side: back onto the edge
    }
    const AxisConfig& a = axis_cfg(0);
    const double span = (a.max_deg - a.min_deg) / a.deg_per_microstep() + 1.0;
    if (now - motion_t0_ > cfg_.home_timeout_us || static_cast<double>(home_travel_) > span) {
      stop_motion();
      error_ = TrackerError::kHomeTimeout;
      state_ = TrackerState::kError;
      return;
    }
    if (now < next_step_us_ || !b_.step_queue_empty()) return;
    if (push_step(0, home_dir_, now)) ++home_travel_;
    next_step_us_ = now + step_interval_us(0);
  }

  void begin_tracking() {
    const Instant utc0 = b_.rtc_now();
    const std::int64_t m0 = b_.micros();
    // micros = plan clock + offset_ (plan clock: us after the plan's start instant)
    const Instant origin = kind_ == PlanKind::kNative ? plan_.header.start : pass_start_;
    offset_ = m0 - (utc0 - origin);
    if (kind_ == PlanKind::kNative) {
      const std::int32_t start[2] = {pos_[0], pos_[1]};
      if (!exec_.reset(plan_, start, (utc0 - origin) + kDriverWakeUs)) {
        stop_motion();
        error_ = TrackerError::kExecutor;
        state_ = TrackerState::kError;
        return;
      }
    } else {
      // labosat: move to the start position at the homing rate, then replay the words.
      target_[0] = lab_.start_az_steps;
      target_[1] = lab_.start_el_steps;
      next_step_us_ = m0;
      lab_next_ = 0;
      lab_pending_[0] = lab_pending_[1] = 0;
      lab_next_t_ = 0;
    }
    state_ = TrackerState::kTracking;
  }

  void run_tracking() {
    if (kind_ == PlanKind::kNative) {
      const std::int64_t horizon = b_.micros() - offset_ + cfg_.lookahead_us;
      while (b_.step_queue_free() > 0) {
        const auto ev = exec_.next(horizon);
        if (!ev) break;
        push_step(ev->axis, ev->dir, ev->t_us + offset_);
      }
      if (exec_.stream_failed()) {  // an EEPROM read of the running plan failed
        stop_motion();
        error_ = TrackerError::kBadStoredPlan;
        state_ = TrackerState::kError;
        return;
      }
      if (exec_.done() && b_.step_queue_empty()) finish_pass();
      return;
    }
    run_labosat();
  }

  // Constant-rate move towards target_ (both axes); true when there.
  bool move_towards_target() {
    const std::int64_t now = b_.micros();
    if (now < next_step_us_) return false;
    bool moved = false;
    for (int i = 0; i < 2; ++i) {
      if (pos_[i] == target_[i] || b_.step_queue_free() == 0) continue;
      if (!push_step(i, target_[i] > pos_[i] ? 1 : -1, now)) {
        target_[i] = pos_[i];  // the soft limit: no further
        continue;
      }
      moved = true;
    }
    if (!moved) return pos_[0] == target_[0] && pos_[1] == target_[1];
    next_step_us_ = now + (step_interval_us(0) > step_interval_us(1) ? step_interval_us(0)
                                                                     : step_interval_us(1));
    return false;
  }

  void run_labosat() {
    // Positioning first (before the reference time), then each word's steps at its time.
    if (lab_next_ == 0 && lab_pending_[0] == 0 && lab_pending_[1] == 0 &&
        (pos_[0] != target_[0] || pos_[1] != target_[1])) {
      move_towards_target();
      return;
    }
    const std::int64_t now_plan = b_.micros() - offset_;
    for (;;) {
      if (lab_pending_[0] == 0 && lab_pending_[1] == 0) {
        if (lab_next_ >= lab_.word_count) break;
        std::uint8_t w[4];
        if (!store_.read_active(kLabosatSlotHeaderBytes + 4 * lab_next_, w, 4)) {
          stop_motion();
          error_ = TrackerError::kBadStoredPlan;
          state_ = TrackerState::kError;
          return;
        }
        const LabosatSteps s = labosat_steps(lab_, get_u32_be(w));
        ++lab_next_;
        lab_pending_[0] = s.az;
        lab_pending_[1] = s.el;
        lab_next_t_ = static_cast<std::int64_t>(s.time_ms) * 1000;
        if (s.az == 0 && s.el == 0)
          continue;  // a word without steps: the next one (it held the replay a poll)
      }
      if (lab_next_t_ > now_plan + cfg_.lookahead_us) return;
      bool pushed = false;
      for (int i = 0; i < 2; ++i) {
        if (lab_pending_[i] == 0 || b_.step_queue_free() == 0) continue;
        const int dir = lab_pending_[i] > 0 ? 1 : -1;
        push_step(i, dir, lab_next_t_ + offset_);
        lab_pending_[i] -= dir;
        pushed = true;
      }
      if (!pushed) return;  // queue full
      lab_next_t_ += cfg_.legacy_step_gap_us;
    }
    if (b_.step_queue_empty()) finish_pass();
  }

  void finish_pass() {
    b_.drivers_on(false);
    ++passes_done_;
    state_ = TrackerState::kDone;
  }

 public:
  // Stops where the steps already queued end: they are at most the look-ahead ahead of their
  // time, so they are let run out before the drivers go off, and the position the app counted
  // (pos_, what STATUS and Easycomm report) stays the motors'; dropping them (drivers off clears
  // the queue) would leave the count up to lookahead_us of steps ahead of the motors.
  void stop_motion() {
    const std::int64_t until = b_.micros() + cfg_.lookahead_us + 2'000;
    while (!b_.step_queue_empty() && b_.micros() < until) b_.idle(until);
    b_.step_clear();  // nothing is left unless a step was queued beyond the look-ahead
    b_.drivers_on(false);
  }

 private:
  B& b_;
  TrackerConfig cfg_;
  PlanStore<B> store_;

  // the plan: none is held in RAM (tracker_types.hpp, TrackerMemory)
  EmissionWindow win_[Mem::windows] = {};
  PlanStream plan_{};          // the native plan, streamed from the EEPROM; its header's mount is
                               // the board's mount when no native plan is loaded (load_mount)
  bool stream_active_ = true;  // plan_ reads the active slot (false: the new one, at commit)
  PlanKind kind_ = PlanKind::kNone;
  PlanKind source_kind_ = PlanKind::kNone;  // kElements: planned on the board (STATUS)
  LabosatHeader lab_{};
  Instant pass_start_{};
  Instant pass_end_{};
  Instant alarm_utc_{};

  // motion
  TrackerState state_ = TrackerState::kNoPlan;
  TrackerState before_move_ = TrackerState::kNoPlan;  // the state a park / slew returns to
  bool disarmed_ = false;  // the stored plan was aborted: armed only by START or a new plan
  TrackerError error_ = TrackerError::kNone;
  bool jog_ = false;       // the kSlewing move is a jog (constant rate to target_)
  bool deferred_ = false;  // defer_ waits for the queued steps of the present move
  SetPoint defer_{};
  Keyframe slew_kf_{};  // the one keyframe of a set-point move (start_slew)
  Executor exec_{};
  std::int64_t offset_ = 0;
  std::int64_t motion_t0_ = 0;
  // kHoming with the elevation home: the primary axis seeks its switch
  bool homing_primary_ = false;
  int home_dir_ = -1;             // the primary seek's direction (+1 up, -1 down)
  std::int64_t home_travel_ = 0;  // microsteps of the primary seek so far
  std::int64_t next_step_us_ = 0;
  std::int32_t pos_[2] = {0, 0};
  std::int32_t target_[2] = {0, 0};
  std::uint32_t lab_next_ = 0;
  std::int32_t lab_pending_[2] = {0, 0};
  std::int64_t lab_next_t_ = 0;
  std::uint32_t passes_done_ = 0;
};

}  // namespace lazo::fw
