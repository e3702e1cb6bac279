// The plan executor: turns a PlanView into step/direction events per axis, at the microsecond,
// never exceeding an axis's max rate or max acceleration.
//
// Model (docs/formats.md section 3 has the derivation and the cost on a Cortex-M3):
//   * Each axis follows a reference trajectory r(t):
//       pre-positioning: a trapezoidal move (80 % of the limits by default) from the start
//         position to the run-up point, then a run-up at constant acceleration that arrives
//         at the first keyframe with its position AND rate at its time; on an axis with
//         backlash the run-up point is approached moving in the plan's first direction of
//         motion over more than the play (via an approach point beyond it when needed), so
//         the load is engaged on the side the plan's backlash compensation assumes
//         (BacklashLoad in mount.hpp, docs/mounts.md);
//       the plan: cubic Hermite interpolation of the keyframes (plan_format.hpp);
//       after the last keyframe: a stop at constant deceleration, then the executor is done.
//   * A tracking controller runs every tick (2 ms by default): per tick it picks ONE constant
//     acceleration a, |a| <= max accel, such that the velocity stays within +-max rate, from the
//     reference's acceleration (feed-forward) plus a minimum-time catch-up law on the error
//     (linear near zero, sqrt braking curve beyond). The commanded position x(t) is therefore
//     a C1 piecewise quadratic whose velocity obeys both limits everywhere.
//   * Steps are issued when x(t) crosses a threshold: from count n, a step in the direction of
//     the last step at n +- 1/2 (round to nearest), a step against it at n -+ (1/2 + h)
//     (h = hysteresis, 0.05 microstep; before the first step both at n +- 1/2). While
//     an axis moves one way the issued count is round(x(t)) (|count - x| <= 1/2, mean 0);
//     after a reversal it stays within 1/2 + h until the first step back, and a position at
//     rest -- even at a half-integer -- never chatters (the dead band h). Each step's time is the
//     first whole microsecond at or after the exact crossing (found by safeguarded Newton
//     iteration on the quadratic, no transcendental function), and never earlier than the
//     previous step of that axis + ceil(1e6 / max rate) microseconds.
//   * When the reference asks for more than the limits (an infeasible plan, a late start),
//     the controller saturates at the limits and the status reports the lag.
//   * Soft limits: the commanded position never leaves [ceil(min), floor(max)] of the axis's
//     soft limits in whole microsteps, so neither does the issued step count. Each tick's
//     acceleration is the one nearest the controller's wish for which the axis, braking at its
//     max acceleration from the end of the tick, still stops inside the limits (and stays
//     inside during the tick). A plan that goes beyond a limit is followed up to the limit and
//     reported (soft_limit_ticks), never executed past it. The start position must be inside.
//
// Times: the caller's clock, microseconds since the plan start (keyframe t_us = 0); the plan's
// header.time_bias_s is added to it before evaluating the plan (an event due at clock time c
// is the plan's motion at c + bias).
//
// Deterministic (same inputs, same events), no heap, no exceptions, no I/O.
#pragma once

#include <cstddef>
#include <cstdint>

#include "lazo/base/result.hpp"
#include "lazo/plan/plan.hpp"
#include "lazo/wire/plan_format.hpp"

