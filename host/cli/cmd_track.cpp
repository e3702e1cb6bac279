// lazo track --elements F --sat SEL --station S --rotator (hamlib:MODEL[:DEV[:SPEED]] |
// rotctld:HOST:PORT)
//            [--pass-at T] [--from T] [--to T] [--time-scale X] [--min-el D] [--interval-s S]
//            [--rate-deg-s R] [--accel-deg-s2 A] [--lead-s L] [--log FILE] [--no-park]
// Real-time tracking of one pass with any Hamlib rotator (docs/track.md): the pass is planned
// by the core planner exactly as `lazo plan` plans it (unwrap into the rotator's limits, keyhole,
// pre-position), then commanded ahead of time by the measured command latency.
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "cli.hpp"
#include "config_defaults.hpp"
#include "lazo/host/app/pass_select.hpp"
#include "lazo/host/app/rotator_plan.hpp"
#include "lazo/host/app/sky_track.hpp"
#include "lazo/host/io/elements_io.hpp"
#include "lazo/host/io/errors.hpp"
#include "lazo/host/io/mount_config.hpp"
#include "lazo/host/io/pointing_model_io.hpp"
#include "lazo/host/rotators/rotator.hpp"
#include "lazo/mount/mount.hpp"
#include "lazo/passes/passes.hpp"
#include "lazo/plan/planner.hpp"
#include "lazo/sgp4/sgp4.hpp"
#include "options.hpp"

