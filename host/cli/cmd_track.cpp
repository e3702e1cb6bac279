// lazo track --elements F --sat SEL --station S --rotator (hamlib:MODEL[:DEV[:SPEED]] | rotctld:HOST:PORT)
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
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "cli.hpp"
#include "pass_select.hpp"
#include "lazo/host/io/elements_io.hpp"
#include "lazo/host/io/errors.hpp"
#include "lazo/host/rotators/rotator.hpp"
#include "lazo/mount/mount.hpp"
#include "lazo/passes/passes.hpp"
#include "lazo/plan/planner.hpp"
#include "lazo/sgp4/sgp4.hpp"
#include "config_defaults.hpp"
#include "observer.hpp"
#include "sky_track.hpp"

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
  ObserverArgs observer;
};

Vec3 direction(double az_deg, double el_deg) {
  const double a = az_deg * kDegToRad, e = el_deg * kDegToRad;
  return {std::cos(e) * std::sin(a), std::cos(e) * std::cos(a), std::sin(e)};
}
double separation_deg(Vec3 a, Vec3 b) {
  const double na = std::sqrt(a.x * a.x + a.y * a.y + a.z * a.z), nb = std::sqrt(b.x * b.x + b.y * b.y + b.z * b.z);
  const double c = (a.x * b.x + a.y * b.y + a.z * b.z) / (na * nb);
  const Vec3 x{a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
  const double s = std::sqrt(x.x * x.x + x.y * x.y + x.z * x.z) / (na * nb);
  return std::atan2(s, c) * kRadToDeg;
}

// The pass to track: the one of --pass-at T (in progress at T, else the next to rise), else
// the next to rise after the start of the run -- chosen by the rule of `lazo plan` (pass_select).
Pass find_pass(const TrackArgs& a, const sgp4::Propagator& prop, const ElementSet& e, const Observer& obs) {
  PassSettings s;
  s.refraction = obs.refraction();
  s.compute_lighting = false;
  const bool at = !a.pass_at.empty();
  return select_pass(prop, e, obs, s, PassChoice{a.pass_at, !at, at ? std::string() : a.from, a.min_el.value_or(0.0), &a.filter});
}

// The rotator as a mount for the planner: an az-el gimbal with the rotator's soft limits, a
// fine virtual resolution (0.001 deg) and its slew limits expressed in the time of the run
// (a run at time scale X sees the rotator X times slower).
MountConfig rotator_mount(const host::RotatorLimits& l, const TrackArgs& a) {
  MountConfig m{};
  m.type = l.max_el_deg > 90.0 ? MountType::kAzElFlip : MountType::kAzEl;
  const double lim[2][2] = {{l.min_az_deg, l.max_az_deg}, {l.min_el_deg, std::min(l.max_el_deg, 180.0)}};
  for (int ax = 0; ax < 2; ++ax) {
    AxisConfig& c = m.axis[ax];
    c.full_steps_per_rev = 360000;
    c.microsteps = 1;
    c.gear_ratio = 1.0;
    c.direction = 1;
    c.min_deg = lim[ax][0];
    c.max_deg = lim[ax][1];
    c.max_rate_deg_s = a.rate_deg_s / a.time_scale;
    c.max_accel_deg_s2 = a.accel_deg_s2 / (a.time_scale * a.time_scale);
    c.backlash_deg = 0;
    c.home_deg = std::clamp(0.0, c.min_deg, c.max_deg);
  }
  return m;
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
std::string next_pass_hint(const TrackArgs& a, const sgp4::Propagator& prop, const ElementSet& e, const Observer& obs, Instant from) {
  const double age_days = static_cast<double>(from - e.epoch) * 1e-6 / 86400.0;
  try {
    PassSettings s;
    s.refraction = obs.refraction();
    s.compute_lighting = false;
    const Pass next = select_pass(prop, e, obs, s, PassChoice{std::string(), true, iso(from, 3), a.min_el.value_or(0.0), &a.filter});
    return fmt::format("the next pass rises {} (drop --pass-at to track it, or --pass-at {}){}", shown(next.aos.t, 0), shown(next.tca.t, 0),
                       age_days > 14 ? fmt::format(", but the elements are {:.0f} days old at --from: fetch new ones", age_days) : "");
  } catch (const host::Error&) {
    // No next pass to name: none found, or the elements are too old to search with (the age
    // check of select_pass); say which.
    if (age_days > 14) return fmt::format("the elements are {:.0f} days old at --from: fetch new ones to track a later pass", age_days);
    return "drop --pass-at to track the next pass after --from";
  }
}

int run_track(const TrackArgs& a) {
  if (a.min_el && (!std::isfinite(*a.min_el) || *a.min_el < -89.0 || *a.min_el > 89.9))
    throw host::InputError(fmt::format("--min-el: {} is outside -89..89.9 deg", *a.min_el));
  if (!(a.time_scale > 0) || a.time_scale > 1000) throw host::InputError(fmt::format("--time-scale: {} is outside (0, 1000]", a.time_scale));
  if (!(a.interval_s >= 0.05) || a.interval_s > 10) throw host::InputError(fmt::format("--interval-s: {} is outside 0.05..10", a.interval_s));
  if (!(a.rate_deg_s > 0) || a.rate_deg_s > 360) throw host::InputError(fmt::format("--rate-deg-s: {} is outside (0, 360]", a.rate_deg_s));
  if (!(a.accel_deg_s2 > 0) || a.accel_deg_s2 > 3600) throw host::InputError(fmt::format("--accel-deg-s2: {} is outside (0, 3600]", a.accel_deg_s2));
  if (a.lead_s && (!std::isfinite(*a.lead_s) || *a.lead_s < 0 || *a.lead_s > 10)) throw host::InputError(fmt::format("--lead-s: {} is outside 0..10", *a.lead_s));
  if (a.timeout_ms < 10 || a.timeout_ms > 60000) throw host::InputError(fmt::format("--timeout-ms: {} is outside 10..60000", a.timeout_ms));

  const Observer obs(a.observer);
  std::vector<host::SkippedSet> skipped;  // a bad set of another object is skipped (--strict: refused)
  const std::vector<ElementSet> sets = read_element_file(a.elements, a.no_checksum, a.strict, &skipped);
  const ElementSet& e = select_satellite(sets, skipped, a.sat);
  auto prop = sgp4::Propagator::create(e);
  if (!prop) throw host::InputError(fmt::format("{} ({}): cannot initialise SGP4: {}", e.name, e.norad_id, sgp4::to_string(prop.error().code)));
  const Instant from = parse_time_arg("--from", a.from.empty() ? "now" : a.from);
  const Pass pass = find_pass(a, *prop, e, obs);
  const SkyTrack sky{&*prop, obs.frame_at(pass.tca.t), obs.dut1_at(pass.tca.t), obs.refraction()};
  Instant t_end = pass.los.t;
  if (!a.to.empty()) {
    const Instant to = parse_time_arg("--to", a.to);
    if (!(pass.aos.t + 2 * kMicrosPerSecond < to)) throw host::InputError(fmt::format("--to: {} is not after the pass's AOS {}", shown(to, 3), shown(pass.aos.t, 3)));
    t_end = std::min(t_end, to);
  }
  // A pass over at --from (default now) cannot be tracked: refused before the rotator is opened.
  if (!(from < t_end)) {
    const std::string why = fmt::format("the pass of --pass-at ({} .. {}) ended {} before --from ({}): {}", shown(pass.aos.t, 0), shown(t_end, 0),
                                        human_span(static_cast<double>(from - t_end) * 1e-6), shown(from, 0),
                                        next_pass_hint(a, *prop, e, obs, from));
    if (!a.force) throw host::InputError(why + "; --force runs it anyway");
    std::fprintf(stderr, "lazo: warning (--force): %s\n", why.c_str());
  }

  Log log(a.log);
  std::unique_ptr<host::Rotator> rot = host::open_rotator(a.rotator, std::chrono::milliseconds(a.timeout_ms), a.verbose);
  const host::RotatorLimits lim = rot->limits();
  if (lim.south_zero) throw host::InputError(fmt::format("{}: south_zero rotators are not supported (azimuth from north is planned)", rot->describe()));
  const host::RotatorPosition start_pos = rot->position();

  // ---- Plan: the core planner, as lazo plan ----
  PlanRequest rq{};
  rq.mount = rotator_mount(lim, a);
  rq.station_lat_deg = sky.frame.geodetic.lat_deg;
  auto fn = [&sky](Instant t, Vec3* out) { return sky.enu(t, out); };
  rq.track = track_function(fn);
  // The track starts where the pass rises through start_el: at AOS, or -- as lazo plan does --
  // raised 0.25 deg at a time (up to 5 deg) while the lead-in from rest would leave the
  // rotator's elevation limits.
  const double threshold = a.min_el.value_or(0.0);
  double start_el = std::max(threshold, lim.min_el_deg);
  const auto span_for = [&](double el) {
    Instant t0 = pass.aos.t, t1 = t_end;
    if (el > threshold) {
      t0 = crossing(sky, pass.aos.t, pass.tca.t, el);
      if (t_end >= pass.los.t) t1 = crossing(sky, pass.tca.t, pass.los.t, el);
    }
    if (!(t0 + 2 * kMicrosPerSecond < t1)) throw host::InputError(fmt::format("the pass is above {} deg for less than 2 s", el));
    rq.track_start = t0;
    rq.track_end = t1;
  };
  span_for(start_el);
  rq.has_current_position = true;
  rq.current_axis_deg[0] = std::clamp(start_pos.az_deg, lim.min_az_deg, lim.max_az_deg);
  rq.current_axis_deg[1] = std::clamp(start_pos.el_deg, lim.min_el_deg, lim.max_el_deg);
  rq.safety.station = &sky.frame;
  rq.safety.dut1_s = sky.dut1_s;
  rq.safety.sun_exclusion_deg = 0;  // a radio rotator: no emission windows to guard
  rq.settings.compensate_backlash = false;
  PlanStorage storage;
  const Result<PlanResult, PlanError> res = plan_pass_growing(rq, 4096, 40, &storage, [&](const PlanError& err) {
    if (err.code != PlanErrorCode::kPositionLimit || err.axis != 1 || !(start_el < threshold + 5.0) ||
        !(start_el + 0.25 < pass.tca.el_geometric_deg))
      return false;
    span_for(start_el += 0.25);
    return true;
  });
  const std::vector<Keyframe>& kf = storage.kf;
  if (!res.has_value()) {
    char text[400];
    describe(res.error(), text, sizeof text);
    throw host::InputError(fmt::format("cannot plan this pass for {} (az {}..{}, el {}..{}): {}", rot->describe(), lim.min_az_deg,
                                       lim.max_az_deg, lim.min_el_deg, lim.max_el_deg, text));
  }
  const PlanResult& plan = *res;
  const MountModel mm = *MountModel::create(rq.mount, rq.station_lat_deg);
  const auto axes_at = [&](Instant t) {
    const std::int64_t tp = std::clamp<std::int64_t>(t - plan.start, 0, plan.end_us);
    return keyframe_axis_deg(mm, kf.data(), plan.keyframe_count, tp);
  };

  std::string late_line;
  // A pass in progress at --from (or one whose start the rotator cannot reach in time): the
  // rotator is commanded to the satellite's current point and chases it at its slew limits;
  // `join` is when it gets onto the plan (the first instant the plan's point is within a
  // slew from where the rotator stands at --from). One that ends first is refused.
  const auto slew_s = [&](const AxisAngles& to) {
    double worst = 0;
    for (int ax = 0; ax < 2; ++ax) {
      const double d = std::fabs(to.deg[ax] - rq.current_axis_deg[ax]);
      const double v = rq.mount.axis[ax].max_rate_deg_s, acc = rq.mount.axis[ax].max_accel_deg_s2;
      worst = std::max(worst, d <= v * v / acc ? 2.0 * std::sqrt(d / acc) : d / v + v / acc);
    }
    return worst;
  };
  std::optional<Instant> join;
  for (Instant t = std::max(from, plan.start); t <= plan.track_end; t = t + kMicrosPerSecond) {
    if (from + static_cast<std::int64_t>(std::llround(slew_s(axes_at(t)) * 1e6)) <= t) {
      join = t;
      break;
    }
  }
  if (!join && from < t_end) {
    const std::string why = fmt::format("the pass ends {}, {} after --from ({}), before {} can reach it at {:g} deg/s{}: {}",
                                        shown(plan.track_end, 0), human_span(static_cast<double>(plan.track_end - from) * 1e-6), shown(from, 0),
                                        rot->describe(), a.rate_deg_s,
                                        a.time_scale != 1.0 ? fmt::format(" (time scale {:g})", a.time_scale) : std::string(),
                                        next_pass_hint(a, *prop, e, obs, from));
    if (!a.force) throw host::InputError(why + "; --force runs it anyway");
    std::fprintf(stderr, "lazo: warning (--force): %s\n", why.c_str());
  } else if (join && *join > plan.start) {
    const AxisAngles at_join = axes_at(*join);
    if (from >= plan.track_start) {
      Vec3 now_enu{};
      double now_az = NAN, now_el = NAN;
      if (sky.enu(from, &now_enu)) {
        now_az = std::atan2(now_enu.x, now_enu.y) * kRadToDeg;
        if (now_az < 0) now_az += 360.0;
        now_el = std::atan2(now_enu.z, std::hypot(now_enu.x, now_enu.y)) * kRadToDeg;
      }
      late_line = fmt::format("late        the pass is in progress (AOS {}, {} before --from): tracking starts at the current point, az {:.2f} el {:.2f};"
                              " on the track from ~{} (rotator az {:.2f} el {:.2f})",
                              shown(pass.aos.t, 0), human_span(static_cast<double>(from - pass.aos.t) * 1e-6), now_az, now_el,
                              shown(*join, 0), at_join.deg[0], at_join.deg[1]);
    } else {
      late_line = fmt::format("late        pre-positioning needs ~{:.0f} s but the plan starts {:.0f} s after --from: tracking starts at the current point;"
                              " on the track from ~{} ({:.0f} s after the plan start)",
                              plan.preposition_slew_s, static_cast<double>(plan.start - from) * 1e-6, shown(*join, 0),
                              static_cast<double>(*join - plan.start) * 1e-6);
    }
  }

  // ---- Command latency: round trips of read-backs ----
  std::vector<double> rtt;
  for (int i = 0; i < 5; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    (void)rot->position();
    rtt.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(rtt.begin(), rtt.end());
  double latency_s = rtt[rtt.size() / 2];
  const auto lead_wall = [&] { return a.lead_s ? *a.lead_s : latency_s + a.interval_s / 2.0; };

  std::size_t keyholes = 0;
  for (std::size_t i = 0; i < plan.deviation_count; ++i) keyholes += plan.deviations[i].kind == DeviationKind::kKeyhole;
  std::printf("pass        %s (%u), AOS %s az %.2f, TCA %s el %.2f, LOS %s az %.2f\n", e.name, e.norad_id, shown(pass.aos.t, 3).c_str(),
              pass.aos.az_deg, shown(pass.tca.t, 3).c_str(), pass.tca.el_geometric_deg, shown(pass.los.t, 3).c_str(), pass.los.az_deg);
  std::printf("rotator     %s, limits az %.1f..%.1f el %.1f..%.1f, at az %.2f el %.2f; %.2f deg/s, %.1f deg/s^2 per axis\n",
              rot->describe().c_str(), lim.min_az_deg, lim.max_az_deg, lim.min_el_deg, lim.max_el_deg, start_pos.az_deg,
              start_pos.el_deg, a.rate_deg_s, a.accel_deg_s2);
  if (start_el > std::max(threshold, lim.min_el_deg))
    std::printf("start el    raised to %.2f deg: a lead-in from rest below it would leave the elevation limits\n", start_el);
  std::printf("plan        track %s .. %s, pre-position az %.2f el %.2f, k*360 turns %d, %zu keyhole(s)%s\n", shown(plan.track_start, 3).c_str(),
              shown(plan.track_end, 3).c_str(), plan.preposition_deg[0], plan.preposition_deg[1], plan.turns, keyholes,
              plan.start_solution != plan.end_solution ? ", flips over the top" : "");
  std::printf("timing      latency %.1f ms (median of 5 read-backs), lead %.3f s (%s), interval %.2f s, time scale %g from %s\n",
              latency_s * 1e3, lead_wall(), a.lead_s ? "--lead-s" : "latency + interval/2", a.interval_s, a.time_scale, shown(from, 3).c_str());
  if (!late_line.empty()) std::printf("%s\n", late_line.c_str());
  std::fflush(stdout);
  {
    nlohmann::ordered_json j;
    j["event"] = "start";
    j["satellite"] = {{"name", e.name}, {"norad", e.norad_id}, {"epoch_utc", iso(e.epoch, 6)}};
    j["pass"] = {{"aos_utc", iso(pass.aos.t, 3)}, {"tca_utc", iso(pass.tca.t, 3)}, {"los_utc", iso(pass.los.t, 3)}, {"max_el_deg", pass.tca.el_geometric_deg}};
    j["rotator"] = {{"spec", a.rotator}, {"describe", rot->describe()}, {"min_az_deg", lim.min_az_deg}, {"max_az_deg", lim.max_az_deg},
                    {"min_el_deg", lim.min_el_deg}, {"max_el_deg", lim.max_el_deg}, {"rate_deg_s", a.rate_deg_s}};
    j["plan"] = {{"start_utc", iso(plan.start, 3)}, {"track_start_utc", iso(plan.track_start, 3)}, {"track_end_utc", iso(plan.track_end, 3)},
                 {"end_utc", iso(plan.start + plan.end_us, 3)}, {"turns", plan.turns}, {"keyholes", keyholes},
                 {"preposition_az_deg", plan.preposition_deg[0]}, {"preposition_el_deg", plan.preposition_deg[1]}};
    j["time_scale"] = a.time_scale;
    j["from_utc"] = iso(from, 3);
    j["interval_s"] = a.interval_s;
    j["latency_s"] = latency_s;
    j["lead_s"] = lead_wall();
    log.write(j);
  }

  // ---- Run: the clock of the run, SIGINT, the live line ----
  struct sigaction sa{};
  sa.sa_handler = on_sigint;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;
  struct sigaction old_int{}, old_term{};
  sigaction(SIGINT, &sa, &old_int);
  sigaction(SIGTERM, &sa, &old_term);
  const bool tty = ::isatty(STDOUT_FILENO) != 0;
  const auto wall0 = std::chrono::steady_clock::now();
  const auto sim_now = [&] {
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    return from + static_cast<std::int64_t>(std::llround(s * a.time_scale * 1e6));
  };
  // Sleeps until the wall instant `until` (or an interrupt); false when interrupted.
  const auto sleep_until = [&](std::chrono::steady_clock::time_point until) {
    while (!g_interrupted) {
      const auto now = std::chrono::steady_clock::now();
      if (now >= until) return true;
      std::this_thread::sleep_for(std::min<std::chrono::steady_clock::duration>(until - now, std::chrono::milliseconds(50)));
    }
    return false;
  };

  const Instant plan_end = plan.start + plan.end_us;
  std::size_t commands = 0;
  double max_err = 0, sum_err = 0;
  std::size_t n_err = 0;
  int rc = 0;
  auto next_tick = std::chrono::steady_clock::now();
  const auto interval = std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(a.interval_s));
  std::chrono::steady_clock::time_point last_hold_log{};
  try {
    while (true) {
      if (g_interrupted) break;
      const Instant t = sim_now();
      if (t > plan_end) break;
      const double lead_sim_s = lead_wall() * a.time_scale;
      const Instant t_cmd = t + static_cast<std::int64_t>(std::llround(lead_sim_s * 1e6));
      const bool before = t_cmd < plan.start;
      const AxisAngles ax = axes_at(t_cmd);  // before the plan: its first point, the pre-position
      const std::string phase = before ? "preposition" : (t_cmd < plan.track_start ? "lead-in" : (t_cmd <= plan.track_end ? "track" : "lead-out"));
      const double cmd_az = std::clamp(round_to(ax.deg[0], 0.01), lim.min_az_deg, lim.max_az_deg);
      const double cmd_el = std::clamp(round_to(ax.deg[1], 0.01), lim.min_el_deg, lim.max_el_deg);
      // Read back first, then command: the read-back is where the previous command got the
      // rotator to (Hamlib's dummy also only advances its simulated motion when read).
      const host::RotatorPosition rb = rot->position();
      const Instant t_read = sim_now();
      // Holding at the pre-position (a long wait for AOS): re-command and log every 30 s only.
      const bool holding = phase == "preposition" && std::fabs(rb.az_deg - cmd_az) < 0.05 && std::fabs(rb.el_deg - cmd_el) < 0.05;
      if (holding && std::chrono::steady_clock::now() - last_hold_log < std::chrono::seconds(30)) {
        if (tty) {
          std::printf("\rpreposition %s  at %7.2f %6.2f, AOS in %s                                        ", shown(t, 0).c_str() + 11,
                      rb.az_deg, rb.el_deg, human_span(static_cast<double>(plan.track_start - t) * 1e-6).c_str());
          std::fflush(stdout);
        }
        next_tick += interval;
        if (!sleep_until(next_tick)) break;
        continue;
      }
      if (holding) last_hold_log = std::chrono::steady_clock::now();
      const auto c0 = std::chrono::steady_clock::now();
      rot->set_position(cmd_az, cmd_el);
      const double set_rtt = std::chrono::duration<double>(std::chrono::steady_clock::now() - c0).count();
      ++commands;
      latency_s = 0.8 * latency_s + 0.2 * set_rtt;  // follows the rotator's answer time
      Vec3 tgt{};
      double target_az = NAN, target_el = NAN;  // the satellite at the instant commanded for
      if (sky.enu(t_cmd, &tgt)) {
        target_az = std::atan2(tgt.x, tgt.y) * kRadToDeg;
        if (target_az < 0) target_az += 360.0;
        target_el = std::atan2(tgt.z, std::hypot(tgt.x, tgt.y)) * kRadToDeg;
      }
      Vec3 sat{};
      double true_az = NAN, true_el = NAN, err = NAN;
      if (sky.enu(t_read, &sat)) {
        true_az = std::atan2(sat.x, sat.y) * kRadToDeg;
        if (true_az < 0) true_az += 360.0;
        true_el = std::atan2(sat.z, std::hypot(sat.x, sat.y)) * kRadToDeg;
        err = separation_deg(direction(rb.az_deg, rb.el_deg), sat);
        if (phase == "track") {
          max_err = std::max(max_err, err);
          sum_err += err;
          ++n_err;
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
      j["latency_s"] = latency_s;
      j["lead_s"] = lead_wall();
      log.write(j);
      if (tty) {
        const double to_aos = static_cast<double>(plan.track_start - t) * 1e-6;
        std::printf("\r%-11s %s  cmd %7.2f %6.2f  read %7.2f %6.2f  sat %6.2f %6.2f  err %6.2f deg  %s %.0f s ", phase.c_str(),
                    shown(t, 0).c_str() + 11, cmd_az, cmd_el, rb.az_deg, rb.el_deg, true_az, true_el, err, to_aos > 0 ? "AOS in" : "since AOS",
                    std::fabs(to_aos));
        std::fflush(stdout);
      }
      // Before the plan start nothing changes: wait (accelerated) for the lead-in, re-commanding
      // every interval (a rotator may drop a command).
      next_tick += interval;
      if (!sleep_until(next_tick)) break;
      if (std::chrono::steady_clock::now() > next_tick + 4 * interval) next_tick = std::chrono::steady_clock::now();
    }
  } catch (const host::Error& failure) {
    // A rotator that fails mid-pass: try to stop it, record why, and report the error.
    if (tty) std::printf("\n");
    try {
      rot->stop();
    } catch (const host::Error&) {
      // the rotator is gone; the original error is what the user needs
    }
    nlohmann::ordered_json j;
    j["event"] = "error";
    j["t_utc"] = iso(sim_now(), 3);
    j["message"] = failure.what();
    log.write(j);
    sigaction(SIGINT, &old_int, nullptr);
    sigaction(SIGTERM, &old_term, nullptr);
    throw;
  }
  if (tty) std::printf("\n");

  if (g_interrupted) {
    rot->stop();
    nlohmann::ordered_json j;
    j["event"] = "interrupted";
    j["t_utc"] = iso(sim_now(), 3);
    j["action"] = "stop";
    log.write(j);
    std::printf("interrupted: rotator stopped at the command of %s\n", shown(sim_now(), 3).c_str());
    rc = 130;
  } else {
    nlohmann::ordered_json j;
    j["event"] = a.no_park ? "end" : "park";
    j["t_utc"] = iso(sim_now(), 3);
    if (!a.no_park) rot->park();
    log.write(j);
  }
  sigaction(SIGINT, &old_int, nullptr);
  sigaction(SIGTERM, &old_term, nullptr);
  std::printf("done        %zu commands; read-back vs satellite during the track: max %.3f deg, mean %.3f deg over %zu samples%s\n",
              commands, max_err, n_err > 0 ? sum_err / static_cast<double>(n_err) : 0.0, n_err,
              rc == 0 ? (a.no_park ? "; left in place" : "; parked") : "");
  return rc;
}

}  // namespace

Command add_track(CLI::App& app) {
  auto a = std::make_shared<TrackArgs>();
  CLI::App* sub = app.add_subcommand("track", "Track one pass in real time with a Hamlib rotator (docs/track.md)");
  sub->add_option("--elements", a->elements, "Element file (TLE, OMM CSV/JSON/XML) or celestrak:GROUP (default: [defaults] elements)");
  need_option(sub, "--elements");
  sub->add_option("--sat", a->sat, "NORAD id or name (default: [defaults] satellites when it lists one)")
      ->multi_option_policy(CLI::MultiOptionPolicy::Join);
  satellite_defaults(sub, SatCount::kOne, true);
  sub->add_option("--rotator", a->rotator, "hamlib:MODEL[:DEVICE[:SPEED]] or rotctld:HOST:PORT")->required();
  sub->add_option("--pass-at", a->pass_at, "The pass in progress at this instant (default: the next pass after --from)");
  sub->add_option("--from", a->from, "Start the run's clock here (ISO-8601 with Z or an offset, now, +10m, ...; may be in the past; default now)");
  sub->add_option("--to", a->to, "End the track here instead of at LOS");
  sub->add_option("--time-scale", a->time_scale, "Run X times faster than real time (tests, demos; default 1)");
  sub->add_option("--min-el", a->min_el, "Pass threshold, deg (default 0)");
  add_filter_options(sub, a->filter, false);
  sub->add_option("--interval-s", a->interval_s, "Seconds between commands (wall clock, default 1)");
  sub->add_option("--rate-deg-s", a->rate_deg_s, "Rotator slew rate per axis, deg/s (default 6, the Hamlib dummy's)");
  sub->add_option("--accel-deg-s2", a->accel_deg_s2, "Rotator acceleration per axis, deg/s^2 (default 30)");
  sub->add_option("--lead-s", a->lead_s, "Command this far ahead (default: measured latency + interval/2)");
  sub->add_option("--log", a->log, "JSON-lines log: commanded, read-back and true az/el of every command");
  sub->add_flag("--no-park", a->no_park, "Leave the rotator at the end position");
  sub->add_option("--timeout-ms", a->timeout_ms, "Per-exchange rotator timeout (default 3000)");
  sub->add_flag("--no-checksum", a->no_checksum, "Accept TLE lines with wrong checksums");
  sub->add_flag("--strict", a->strict, "Refuse the whole element file when one set in it is malformed (default: skip it with a warning)");
  sub->add_flag("--force", a->force, "Run even when the pass is over or ends before the rotator can reach it");
  sub->add_flag("--verbose", a->verbose, "hamlib: rotator backend's debug trace on stderr");
  add_observer_options(sub, a->observer, true);
  return {sub, [a] { return run_track(*a); }};
}

}  // namespace lazo::cli