namespace lazo {

struct StepEvent {
  std::int64_t t_us;  // clock time (us after the plan start) to issue the step
  std::uint8_t axis;  // 0 primary, 1 secondary
  std::int8_t dir;    // +1: the axis position (microsteps) increases; -1: decreases
};

// The level of the driver's DIR input for a step: +1 / -1 in motor terms.
constexpr int motor_direction(const AxisConfig& a, int dir) { return dir * a.direction; }

struct ExecutorConfig {
  std::int64_t tick_us = 2000;        // control period, 100 .. 100000 us
  double preposition_rate = 0.8;      // fraction of max rate for the pre-positioning move
  double preposition_accel = 0.8;     // fraction of max accel for pre-positioning, run-up, stop
  double hysteresis_usteps = 0.05;    // dead band against a reversal, (0, 0.5]
  double lag_threshold_usteps = 0.5;  // |x - r| above this, during the plan, counts as lag
  std::int64_t settle_us = 200000;    // kept running after the final stop
};

struct AxisExecStatus {
  std::int64_t position_usteps = 0;  // issued steps: the count the driver has
  std::uint64_t steps = 0;           // steps issued so far
  std::uint64_t delayed_steps = 0;   // steps the minimum-interval guard moved later
  double max_lag_usteps = 0;         // max |x - r| at tick starts within [t_first, t_last]
  std::int64_t max_lag_t_us = 0;
  std::uint32_t lag_ticks = 0;           // ticks of the plan with |x - r| > lag threshold
  std::int64_t first_lag_t_us = 0;       // valid when lag_ticks > 0
  std::uint32_t limited_ticks = 0;       // ticks of the plan where a limit clipped the demand
  std::uint32_t soft_limit_ticks = 0;    // ticks (any phase) where a soft limit clipped it
  std::int64_t min_position_usteps = 0;  // range of the issued step count
  std::int64_t max_position_usteps = 0;
  double max_abs_rate_usteps_s = 0;  // of the commanded trajectory
  double max_abs_accel_usteps_s2 = 0;
};

struct ExecutorStatus {
  AxisExecStatus axis[2];
  bool preposition_late = false;  // the pre-positioning move ends after the run-up should start
  [[nodiscard]] bool lagged() const { return axis[0].lag_ticks > 0 || axis[1].lag_ticks > 0; }
};

enum class ExecutorErrorCode : std::uint8_t {
  kNoKeyframes,
  kNonMonotonicKeyframes,  // keyframe `index` is not later than its predecessor
  kBadLimits,              // axis `axis`: max rate / accel / microstep size not usable
  kBadConfig,              // ExecutorConfig out of range
  kStartOutsideLimits,     // axis `axis`: the start position is outside its soft limits
};
const char* to_string(ExecutorErrorCode c);

struct ExecutorError {
  ExecutorErrorCode code;
  std::uint8_t axis = 0;
  std::size_t index = 0;
};
// "keyframe times not strictly increasing: keyframe 7", "...: axis 1"
std::size_t describe(const ExecutorError& e, char* out, std::size_t cap);

// Why Executor::next() gave no event: none before the horizon (the normal end of a call), or
// the plan is done (every event issued). Neither is a failure.
enum class NoStep : std::uint8_t { kHorizon, kDone };
const char* to_string(NoStep c);

class Executor {
 public:
  // start_usteps: where the axes are now; start_t_us: the clock now (normally before the
  // first keyframe: the pre-positioning needs the time). The plan's keyframe array must
  // outlive the executor.
  static Result<Executor, ExecutorError> create(const PlanView& plan,
                                                const std::int32_t (&start_usteps)[2],
                                                std::int64_t start_t_us,
                                                const ExecutorConfig& config = {});
  // The same in place (firmware: a static Executor, no 1.5 KB copy on the stack). On error the
  // executor is left done().
  Result<void, ExecutorError> reset(const PlanView& plan, const std::int32_t (&start_usteps)[2],
                                    std::int64_t start_t_us, const ExecutorConfig& config = {});

  // The next event with t_us < horizon_us, in time order over both axes (axis 0 first at
  // equal times), or why there is none: kHorizon (call again with a later horizon) or kDone.
  Result<StepEvent, NoStep> next(std::int64_t horizon_us);

  // The same over a streamed plan (open_plan): keyframes are decoded from its source as the
  // plan is executed, so RAM does not grow with the plan's length. The source must stay
  // readable while the executor runs; a read failure holds the last segment (stream_failed()).
  static Result<Executor, ExecutorError> create(const PlanStream& plan,
                                                const std::int32_t (&start_usteps)[2],
                                                std::int64_t start_t_us,
                                                const ExecutorConfig& config = {});
  Result<void, ExecutorError> reset(const PlanStream& plan, const std::int32_t (&start_usteps)[2],
                                    std::int64_t start_t_us, const ExecutorConfig& config = {});
  [[nodiscard]] bool stream_failed() const {
    return ax_[0].cursor.failed() || ax_[1].cursor.failed();
  }

  // Every event with t_us < until_us, into out[0 .. cap): returns the count written. If the
  // buffer fills, the remaining events stay queued for the next call.
  std::size_t run_until(std::int64_t until_us, StepEvent* out, std::size_t cap);

  // Same through a callback void(const StepEvent&); returns the number of events.
  template <class F>
  std::size_t for_each_until(std::int64_t until_us, F&& on_step) {
    std::size_t n = 0;
    while (const auto ev = next(until_us)) {
      on_step(*ev);
      ++n;
    }
    return n;
  }