namespace lazo::cli {
namespace {

volatile std::sig_atomic_t g_interrupted = 0;
void on_sigint(int) { g_interrupted = 1; }

struct TrackArgs {
  FilterArgs filter;  // --dark, --sunlit, --eclipsed, --visible, --twilight (pass_select.hpp)
  std::string elements, sat, rotator, pass_at, from, to, log;
  std::optional<double> min_el;
  double time_scale = 1.0;
  double interval_s = 1.0;
  double rate_deg_s = 6.0;
  double accel_deg_s2 = 30.0;
  std::optional<double> lead_s;
  bool no_park = false;
  int timeout_ms = 3000;
  bool no_checksum = false;
  bool strict = false;
  bool force = false;
  bool verbose = false;
  std::string mount;  // --mount: the rotator's alignment and pointing model from a mount config
  ObserverArgs observer;
};

Vec3 direction(double az_deg, double el_deg) {
  const double a = az_deg * kDegToRad, e = el_deg * kDegToRad;
  return {std::cos(e) * std::sin(a), std::cos(e) * std::cos(a), std::sin(e)};
}
double separation_deg(Vec3 a, Vec3 b) {
  const double na = std::sqrt(a.x * a.x + a.y * a.y + a.z * a.z),
               nb = std::sqrt(b.x * b.x + b.y * b.y + b.z * b.z);
  const double c = (a.x * b.x + a.y * b.y + a.z * b.z) / (na * nb);
  const Vec3 x{a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
  const double s = std::sqrt(x.x * x.x + x.y * x.y + x.z * x.z) / (na * nb);
  return std::atan2(s, c) * kRadToDeg;
}

// The pass to track: the one of --pass-at T (in progress at T, else the next to rise), else
// the next to rise after the start of the run -- chosen by the rule of `lazo plan` (pass_select).
Pass find_pass(const TrackArgs& a, const sgp4::Propagator& prop, const ElementSet& e,
               const Observer& obs) {
  PassSettings s;
  s.refraction = obs.refraction();
  s.compute_lighting = false;
  const bool at = !a.pass_at.empty();
  return select_pass(prop, e, obs, s,
                     PassChoice{a.pass_at, !at, at ? std::string() : a.from, a.min_el.value_or(0.0),
                                &a.filter});
}

class Log {
 public:
  explicit Log(const std::string& path) : path_(path) {
    if (path.empty()) return;
    f_ = std::fopen(path.c_str(), "w");
    if (f_ == nullptr) throw host::InputError(fmt::format("--log: {}: cannot create", path));
  }
  ~Log() {
    if (f_ != nullptr) std::fclose(f_);
  }
  Log(const Log&) = delete;
  Log& operator=(const Log&) = delete;
  void write(const nlohmann::ordered_json& j) {
    if (f_ == nullptr) return;
    const std::string s = j.dump() + "\n";
    if (std::fwrite(s.data(), 1, s.size(), f_) != s.size() || std::fflush(f_) != 0)
      throw host::RuntimeError(fmt::format("--log: {}: write error", path_));
  }

 private:
  std::string path_;
  std::FILE* f_ = nullptr;
};

double round_to(double v, double q) { return std::round(v / q) * q; }

// How to get the next pass, for a refusal: its AOS after --from when one is found.
std::string next_pass_hint(const TrackArgs& a, const sgp4::Propagator& prop, const ElementSet& e,
                           const Observer& obs, Instant from) {
  const double age_days = static_cast<double>(from - e.epoch) * 1e-6 / 86400.0;
  try {
    PassSettings s;
    s.refraction = obs.refraction();
    s.compute_lighting = false;
    const Pass next = select_pass(prop, e, obs, s,
                                  PassChoice{std::string(), true, iso(from, 3),
                                             a.min_el.value_or(0.0), &a.filter});
    return fmt::format(
        "the next pass rises {} (drop --pass-at to track it, or --pass-at {}){}",
        shown(next.aos.t, 0), shown(next.tca.t, 0),
        age_days > 14
            ? fmt::format(", but the elements are {:.0f} days old at --from: fetch new ones",
                          age_days)
            : "");
  } catch (const host::Error&) {
    // No next pass to name: none found, or the elements are too old to search with (the age
    // check of select_pass); say which.
    if (age_days > 14)
      return fmt::format(
          "the elements are {:.0f} days old at --from: fetch new ones to track a later pass",
          age_days);
    return "drop --pass-at to track the next pass after --from";
  }
}

// Azimuth 0..360 and elevation of an ENU direction.
void az_el_of(const Vec3& v, double* az, double* el) {
  *az = std::atan2(v.x, v.y) * kRadToDeg;
  if (*az < 0) *az += 360.0;
  *el = std::atan2(v.z, std::hypot(v.x, v.y)) * kRadToDeg;
}
// The satellite's azimuth and elevation at t (NaN when SGP4 fails there).
void sky_az_el(const SkyTrack& sky, Instant t, double* az, double* el) {
  *az = NAN;
  *el = NAN;
  if (const auto v = sky.enu(t)) az_el_of(*v, az, el);
}

// A refusal that --force turns into a warning.
void refuse_unless_forced(const TrackArgs& a, const std::string& why) {
  if (!a.force) throw host::InputError(why + "; --force runs it anyway");
  std::fprintf(stderr, "lazo: warning (--force): %s\n", why.c_str());
}

// The satellite, the pass and the sky of a run, before the rotator is opened.
struct TrackTarget {
  std::vector<ElementSet> sets;
  const ElementSet* e = nullptr;
  std::optional<sgp4::Propagator> prop;
  Instant from{};
  Pass pass{};
  std::optional<SkyTrack> sky;
  Instant t_end{};
};

void find_target(const TrackArgs& a, const Observer& obs, TrackTarget* t) {
  std::vector<host::SkippedSet>
      skipped;  // a bad set of another object is skipped (--strict: refused)
  t->sets = read_element_file(a.elements, a.no_checksum, a.strict, &skipped);
  t->e = &select_satellite(t->sets, skipped, a.sat);
  const ElementSet& e = *t->e;
  auto prop = sgp4::Propagator::create(e);
  if (!prop)
    throw host::InputError(fmt::format("{} ({}): cannot initialise SGP4: {}", e.name, e.norad_id,
                                       sgp4::to_string(prop.error().code)));
  t->prop.emplace(*prop);
  t->from = parse_time_arg("--from", a.from.empty() ? "now" : a.from);
  t->pass = find_pass(a, *t->prop, e, obs);
  const Pass& pass = t->pass;
  t->sky.emplace(
      SkyTrack{&*t->prop, obs.frame_at(pass.tca.t), obs.dut1_at(pass.tca.t), obs.refraction()});
  t->t_end = pass.los.t;
  if (!a.to.empty()) {
    const Instant to = parse_time_arg("--to", a.to);
    if (!(pass.aos.t + 2 * kMicrosPerSecond < to))
      throw host::InputError(fmt::format("--to: {} is not after the pass's AOS {}", shown(to, 3),
                                         shown(pass.aos.t, 3)));
    t->t_end = std::min(t->t_end, to);
  }
  // A pass over at --from (default now) cannot be tracked: refused before the rotator is opened.
  if (!(t->from < t->t_end))
    refuse_unless_forced(
        a, fmt::format("the pass of --pass-at ({} .. {}) ended {} before --from ({}): {}",
                       shown(pass.aos.t, 0), shown(t->t_end, 0),
                       human_span(static_cast<double>(t->from - t->t_end) * 1e-6),
                       shown(t->from, 0), next_pass_hint(a, *t->prop, e, obs, t->from)));
}

// A start after the plan's: refused (unless --force) when the rotator cannot get onto the plan
// before it ends, else the "late" line of the summary (empty when on time).
std::string late_start(const TrackArgs& a, const Observer& obs, const TrackTarget& t,
                       const RotatorPlan& rp, const host::Rotator& rot) {
  const PlanResult& plan = rp.plan;
  const std::optional<Instant> join = join_instant(rp, t.from);
  if (!join && t.from < t.t_end) {
    refuse_unless_forced(
        a,
        fmt::format(
            "the pass ends {}, {} after --from ({}), before {} can reach it at {:g} deg/s{}: {}",
            shown(plan.track_end, 0),
            human_span(static_cast<double>(plan.track_end - t.from) * 1e-6), shown(t.from, 0),
            rot.describe(), a.rate_deg_s,
            a.time_scale != 1.0 ? fmt::format(" (time scale {:g})", a.time_scale) : std::string(),
            next_pass_hint(a, *t.prop, *t.e, obs, t.from)));
    return {};
  }
  if (!join || *join <= plan.start) return {};
  const AxisAngles at_join = rp.axes_at(*join);
  if (t.from >= plan.track_start) {
    double now_az = NAN, now_el = NAN;
    sky_az_el(*t.sky, t.from, &now_az, &now_el);
    return fmt::format(
        "late        the pass is in progress (AOS {}, {} before --from): tracking starts at the "
        "current point, az {:.2f} el {:.2f};"
        " on the track from ~{} (rotator az {:.2f} el {:.2f})",
        shown(t.pass.aos.t, 0), human_span(static_cast<double>(t.from - t.pass.aos.t) * 1e-6),
        now_az, now_el, shown(*join, 0), at_join.deg[0], at_join.deg[1]);
  }
  return fmt::format(
      "late        pre-positioning needs ~{:.0f} s but the plan starts {:.0f} s after --from: "
      "tracking starts at the current point;"
      " on the track from ~{} ({:.0f} s after the plan start)",
      plan.preposition_slew_s, static_cast<double>(plan.start - t.from) * 1e-6, shown(*join, 0),
      static_cast<double>(*join - plan.start) * 1e-6);
}

// The command latency: the median of 5 read-back round trips, s.
double measure_latency_s(host::Rotator& rot) {
  std::vector<double> rtt;
  for (int i = 0; i < 5; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    (void)rot.position();
    rtt.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(rtt.begin(), rtt.end());
  return rtt[rtt.size() / 2];
}

// What a run knows once the rotator is open and the pass planned.
struct TrackRun {
  const TrackArgs& a;
  const TrackTarget& t;
  host::Rotator& rot;
  host::RotatorLimits lim;
  host::RotatorPosition start_pos;
  const RotatorPlan& rp;
  Log& log;
  double latency_s;
  [[nodiscard]] double lead_wall() const {
    return a.lead_s ? *a.lead_s : latency_s + a.interval_s / 2.0;
  }
};

void print_start(const TrackRun& r, const std::string& late_line) {
  const TrackArgs& a = r.a;
  const ElementSet& e = *r.t.e;
  const Pass& pass = r.t.pass;
  const PlanResult& plan = r.rp.plan;
  const host::RotatorLimits& lim = r.lim;
  std::size_t keyholes = 0;
  for (std::size_t i = 0; i < plan.deviation_count; ++i)
    keyholes += plan.deviations[i].kind == DeviationKind::kKeyhole;
  std::printf("pass        %s (%u), AOS %s az %.2f, TCA %s el %.2f, LOS %s az %.2f\n", e.name,
              e.norad_id, shown(pass.aos.t, 3).c_str(), pass.aos.az_deg,
              shown(pass.tca.t, 3).c_str(), pass.tca.el_geometric_deg, shown(pass.los.t, 3).c_str(),
              pass.los.az_deg);
  std::printf(
      "rotator     %s, limits az %.1f..%.1f el %.1f..%.1f, at az %.2f el %.2f; %.2f deg/s, %.1f "
      "deg/s^2 per axis\n",
      r.rot.describe().c_str(), lim.min_az_deg, lim.max_az_deg, lim.min_el_deg, lim.max_el_deg,
      r.start_pos.az_deg, r.start_pos.el_deg, a.rate_deg_s, a.accel_deg_s2);
  if (r.rp.start_el_deg > std::max(a.min_el.value_or(0.0), lim.min_el_deg))
    std::printf(
        "start el    raised to %.2f deg: a lead-in from rest below it would leave the elevation "
        "limits\n",
        r.rp.start_el_deg);
  std::printf(
      "plan        track %s .. %s, pre-position az %.2f el %.2f, k*360 turns %d, %zu "
      "keyhole(s)%s\n",
      shown(plan.track_start, 3).c_str(), shown(plan.track_end, 3).c_str(), plan.preposition_deg[0],
      plan.preposition_deg[1], plan.turns, keyholes,
      plan.start_solution != plan.end_solution ? ", flips over the top" : "");
  std::printf(
      "timing      latency %.1f ms (median of 5 read-backs), lead %.3f s (%s), interval %.2f s, "
      "time scale %g from %s\n",
      r.latency_s * 1e3, r.lead_wall(), a.lead_s ? "--lead-s" : "latency + interval/2",
      a.interval_s, a.time_scale, shown(r.t.from, 3).c_str());
  if (!late_line.empty()) std::printf("%s\n", late_line.c_str());
  std::fflush(stdout);
  nlohmann::ordered_json j;
  j["event"] = "start";
  j["satellite"] = {{"name", e.name}, {"norad", e.norad_id}, {"epoch_utc", iso(e.epoch, 6)}};
  j["pass"] = {{"aos_utc", iso(pass.aos.t, 3)},
               {"tca_utc", iso(pass.tca.t, 3)},
               {"los_utc", iso(pass.los.t, 3)},
               {"max_el_deg", pass.tca.el_geometric_deg}};
  j["rotator"] = {{"spec", a.rotator},
                  {"describe", r.rot.describe()},
                  {"min_az_deg", lim.min_az_deg},
                  {"max_az_deg", lim.max_az_deg},
                  {"min_el_deg", lim.min_el_deg},
                  {"max_el_deg", lim.max_el_deg},
                  {"rate_deg_s", a.rate_deg_s}};
  j["plan"] = {{"start_utc", iso(plan.start, 3)},
               {"track_start_utc", iso(plan.track_start, 3)},
               {"track_end_utc", iso(plan.track_end, 3)},
               {"end_utc", iso(plan.start + plan.end_us, 3)},
               {"turns", plan.turns},
               {"keyholes", keyholes},
               {"preposition_az_deg", plan.preposition_deg[0]},
               {"preposition_el_deg", plan.preposition_deg[1]}};
  j["time_scale"] = a.time_scale;
  j["from_utc"] = iso(r.t.from, 3);
  j["interval_s"] = a.interval_s;
  j["latency_s"] = r.latency_s;
  j["lead_s"] = r.lead_wall();
  r.log.write(j);
}

// The run's clock (accelerated by --time-scale from --from) and its wall-clock ticks.
class RunClock {
 public:
  RunClock(Instant from, double time_scale)
      : from_(from), scale_(time_scale), wall0_(std::chrono::steady_clock::now()) {}
  [[nodiscard]] Instant now() const {
    const double s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0_).count();
    return from_ + static_cast<std::int64_t>(std::llround(s * scale_ * 1e6));
  }
  // Sleeps until the wall instant `until` (or an interrupt); false when interrupted.
  static bool sleep_until(std::chrono::steady_clock::time_point until) {
    while (!g_interrupted) {
      const auto now = std::chrono::steady_clock::now();
      if (now >= until) return true;
      std::this_thread::sleep_for(std::min<std::chrono::steady_clock::duration>(
          until - now, std::chrono::milliseconds(50)));
    }
    return false;
  }

 private:
  Instant from_;
  double scale_;
  std::chrono::steady_clock::time_point wall0_;
};

// The track's error statistics (read-back vs the satellite, track phase only).
struct TrackStats {
  std::size_t commands = 0;
  double max_err = 0, sum_err = 0;
  std::size_t n_err = 0;
};

// One command: read back, command the point `lead` ahead, log and show the sample.
void command_once(TrackRun& r, bool tty, Instant t, Instant t_cmd, const std::string& phase,
                  double cmd_az, double cmd_el, const host::RotatorPosition& rb, Instant t_read,
                  TrackStats* st) {
  const SkyTrack& sky = *r.t.sky;
  const auto c0 = std::chrono::steady_clock::now();
  r.rot.set_position(cmd_az, cmd_el);
  const double set_rtt =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - c0).count();
  ++st->commands;
  r.latency_s = 0.8 * r.latency_s + 0.2 * set_rtt;  // follows the rotator's answer time
  double target_az = NAN, target_el = NAN;          // the satellite at the instant commanded for
  sky_az_el(sky, t_cmd, &target_az, &target_el);
  double true_az = NAN, true_el = NAN, err = NAN;
  if (const auto dir = sky.enu(t_read)) {
    const Vec3 sat = *dir;
    az_el_of(sat, &true_az, &true_el);
    // With --mount the read-back is the rotator's axis readings: its beam is the mount model's.
    const Vec3 beam = r.a.mount.empty() ? direction(rb.az_deg, rb.el_deg)
                                        : r.rp.mount_model.forward(rb.az_deg, rb.el_deg);
    err = separation_deg(beam, sat);
    if (phase == "track") {
      st->max_err = std::max(st->max_err, err);
      st->sum_err += err;
      ++st->n_err;
    }
  }
  nlohmann::ordered_json j;
  j["event"] = "sample";
  j["phase"] = phase;
  j["t_utc"] = iso(t, 3);
  j["t_read_utc"] = iso(t_read, 3);
  j["cmd_for_utc"] = iso(t_cmd, 3);
  j["cmd_az_deg"] = cmd_az;
  j["cmd_el_deg"] = cmd_el;
  j["read_az_deg"] = rb.az_deg;
  j["read_el_deg"] = rb.el_deg;
  j["target_az_deg"] = target_az;
  j["target_el_deg"] = target_el;
  j["true_az_deg"] = true_az;
  j["true_el_deg"] = true_el;
  j["error_deg"] = err;
  j["latency_s"] = r.latency_s;
  j["lead_s"] = r.lead_wall();
  r.log.write(j);
  if (tty) {
    const double to_aos = static_cast<double>(r.rp.plan.track_start - t) * 1e-6;
    std::printf(
        "\r%-11s %s  cmd %7.2f %6.2f  read %7.2f %6.2f  sat %6.2f %6.2f  err %6.2f deg  %s %.0f s ",
        phase.c_str(), shown(t, 0).c_str() + 11, cmd_az, cmd_el, rb.az_deg, rb.el_deg, true_az,
        true_el, err, to_aos > 0 ? "AOS in" : "since AOS", std::fabs(to_aos));
    std::fflush(stdout);
  }
}

// The loop: every interval (wall clock) the point `lead` ahead, until the plan's end or SIGINT.
void track_loop(TrackRun& r, const RunClock& clock, bool tty, TrackStats* st) {
  const PlanResult& plan = r.rp.plan;
  const host::RotatorLimits& lim = r.lim;
  const Instant plan_end = r.rp.end();
  auto next_tick = std::chrono::steady_clock::now();
  const auto interval = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(r.a.interval_s));
  std::chrono::steady_clock::time_point last_hold_log{};
  while (true) {
    if (g_interrupted) break;
    const Instant t = clock.now();
    if (t > plan_end) break;
    const double lead_sim_s = r.lead_wall() * r.a.time_scale;
    const Instant t_cmd = t + static_cast<std::int64_t>(std::llround(lead_sim_s * 1e6));
    const bool before = t_cmd < plan.start;
    const AxisAngles ax = r.rp.axes_at(
        t_cmd);  // before the plan: its first point, the pre-position
    const std::string phase = before ? "preposition"
                                     : (t_cmd < plan.track_start
                                            ? "lead-in"
                                            : (t_cmd <= plan.track_end ? "track" : "lead-out"));
    const double cmd_az = std::clamp(round_to(ax.deg[0], 0.01), lim.min_az_deg, lim.max_az_deg);
    const double cmd_el = std::clamp(round_to(ax.deg[1], 0.01), lim.min_el_deg, lim.max_el_deg);
    // Read back first, then command: the read-back is where the previous command got the
    // rotator to (Hamlib's dummy also only advances its simulated motion when read).
    const host::RotatorPosition rb = r.rot.position();
    const Instant t_read = clock.now();
    // Holding at the pre-position (a long wait for AOS): re-command and log every 30 s only.
    const bool holding = phase == "preposition" && std::fabs(rb.az_deg - cmd_az) < 0.05 &&
                         std::fabs(rb.el_deg - cmd_el) < 0.05;
    if (holding && std::chrono::steady_clock::now() - last_hold_log < std::chrono::seconds(30)) {
      if (tty) {
        std::printf(
            "\rpreposition %s  at %7.2f %6.2f, AOS in %s                                        ",
            shown(t, 0).c_str() + 11, rb.az_deg, rb.el_deg,
            human_span(static_cast<double>(plan.track_start - t) * 1e-6).c_str());
        std::fflush(stdout);
      }
      next_tick += interval;
      if (!RunClock::sleep_until(next_tick)) break;
      continue;
    }
    if (holding) last_hold_log = std::chrono::steady_clock::now();
    command_once(r, tty, t, t_cmd, phase, cmd_az, cmd_el, rb, t_read, st);
    // Before the plan start nothing changes: wait (accelerated) for the lead-in, re-commanding
    // every interval (a rotator may drop a command).
    next_tick += interval;
    if (!RunClock::sleep_until(next_tick)) break;
    if (std::chrono::steady_clock::now() > next_tick + 4 * interval)
      next_tick = std::chrono::steady_clock::now();
  }
}

// SIGINT and SIGTERM stop the run (the rotator is stopped) for as long as this lives.
class InterruptGuard {
 public:
  InterruptGuard() {
    struct sigaction sa {};
    sa.sa_handler = on_sigint;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = 0;
    sigaction(SIGINT, &sa, &old_int_);
    sigaction(SIGTERM, &sa, &old_term_);
  }
  ~InterruptGuard() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;

 private:
  struct sigaction old_int_ {
  }, old_term_{};
};

// The run and its end: stopped (interrupted, or a rotator failure: logged and rethrown) or
// parked / left in place. Returns the exit code.
int run_and_finish(TrackRun& r) {
  const bool tty = ::isatty(STDOUT_FILENO) != 0;
  TrackStats st;
  int rc = 0;
  {
    const InterruptGuard guard;
    const RunClock clock(r.t.from, r.a.time_scale);
    try {
      track_loop(r, clock, tty, &st);
    } catch (const host::Error& failure) {
      // A rotator that fails mid-pass: try to stop it, record why, and report the error.
      if (tty) std::printf("\n");
      try {
        r.rot.stop();
      } catch (const host::Error&) {
        // the rotator is gone; the original error is what the user needs
      }
      nlohmann::ordered_json j;
      j["event"] = "error";
      j["t_utc"] = iso(clock.now(), 3);
      j["message"] = failure.what();
      r.log.write(j);
      throw;
    }
    if (tty) std::printf("\n");
    nlohmann::ordered_json j;
    if (g_interrupted) {
      r.rot.stop();
      j["event"] = "interrupted";
      j["t_utc"] = iso(clock.now(), 3);
      j["action"] = "stop";
      r.log.write(j);
      std::printf("interrupted: rotator stopped at the command of %s\n",
                  shown(clock.now(), 3).c_str());
      rc = 130;
    } else {
      j["event"] = r.a.no_park ? "end" : "park";
      j["t_utc"] = iso(clock.now(), 3);
      if (!r.a.no_park) r.rot.park();
      r.log.write(j);
    }
  }
  std::printf(
      "done        %zu commands; read-back vs satellite during the track: max %.3f deg, mean %.3f "
      "deg over %zu samples%s\n",
      st.commands, st.max_err, st.n_err > 0 ? st.sum_err / static_cast<double>(st.n_err) : 0.0,
      st.n_err, rc == 0 ? (r.a.no_park ? "; left in place" : "; parked") : "");
  return rc;
}

// --mount: the rotator keeps its own axes (from its limits) and takes the alignment and the
// pointing model of the configured mount (az-el types only: a rotator is one). Read before the
// rotator is opened, so that a bad mount is bad input whatever the rotator does.
std::optional<host::NamedMount> calibration(const TrackArgs& a) {
  if (a.mount.empty()) return std::nullopt;
  host::NamedMount m = host::resolve_mount(
      a.mount, a.observer.config.empty() ? std::nullopt
                                         : std::optional<std::filesystem::path>(a.observer.config));
  if (m.config.type != MountType::kAzEl && m.config.type != MountType::kAzElFlip)
    throw host::InputError(fmt::format(
        "--mount: {} is a {} mount; a Hamlib rotator is az-el (its model's terms would not "
        "apply)",
        m.name, to_string(m.config.type)));
  return m;
}

void calibrate_rotator(const host::NamedMount& m, MountConfig* rotator) {
  rotator->alignment = m.config.alignment;
  rotator->model = m.config.model;
  std::printf("mount       %s's alignment and pointing model (%s)\n", m.name.c_str(),
              m.config.model.empty()
                  ? "none"
                  : host::format_term_list(m.config.model, m.config.type).c_str());
}

int run_track(const TrackArgs& a) {
  const Observer obs(a.observer);
  TrackTarget t;
  find_target(a, obs, &t);
  const std::optional<host::NamedMount> cal = calibration(a);
  Log log(a.log);
  std::unique_ptr<host::Rotator> rot =
      host::open_rotator(a.rotator, std::chrono::milliseconds(a.timeout_ms), a.verbose);
  const host::RotatorLimits lim = rot->limits();
  if (lim.south_zero)
    throw host::InputError(
        fmt::format("{}: south_zero rotators are not supported (azimuth from north is planned)",
                    rot->describe()));
  const host::RotatorPosition start_pos = rot->position();
  // ---- Plan: the core planner, as lazo plan ----
  RotatorPlan rp;
  MountConfig mount = rotator_mount(lim, a.rate_deg_s, a.accel_deg_s2, a.time_scale);
  if (cal) calibrate_rotator(*cal, &mount);
  plan_rotator_pass(RotatorPass{&*t.sky, t.pass, t.t_end, a.min_el.value_or(0.0), lim, start_pos,
                                rot->describe()},
                    mount, &rp);
  const std::string late_line = late_start(a, obs, t, rp, *rot);
  TrackRun r{a, t, *rot, lim, start_pos, rp, log, measure_latency_s(*rot)};
  print_start(r, late_line);
  return run_and_finish(r);
}

}  // namespace