  // True when both axes have stopped after the plan and every event has been returned.
  [[nodiscard]] bool done() const;
  // Clock time after which nothing more happens.
  [[nodiscard]] std::int64_t end_time_us() const;
  [[nodiscard]] const ExecutorStatus& status() const { return status_; }
  // Commanded (continuous) position and velocity of an axis at its current tick start.
  [[nodiscard]] double command_usteps(int axis) const { return ax_[axis].x0; }
  // The reference r(t) the controller tracks (pre-positioning, plan, stop), clock time.
  [[nodiscard]] AxisSample reference(int axis, std::int64_t t_us) const;
  // The commanded range of an axis (whole microsteps inside its soft limits).
  [[nodiscard]] double soft_min_usteps(int axis) const { return ax_[axis].lim_lo; }
  [[nodiscard]] double soft_max_usteps(int axis) const { return ax_[axis].lim_hi; }
  // Max rate (1e6 / min_step_interval_us <= the configured rate) and max acceleration of an
  // axis, in microsteps.
  [[nodiscard]] double max_rate_usteps_s(int axis) const { return ax_[axis].vmax; }
  [[nodiscard]] double max_accel_usteps_s2(int axis) const { return ax_[axis].amax; }
  [[nodiscard]] std::int64_t min_step_interval_us(int axis) const {
    return ax_[axis].min_interval_us;
  }

 private:
  // One trapezoidal move from rest to rest (seconds after its start).
  struct PreLeg {
    double x_from = 0, x_to = 0, dir = 0, a = 0, peak = 0, ta = 0, tc = 0, total = 0;
  };
  struct Axis {
    // limits, microsteps
    double vmax = 0;
    double amax = 0;
    double brake_a = 0;  // braking deceleration of the catch-up law
    double lim_lo = 0;   // soft limits, whole microsteps
    double lim_hi = 0;
    std::int64_t min_interval_us = 1;
    // reference: pre-positioning trapezoid (seconds after t_pp0)
    std::int64_t t_pp0 = 0;
    double x_start = 0;
    double x_runup = 0;
    PreLeg leg[2];  // to the run-up point, via an approach point when backlash needs one
    double pp_total = 0;
    // run-up: from x_runup at rest at t_run (us, plan time) with acceleration run_a
    double t_run = 0;
    double run_a = 0;
    // the plan and the stop
    HermiteCursor cursor;
    std::int64_t t_first = 0;
    std::int64_t t_last = 0;
    double p_last = 0;
    double r_last = 0;
    double stop_a = 0;         // signed deceleration after the last keyframe
    double stop_s = 0;         // its duration
    std::int64_t t_final = 0;  // clock time when the axis stops ticking
    // controller state at the start of the current tick, and the tick's motion
    std::int64_t tick_t = 0;  // clock time
    double x0 = 0;
    double v0 = 0;
    double a = 0;
    double x_end = 0;  // x and v at the end of the tick
    double v_end = 0;
    double t_vertex = 0;  // where v crosses 0 inside the tick (= tick length if it does not)
    double x_vertex = 0;
    AxisSample ref0{};
    AxisSample ref1{};
    // stepping
    std::int64_t count = 0;
    double tau = 0;    // seconds into the tick of the last crossing
    double x_tau = 0;  // x there (the level crossed, or x0 at the tick start)
    bool pending = false;
    StepEvent ev{};
    bool stepped = false;
    std::int8_t last_dir = 0;  // direction of the last step (0: none yet)
    std::int64_t last_step_t = 0;
    bool finished = false;
  };

  Result<void, ExecutorError> setup(const PlanHeader& header, const Keyframe& first,
                                    const Keyframe& last, const PlanStream* stream,
                                    const std::int32_t (&start_usteps)[2], std::int64_t start_t_us,
                                    const ExecutorConfig& config);
  static PreLeg make_leg(double x_from, double x_to, double v_peak, double accel);
  AxisSample reference_cursor(Axis& ax, std::int64_t t_plan_us);
  void begin_tick(int i);
  [[nodiscard]] int limit_side(const Axis& ax, double a) const;
  bool find_step(int i);
  bool ensure_pending(int i, std::int64_t horizon_us);

  const Keyframe* kf_ = nullptr;  // the keyframe array (null when streamed)
  std::size_t kf_n_ = 0;
  bool streamed_ = false;
  ExecutorConfig cfg_{};
  std::int64_t bias_us_ = 0;
  double tick_s_ = 0;
  double gain_k_ = 0;  // linear catch-up gain (1/s)
  double inv_tv_ = 0;  // 1 / velocity-loop time constant
  double hyst_ = 0;    // hysteresis (microsteps) against the last step's direction
  Axis ax_[2];
  ExecutorStatus status_{};
};

}  // namespace lazo