Command add_track(CLI::App& app) {
  auto a = std::make_shared<TrackArgs>();
  CLI::App* sub = app.add_subcommand(
      "track", "Track one pass in real time with a Hamlib rotator (docs/track.md)");
  sub->add_option(
      "--elements", a->elements,
      "Element file (TLE, OMM CSV/JSON/XML) or celestrak:GROUP (default: [defaults] elements)");
  need_option(sub, "--elements");
  sub->add_option("--sat", a->sat,
                  "NORAD id or name (default: [defaults] satellites when it lists one)")
      ->multi_option_policy(CLI::MultiOptionPolicy::Join);
  satellite_defaults(sub, SatCount::kOne, true);
  sub->add_option("--rotator", a->rotator,
                  "hamlib:MODEL[:DEVICE[:SPEED]], rotctld:HOST:PORT, lazo:DEVICE[:BAUD] or "
                  "lazo-tcp:HOST:PORT")
      ->required();
  sub->add_option("--pass-at", a->pass_at,
                  "The pass in progress at this instant (default: the next pass after --from)");
  sub->add_option("--from", a->from,
                  "Start the run's clock here (ISO-8601 with Z or an offset, now, +10m, ...; may "
                  "be in the past; default now)");
  sub->add_option("--to", a->to, "End the track here instead of at LOS");
  sub->add_option("--mount", a->mount,
                  "Drive the rotator through this configured mount's alignment and pointing "
                  "model ([mount.NAME.model]; a name from --config or a TOML file)");
  add_number(sub, "--time-scale", a->time_scale,
             "Run X times faster than real time (tests, demos; default 1)", Range{0, 1000, true});
  add_min_el_option(sub, a->min_el, "Pass threshold, deg (default 0)");
  add_filter_options(sub, a->filter, false);
  add_number(sub, "--interval-s", a->interval_s, "Seconds between commands (wall clock, default 1)",
             Range{0.05, 10});
  add_number(sub, "--rate-deg-s", a->rate_deg_s,
             "Rotator slew rate per axis, deg/s (default 6, the Hamlib dummy's)",
             Range{0, 360, true});
  add_number(sub, "--accel-deg-s2", a->accel_deg_s2,
             "Rotator acceleration per axis, deg/s^2 (default 30)", Range{0, 3600, true});
  add_number(sub, "--lead-s", a->lead_s,
             "Command this far ahead (default: measured latency + interval/2)", Range{0, 10});
  sub->add_option("--log", a->log,
                  "JSON-lines log: commanded, read-back and true az/el of every command");
  sub->add_flag("--no-park", a->no_park, "Leave the rotator at the end position");
  add_number(sub, "--timeout-ms", a->timeout_ms, "Per-exchange rotator timeout (default 3000)",
             Range{10, 60000});
  add_element_file_flags(sub, a->no_checksum, a->strict);
  sub->add_flag("--force", a->force,
                "Run even when the pass is over or ends before the rotator can reach it");
  sub->add_flag("--verbose", a->verbose, "hamlib: rotator backend's debug trace on stderr");
  add_observer_options(sub, a->observer, true);
  return {sub, [a] { return run_track(*a); }};
}

}  // namespace lazo::cli
