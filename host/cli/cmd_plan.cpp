// lazo plan --elements F --sat SEL --station S (--pass-at T | --next [--from T] [--min-el D])
//           --mount NAME|FILE [--format lazo|labosat-v1] [--dt-ms N | --max-interp-error-deg E]
//           [--res-az-deg R --res-el-deg R] [--start-el-deg D] [--max-emission-error-deg D]
//           -o FILE [--csv FILE] [--plot FILE]
// lazo plan-info FILE [--format table|json]
// docs/cli-plan.md describes both, and the labosat-v1 file layout defined here.
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "atomic_outputs.hpp"
#include "cli.hpp"
#include "lazo/base/crc32.hpp"
#include "lazo/executor/energy.hpp"
#include "lazo/host/app/observer.hpp"
#include "lazo/host/app/pass_select.hpp"
#include "lazo/host/app/plot_figures.hpp"
#include "lazo/host/app/satellite.hpp"
#include "lazo/host/app/sky_track.hpp"
#include "lazo/host/io/board_link.hpp"
#include "lazo/host/io/elements_io.hpp"
#include "lazo/host/io/errors.hpp"
#include "lazo/host/io/labosat_file.hpp"
#include "lazo/host/io/mount_config.hpp"
#include "lazo/host/io/pointing_model_io.hpp"
#include "lazo/host/io/read_file.hpp"
#include "lazo/host/plot/plot.hpp"
#include "lazo/mount/mount.hpp"
#include "lazo/passes/passes.hpp"
#include "lazo/plan/planner.hpp"
#include "lazo/sgp4/sgp4.hpp"
#include "lazo/wire/labosat.hpp"
#include "lazo/wire/plan_format.hpp"
#include "options.hpp"

namespace lazo::cli {
namespace {

// ---- labosat-v1 file (docs/cli-plan.md): lazo/host/io/labosat_file.hpp ------------------------
using host::decode_labosat_file;
using host::encode_labosat_file;
using host::kLabosatFileHeaderBytes;
using host::kLabosatFileMagic;
using host::kLabosatFileTrailerBytes;
using host::LabosatFile;

// Steps per axis of a labosat-v1 word list: the most in one word and the sum.
struct WordSteps {
  std::uint32_t max[2] = {0, 0};
  std::uint64_t total[2] = {0, 0};
};
WordSteps word_steps(const std::vector<std::uint32_t>& words) {
  WordSteps s;
  for (std::uint32_t w : words) {
    const LabosatWord u = labosat_unpack(w);
    s.max[0] = std::max<std::uint32_t>(s.max[0], u.az_steps);
    s.max[1] = std::max<std::uint32_t>(s.max[1], u.el_steps);
    s.total[0] += u.az_steps;
    s.total[1] += u.el_steps;
  }
  return s;
}

// ---- The pass and its track -------------------------------------------------------------------

struct PlanArgs {
  FilterArgs filter;  // --dark, --sunlit, --eclipsed, --visible, --twilight (pass_select.hpp)
  std::string elements;
  std::string sat;
  PassChoice choice;  // --pass-at | --next [--from]
  std::optional<double> min_el;
  std::string mount;
  std::string format = "lazo";
  std::optional<std::int64_t> dt_ms;
  std::optional<double> max_err_deg;
  std::optional<double> res_az, res_el;
  std::optional<double> start_el;
  std::optional<double> max_emission_err_deg;
  std::string out;
  std::string csv;
  std::string plot;
  bool no_checksum = false;
  bool strict = false;
  ObserverArgs observer;
};

// ---- Output helpers --------------------------------------------------------------------------

std::string fmt_s(std::int64_t us) { return fmt::format("{:.3f}", static_cast<double>(us) * 1e-6); }

struct Summary {
  std::vector<std::string> lines;
  template <class... T>
  void add(fmt::format_string<T...> f, T&&... args) {
    lines.push_back(fmt::format(f, std::forward<T>(args)...));
  }
  void print() const {
    for (const auto& l : lines) std::printf("%s\n", l.c_str());
  }
};

void check_native_only(const PlanArgs& a) {
  if (a.res_az || a.res_el)
    throw host::InputError(
        "--res-az-deg/--res-el-deg apply to --format labosat-v1 (the lazo format uses the mount's "
        "microsteps)");
}

// Default of --max-emission-error-deg: this many microsteps of the coarser axis. Outside its
// deviations the plan follows the track to well under one microstep (bound 1/4 microstep plus
// the rounding of the stored positions), so 4 microsteps never blocks emission on a followed
// track, and a corner cut (or a lead-in, or an uncompensated backlash lag) blocks it as soon as
// the beam leaves the track by more than the mount can resolve. docs/cli-plan.md, docs/mounts.md.
constexpr double kDefaultEmissionErrorUsteps = 4.0;

double max_emission_error_deg(const PlanArgs& a, const MountConfig& m) {
  if (a.max_emission_err_deg) return *a.max_emission_err_deg;
  return kDefaultEmissionErrorUsteps *
         std::max(m.axis[0].deg_per_microstep(), m.axis[1].deg_per_microstep());
}

// ---- lazo native ------------------------------------------------------------------------------

// The plan's bytes (lazo native format).
std::vector<std::uint8_t> encode_native(const PlanView& view) {
  const auto size = encoded_plan_size(view);
  std::vector<std::uint8_t> bytes;
  if (size) {
    bytes.resize(*size);
    const auto n = encode_plan(view, bytes.data(), bytes.size());
    if (!n) {
      char text[300];
      describe(n.error(), text, sizeof text);
      throw host::RuntimeError(fmt::format("cannot encode the plan: {}", text));
    }
    bytes.resize(*n);
  } else {
    char text[300];
    describe(size.error(), text, sizeof text);
    throw host::RuntimeError(fmt::format("cannot encode the plan: {}", text));
  }
  return bytes;
}

// The summary lines of a native plan.
void summarize_native(const PlanArgs& a, const PlanResult& r,
                      const std::vector<EmissionWindow>& win, const host::NamedMount& mount,
                      double emission_limit_deg, std::size_t bytes, Summary& sum) {
  sum.add("plan        lazo v{}, {} keyframes ({}), {} bytes -> {}",
          pointing_model_on_wire(mount.config.model) ? kPlanFormatVersionModel : kPlanFormatVersion,
          r.keyframe_count,
          r.sampling.mode == SamplingMode::kFixed
              ? fmt::format("fixed {} ms", *a.dt_ms)
              : fmt::format("adaptive, bound {:.3f} usteps", r.sampling.bound_usteps),
          bytes, a.out);
  sum.add("timeline    start {} (lead-in {} s), track {} .. {}, end +{} s", shown(r.start, 3),
          fmt_s(r.track_start_us), shown(r.track_start, 3), shown(r.track_end, 3), fmt_s(r.end_us));
  sum.add(
      "spacing     min {:.3f} s, median {:.3f} s, max {:.3f} s; stored vs planned max "
      "{:.3f}/{:.3f} usteps; tracking error "
      "{:.5f} deg",
      r.sampling.spacing_min_s, r.sampling.spacing_median_s, r.sampling.spacing_max_s,
      r.sampling.max_error_usteps[0], r.sampling.max_error_usteps[1],
      r.sampling.max_tracking_error_deg);
  sum.add(
      "preposition {:.3f} / {:.3f} deg ({} / {} usteps), move {:.3f} / {:.3f} deg, ~{:.1f} s; "
      "k*360 turns {}",
      r.preposition_deg[0], r.preposition_deg[1], r.preposition_usteps[0], r.preposition_usteps[1],
      r.preposition_move_deg[0], r.preposition_move_deg[1], r.preposition_slew_s, r.turns);
  for (int ax = 0; ax < 2; ++ax) {
    const AxisUsage& u = r.axis[ax];
    sum.add(
        "axis {} {:<3}  rate {:.3f} of {:.3f} deg/s, accel {:.3f} of {:.3f} deg/s^2, range "
        "{:.3f}..{:.3f} of {:.1f}..{:.1f} deg",
        ax, host::axis_table_name(mount.config.type, ax), u.max_rate_deg_s, u.rate_limit_deg_s,
        u.max_accel_deg_s2, u.accel_limit_deg_s2, u.min_deg, u.max_deg, u.min_limit_deg,
        u.max_limit_deg);
  }
  std::size_t keyholes = 0;
  for (std::size_t i = 0; i < r.deviation_count; ++i)
    keyholes += r.deviations[i].kind == DeviationKind::kKeyhole;
  sum.add("keyholes    {}{}", keyholes,
          keyholes == 0 ? " (the direct track is within the limits)" : "");
  for (std::size_t i = 0; i < r.deviation_count; ++i) {
    const Deviation& d = r.deviations[i];
    sum.add(
        "  {} axis {}{}: {} .. {} ({} s), max error {:.4f} deg, direct track needs {:.2f} deg/s, "
        "{:.2f} deg/s^2",
        to_string(d.kind), d.axis, d.switches_solution ? " (flip)" : "", shown(d.start, 3),
        shown(d.end, 3), fmt_s(d.end_us - d.start_us), d.max_error_deg, d.needed_rate_deg_s,
        d.needed_accel_deg_s2);
  }
  sum.add(
      "emission    {} window(s), {:.1f} s; min Sun separation {:.1f} deg, min elevation {:.2f} "
      "deg, max error {:.5f} deg",
      r.window_count, r.emission.emission_s, r.emission.min_sun_separation_deg,
      r.emission.min_elevation_deg, r.emission.max_error_deg);
  sum.add("  error limit {:.4f} deg{}: {:.3f} s of the track blocked by pointing error",
          emission_limit_deg,
          a.max_emission_err_deg
              ? ""
              : fmt::format(" ({:g} microsteps, default)", kDefaultEmissionErrorUsteps),
          r.emission.blocked_s[static_cast<std::size_t>(EmissionBlock::kPointingError)]);
  for (std::size_t i = 0; i < r.window_count; ++i)
    sum.add("  window {}: {} .. {} ({} s)", i, shown(r.start + win[i].start_us, 3),
            shown(r.start + win[i].end_us, 3), fmt_s(win[i].end_us - win[i].start_us));
}

void plan_native(const PlanArgs& a, const SkyTrack& tr, const ElementSet& e,
                 const host::NamedMount& mount, Instant t0, Instant t1, AtomicOutputs& outs,
                 Summary& sum) {
  check_native_only(a);
  PlanRequest rq{};
  rq.mount = mount.config;
  rq.station_lat_deg = tr.frame.geodetic.lat_deg;
  auto fn = [&tr](Instant t) { return tr.enu(t); };
  rq.track = track_function(fn);
  rq.track_start = t0;
  rq.track_end = t1;
  rq.safety.station = &tr.frame;
  rq.safety.dut1_s = tr.dut1_s;
  rq.safety.max_emission_error_deg = max_emission_error_deg(a, mount.config);
  if (a.dt_ms) {
    if (*a.dt_ms < 1 || *a.dt_ms > 2'000'000)
      throw host::InputError(fmt::format("--dt-ms: {} is outside 1..2000000", *a.dt_ms));
    rq.settings.sampling = SamplingMode::kFixed;
    rq.settings.fixed_step_us = *a.dt_ms * 1000;
  }
  if (a.max_err_deg) {
    const double k = std::min(usteps_per_deg(mount.config.axis[0]),
                              usteps_per_deg(mount.config.axis[1]));
    const double bound = *a.max_err_deg * k;
    if (!std::isfinite(bound) || bound <= 0)
      throw host::InputError(fmt::format("--max-interp-error-deg: {} must be > 0", *a.max_err_deg));
    rq.settings.error_bound_usteps = bound;
  }
  const std::int64_t span_us = t1 - t0;
  std::size_t kf_cap = 4096;
  if (a.dt_ms) kf_cap = static_cast<std::size_t>(span_us / (*a.dt_ms * 1000)) * 2 + 4096;
  PlanStorage storage;
  const Result<PlanResult, PlanError> res = plan_pass_growing(rq, kf_cap, 8, &storage);
  std::vector<Keyframe>& kf = storage.kf;
  std::vector<EmissionWindow>& win = storage.win;
  std::vector<PlanScratch>& scratch = storage.scratch;
  if (!res.has_value()) {
    char text[400];
    describe(res.error(), text, sizeof text);
    throw host::InputError(
        fmt::format("cannot plan this pass for mount \"{}\": {}", mount.name, text));
  }
  const PlanResult& r = *res;
  PlanHeader h{};
  h.norad_id = e.norad_id;
  h.mount = mount.config;  // make_plan_view takes the mount from the caller
  h.elements_epoch = e.epoch;
  h.station = tr.frame.geodetic;
  h.refraction = tr.refraction;
  h.dut1_s = tr.dut1_s;
  h.time_bias_s = 0;
  const PlanBuffers bufs{kf.data(),  kf.size(),      win.data(),
                         win.size(), scratch.data(), scratch.size()};
  const PlanView view = make_plan_view(r, bufs, h);
  const std::vector<std::uint8_t> bytes = encode_native(view);
  outs.add(a.out, bytes.data(), bytes.size());
  const MountModel mm = *MountModel::create(mount.config, rq.station_lat_deg);
  if (!a.csv.empty()) {
    std::string c =
        "t_us,utc,pos0_usteps,pos1_usteps,rate0_usteps_s,rate1_usteps_s,axis0_deg,axis1_deg\n";
    for (std::size_t i = 0; i < r.keyframe_count; ++i) {
      const Keyframe& k = kf[i];
      c += fmt::format("{},{},{},{},{:.6f},{:.6f},{:.6f},{:.6f}\n", k.t_us,
                       iso(r.start + k.t_us, 6), k.pos_usteps[0], k.pos_usteps[1],
                       static_cast<double>(k.rate_usteps_s[0]),
                       static_cast<double>(k.rate_usteps_s[1]),
                       deg_from_usteps(mm.axis(0), k.pos_usteps[0]),
                       deg_from_usteps(mm.axis(1), k.pos_usteps[1]));
    }
    outs.add(a.csv, c.data(), c.size());
  }
  if (!a.plot.empty()) {
    host::PassPlotData pd = host::pass_plot_data(r, kf.data(), win.data(), mm, rq.track, rq.safety);
    pd.title = fmt::format(
        "{} ({}) over {}: pass {} .. {}, mount {} ({})", e.name, e.norad_id,
        a.observer.station.empty()
            ? fmt::format("{:.4f}, {:.4f}", tr.frame.geodetic.lat_deg, tr.frame.geodetic.lon_deg)
            : a.observer.station,
        shown(r.track_start, 0), shown(r.track_end, 0), mount.name, to_string(mount.config.type));
    const PlotZone z = plot_zone(r.track_start);  // --tz: the time axes in the output zone
    pd.time.zone = host::plot::TimeZone{z.name, z.utc_offset_s};
    for (int ax = 0; ax < 2; ++ax)
      pd.axis_name[ax] = fmt::format("axis {} ({})", ax,
                                     host::axis_table_name(mount.config.type, ax));
    const std::vector<std::uint8_t> png =
        host::plot::render_bytes(host::pass_figure(pd), host::plot::format_for_path(a.plot));
    outs.add(a.plot, png.data(), png.size());
  }
  summarize_native(a, r, win, mount, rq.safety.max_emission_error_deg, bytes.size(), sum);
}

// ---- labosat-v1 -------------------------------------------------------------------------------

// The labosat-v1 samples on whole milliseconds: the sky az/el, or for a calibrated mount (a
// pointing model) its axis readings through the mount's model and alignment (MountModel::inverse).
void labosat_samples(const SkyTrack& tr, const host::NamedMount& mount, std::int64_t first_ms,
                     std::int64_t last_ms, std::int64_t dt_ms, std::vector<std::int64_t>* ms,
                     std::vector<double>* az, std::vector<double>* el) {
  std::optional<MountModel> model;
  if (!mount.config.model.empty()) {
    const auto m = MountModel::create(mount.config, tr.frame.geodetic.lat_deg);
    if (!m)
      throw host::InputError(fmt::format("mount {}: {}", mount.name, to_string(m.error().code)));
    model = *m;
  }
  for (std::int64_t m = first_ms; m <= last_ms; m += dt_ms) {
    const auto ae = tr.az_el(Instant::from_unix_ms(m));
    if (!ae) throw host::RuntimeError("SGP4 failed inside the pass");
    double x = ae->az_deg, y = ae->el_deg;
    if (model) {
      const AxisAngles r = model->inverse(*tr.enu(Instant::from_unix_ms(m)), 0);
      x = r.deg[0] - 360.0 * std::floor(r.deg[0] / 360.0);  // 0..360, as the sky azimuth
      y = r.deg[1];
    }
    ms->push_back(m);
    az->push_back(x);
    el->push_back(y);
  }
}

void plan_labosat(const PlanArgs& a, const SkyTrack& tr, const ElementSet& e,
                  const host::NamedMount& mount, Instant t0, Instant t1, AtomicOutputs& outs,
                  Summary& sum) {
  LabosatSettings ls;
  ls.az_deg_per_step = a.res_az.value_or(mount.config.axis[0].deg_per_microstep());
  ls.el_deg_per_step = a.res_el.value_or(mount.config.axis[1].deg_per_microstep());
  for (const auto& [opt, v] : {std::pair{"--res-az-deg", ls.az_deg_per_step},
                               std::pair{"--res-el-deg", ls.el_deg_per_step}})
    if (!std::isfinite(v) || v < 1e-6 || v > 90)
      throw host::InputError(fmt::format("{}: {} is outside 1e-6..90 deg", opt, v));
  std::int64_t dt_ms = a.dt_ms.value_or(1000);
  if (a.max_err_deg) {
    // The board issues a word's steps at its time: between samples the commanded angle holds,
    // so the error reaches the motion of one interval. dt = error / peak axis rate.
    if (!std::isfinite(*a.max_err_deg) || *a.max_err_deg <= 0)
      throw host::InputError(fmt::format("--max-interp-error-deg: {} must be > 0", *a.max_err_deg));
    double peak = 0, paz = 0, pel = 0;
    bool first = true;
    for (Instant t = t0; t <= t1; t = t + 100'000) {
      const auto ae = tr.az_el(t);
      if (!ae) throw host::RuntimeError("SGP4 failed inside the pass");
      const double az = ae->az_deg, el = ae->el_deg;
      if (!first) {
        double daz = az - paz;
        daz -= 360.0 * std::nearbyint(daz / 360.0);
        peak = std::max({peak, std::fabs(daz) / 0.1, std::fabs(el - pel) / 0.1});
      }
      first = false;
      paz = az;
      pel = el;
    }
    dt_ms = std::clamp<std::int64_t>(
        static_cast<std::int64_t>(std::floor(*a.max_err_deg / std::max(peak, 1e-9) * 1000.0)), 1,
        60000);
  }
  if (dt_ms < 1 || dt_ms > 60000)
    throw host::InputError(fmt::format("--dt-ms: {} is outside 1..60000 for labosat-v1", dt_ms));
  // Samples on whole milliseconds from the first ms at or after t0 to t1.
  const std::int64_t first_ms = (t0.utc_us + 999) / 1000;
  const std::int64_t last_ms = t1.unix_ms_floor();
  std::vector<std::int64_t> ms;
  std::vector<double> az, el;
  labosat_samples(tr, mount, first_ms, last_ms, dt_ms, &ms, &az, &el);
  LabosatFile f;
  f.settings = ls;
  f.dt_ms = static_cast<std::uint32_t>(dt_ms);
  f.norad_id = e.norad_id;
  f.words.resize(ms.size());
  const LabosatTrack track{ms.data(), az.data(), el.data(), ms.size()};
  const auto h = labosat_encode(track, ls, f.words.data(), f.words.size());
  if (!h) {
    char text[300];
    describe(h.error(), text, sizeof text);
    std::string hint;
    if (h.error().code == LabosatErrorCode::kTooManySteps)
      hint = "; use a smaller --dt-ms or a coarser --res-*-deg";
    if (h.error().code == LabosatErrorCode::kElevationBelowHome) hint = "; raise --start-el-deg";
    throw host::InputError(fmt::format("labosat-v1 cannot express this pass: {}{}", text, hint));
  }
  f.header = *h;
  f.words.resize(h->word_count);
  const std::vector<std::uint8_t> bytes = encode_labosat_file(f);
  outs.add(a.out, bytes.data(), bytes.size());
  // Stats.
  const WordSteps steps = word_steps(f.words);
  const std::uint32_t* max_steps = steps.max;
  const std::uint64_t* total = steps.total;
  if (!a.csv.empty()) {
    std::string c = fmt::format(
        "# labosat-v1 reference_time_s={} word_count={} start_el_steps={} culmination_ms={} "
        "az_direction={} start_az_steps={} "
        "az_deg_per_step={} el_deg_per_step={} dt_ms={} norad={}\n",
        f.header.reference_time_s, f.header.word_count, f.header.start_el_steps,
        f.header.culmination_ms, static_cast<int>(f.header.az_direction), f.header.start_az_steps,
        ls.az_deg_per_step, ls.el_deg_per_step, dt_ms, e.norad_id);
    c += "t_ms,az_steps,el_steps\n";
    for (std::uint32_t w : f.words) {
      const LabosatWord u = labosat_unpack(w);
      c += fmt::format("{},{},{}\n", u.time_ms, u.az_steps, u.el_steps);
    }
    outs.add(a.csv, c.data(), c.size());
  }
  const double dt_s = static_cast<double>(dt_ms) * 1e-3;
  sum.add(
      "plan        labosat-v1, {} words from {} samples at {} ms, {} bytes ({} of the board's "
      "32768 words) -> {}",
      f.header.word_count, ms.size(), dt_ms, bytes.size(), f.header.word_count, a.out);
  sum.add("resolution  az {} deg/step, el {} deg/step", ls.az_deg_per_step, ls.el_deg_per_step);
  sum.add(
      "header      reference {} ({} unix s), start az {} steps ({:.3f} deg), start el {} steps "
      "({:.3f} deg), direction {}",
      shown(Instant::from_unix_s(f.header.reference_time_s), 0), f.header.reference_time_s,
      f.header.start_az_steps, f.header.start_az_steps * ls.az_deg_per_step,
      f.header.start_el_steps, f.header.start_el_steps * ls.el_deg_per_step,
      f.header.az_direction > 0 ? "+1 (clockwise)" : "-1 (counter-clockwise)");
  sum.add("culmination {}",
          f.header.culmination_ms == kLabosatNoCulmination
              ? std::string("none (elevation never falls)")
              : fmt::format("{} ms after the reference ({})", f.header.culmination_ms,
                            shown(Instant::from_unix_s(f.header.reference_time_s) +
                                      f.header.culmination_ms * 1000LL,
                                  3)));
  for (int ax = 0; ax < 2; ++ax) {
    const double res = ax == 0 ? ls.az_deg_per_step : ls.el_deg_per_step;
    const AxisConfig& cfg = mount.config.axis[ax];
    sum.add(
        "axis {} {:<3}  {} steps in all, max {} of 15 per word; peak rate {:.3f} of {:.3f} deg/s",
        ax, ax == 0 ? "az" : "el", total[ax], max_steps[ax],
        static_cast<double>(max_steps[ax]) * res / dt_s, cfg.max_rate_deg_s);
  }
  sum.add("keyholes    not handled by labosat-v1 (steps are issued as sampled)");
  sum.add("emission    labosat-v1 carries no emission windows (the whole track)");
}

// The mount's pointing model in one line: its terms, the fit, and what a power cycle loses.
std::string model_summary(const host::NamedMount& m) {
  const PointingModel& pm = m.config.model;
  if (pm.empty())
    return m.model.primary_home_switch
               ? fmt::format("no term yet; the board homes the {} axis on its switch",
                             host::axis_table_name(m.config.type, 0))
               : "empty [model] table: the mount as uncalibrated";
  std::string s = fmt::format("{} terms ({})", std::popcount(pm.present),
                              host::format_term_list(pm, m.config.type));
  const host::ModelInfo& i = m.model;
  if (i.rms_arcsec) s += fmt::format(", RMS {} arcsec", *i.rms_arcsec);
  if (i.sightings) s += fmt::format(" from {} sightings", *i.sightings);
  if (i.fitted) s += fmt::format(", fitted {}", shown(*i.fitted, 0));
  if (pm.has(PointingTerm::kIndex0) &&
      pointing_term_persistence(PointingTerm::kIndex0, i.primary_home_switch) ==
          TermPersistence::kLostAtPowerCycle)
    s +=
        fmt::format("; {} holds until the board's next power cycle (no home switch on the {} axis)",
                    pointing_term_name(PointingTerm::kIndex0, m.config.type),
                    host::axis_table_name(m.config.type, 0));
  if (i.primary_home_switch)
    s += fmt::format("; every term holds across power cycles (home switch on the {} axis)",
                     host::axis_table_name(m.config.type, 0));
  return s;
}

int run_plan(const PlanArgs& a) {
  check_pass_choice(a.choice);
  if (a.dt_ms && a.max_err_deg)
    throw host::InputError("give only one of --dt-ms and --max-interp-error-deg");
  if (a.out.empty()) throw host::InputError("-o FILE: the output file is required");
  if (a.max_emission_err_deg && a.format != "lazo")
    throw host::InputError(
        "--max-emission-error-deg goes with --format lazo (labosat-v1 carries no emission "
        "windows)");
  if (!a.csv.empty() && a.csv == a.out) throw host::InputError("--csv and -o name the same file");
  if (!a.plot.empty()) {
    if (a.format != "lazo")
      throw host::InputError(
          "--plot goes with --format lazo (it draws the planned axes; labosat-v1 has no plan "
          "model)");
    if (a.plot == a.out || a.plot == a.csv)
      throw host::InputError("--plot names the same file as -o or --csv");
    (void)host::plot::format_for_path(a.plot);
  }
  const Observer obs(a.observer);
  const host::NamedMount mount = host::resolve_mount(
      a.mount, a.observer.config.empty() ? std::nullopt
                                         : std::optional<std::filesystem::path>(a.observer.config));
  const Satellite sat = load_satellite(a.elements, a.sat, a.no_checksum, a.strict);
  const ElementSet& e = sat.elements;

  PassSettings ps;
  ps.refraction = obs.refraction();
  ps.compute_lighting = false;
  const Pass pass = select_pass(sat.prop, e, obs, ps,
                                PassChoice{a.choice.pass_at, a.choice.next, a.choice.from,
                                           a.min_el.value_or(0.0), &a.filter});
  const SkyTrack tr{&sat.prop, obs.frame_at(pass.tca.t), obs.dut1_at(pass.tca.t), obs.refraction()};
  // The part of the pass above --start-el-deg (default: the pass threshold).
  const double start_el = a.start_el.value_or(a.min_el.value_or(0.0));
  if (!std::isfinite(start_el) || start_el < -5.0 || start_el >= 90.0)
    throw host::InputError(fmt::format("--start-el-deg: {} is outside -5..90", start_el));
  const bool apparent = obs.refraction().model != RefractionModel::kNone;
  const double max_el = apparent ? pass.tca.el_apparent_deg : pass.tca.el_geometric_deg;
  if (start_el >= max_el)
    throw host::InputError(
        fmt::format("--start-el-deg: {} deg is above the pass's maximum elevation {:.3f} deg",
                    start_el, max_el));
  const auto span = [&](double el) {
    if (el >= max_el)
      throw host::InputError(fmt::format(
          "--start-el-deg: {} deg is above the pass's maximum elevation {:.3f} deg", el, max_el));
    if (el <= a.min_el.value_or(0.0)) return std::pair{pass.aos.t, pass.los.t};
    return std::pair{crossing(tr, pass.aos.t, pass.tca.t, el),
                     crossing(tr, pass.tca.t, pass.los.t, el)};
  };
  const auto [t0, t1] = span(start_el);

  Summary sum;
  sum.add(
      "pass        {} ({}), AOS {} az {:.2f}, TCA {} el {:.2f} az {:.2f}, LOS {} az {:.2f}, {:.1f} "
      "s",
      e.name, e.norad_id, shown(pass.aos.t, 3), pass.aos.az_deg, shown(pass.tca.t, 3), max_el,
      pass.tca.az_deg, shown(pass.los.t, 3), pass.los.az_deg, pass.duration_s);
  sum.add("requested   {} .. {} above {} deg ({} s), {} elevation; {}", shown(t0, 3), shown(t1, 3),
          start_el, fmt_s(t1 - t0), apparent ? "apparent" : "geometric", obs.ut1_note());
  sum.add("mount       {} ({}, from {})", mount.name, to_string(mount.config.type),
          mount.source.empty() ? "built-in" : mount.source);
  if (mount.model.table) sum.add("model       {}", model_summary(mount));
  AtomicOutputs outs;
  if (a.format == "lazo") plan_native(a, tr, e, mount, t0, t1, outs, sum);
  else plan_labosat(a, tr, e, mount, t0, t1, outs, sum);
  outs.commit();
  sum.print();
  return 0;
}

// ---- plan-info --------------------------------------------------------------------------------

struct InfoArgs {
  std::string file;
  std::string format = "table";
  double battery_mah = 0;  // warn above this charge (0: no check)
  double lead_s = kDefaultLeadS;
};

// Board energy of a pass (lazo/executor/energy.hpp): JSON fields, or one table line, and the
// warning.
void print_energy(const InfoArgs& a, double pass_s, nlohmann::ordered_json* j) {
  const EnergyEstimate e = estimate_pass_energy(pass_s, a.lead_s);
  if (j != nullptr) {
    (*j)["motor_on_s"] = e.motor_on_s;
    (*j)["charge_mah"] = e.charge_mah;
  } else {
    std::printf("energy      motors on %.0f s (lead %.0f s), %.0f mAh at %d x %.1f A\n",
                e.motor_on_s, a.lead_s, e.charge_mah, kMotorCount, kMotorCurrentA);
  }
  if (a.battery_mah > 0 && e.charge_mah > a.battery_mah)
    std::fprintf(stderr,
                 "lazo: warning: the pass needs %.0f mAh, more than the battery's %.0f mAh\n",
                 e.charge_mah, a.battery_mah);
}

// The pointing model a plan's header carries (none: nothing shown), as JSON or a table line.
void show_model(const PlanHeader& h, nlohmann::ordered_json* j) {
  if (!pointing_model_on_wire(h.mount.model)) return;
  const int n = std::popcount(h.mount.model.present);
  const std::string list = host::format_term_list(h.mount.model, h.mount.type);
  const bool sw = h.mount.model.primary_home_switch();
  if (j != nullptr) {
    (*j)["mount"]["model"] = {{"terms", n}, {"list", list}};
    if (sw) (*j)["mount"]["model"]["primary_home_switch"] = true;
  } else {
    const char* homes = "the board homes the primary axis on its switch";
    if (n == 0) std::printf("model       no term; %s\n", homes);
    else
      std::printf("model       %d terms (%s)%s%s\n", n, list.c_str(), sw ? "; " : "",
                  sw ? homes : "");
  }
}

int info_native(const std::vector<std::uint8_t>& d, const InfoArgs& a) {
  host::NativePlanArrays decoded;
  host::decode_native_plan(d, a.file, &decoded);
  const PlanInfo& info = decoded.info;
  const std::vector<Keyframe>& kf = decoded.kf;
  const std::vector<EmissionWindow>& win = decoded.win;
  const PlanView& p = decoded.view;
  const PlanHeader& h = p.header;
  const std::int64_t t_first = kf.front().t_us, t_last = kf.back().t_us;
  double lo[2], hi[2], vmax[2] = {0, 0}, amax[2] = {0, 0};
  // Every 10 ms, but at most ~1e6 samples: a (crafted) plan may span centuries.
  const std::int64_t step_us = std::max<std::int64_t>(10'000, (t_last - t_first) / 1'000'000);
  for (int ax = 0; ax < 2; ++ax) {
    lo[ax] = hi[ax] = kf.front().pos_usteps[ax];
    HermiteCursor cur(kf.data(), kf.size(), ax);
    for (std::int64_t t = t_first;; t += step_us) {
      const std::int64_t tt = std::min(t, t_last);
      const AxisSample s = cur.at(tt);
      lo[ax] = std::min(lo[ax], s.pos_usteps);
      hi[ax] = std::max(hi[ax], s.pos_usteps);
      vmax[ax] = std::max(vmax[ax], std::fabs(s.rate_usteps_s));
      amax[ax] = std::max(amax[ax], std::fabs(s.accel_usteps_s2));
      if (tt == t_last) break;
    }
  }
  double emission_s = 0;
  for (const EmissionWindow& w : win)
    emission_s += static_cast<double>(w.end_us - w.start_us) * 1e-6;
  if (a.format == "json") {
    nlohmann::ordered_json j;
    j["format"] = "lazo";
    j["version"] = info.version;
    j["bytes"] = info.total_bytes;
    j["start_utc"] = iso(h.start, 6);
    j["norad"] = h.norad_id;
    j["elements_epoch_utc"] = iso(h.elements_epoch, 6);
    j["station"] = {{"lat_deg", h.station.lat_deg},
                    {"lon_deg", h.station.lon_deg},
                    {"height_m", h.station.height_m}};
    j["mount"]["type"] = to_string(h.mount.type);
    show_model(h, &j);
    for (int ax = 0; ax < 2; ++ax) {
      const AxisConfig& c = h.mount.axis[ax];
      nlohmann::ordered_json x;
      x["name"] = host::axis_table_name(h.mount.type, ax);
      x["full_steps_per_rev"] = c.full_steps_per_rev;
      x["microsteps"] = c.microsteps;
      x["gear_ratio"] = c.gear_ratio;
      x["microsteps_per_rev"] = c.microsteps_per_rev();
      x["direction"] = c.direction;
      x["min_deg"] = c.min_deg;
      x["max_deg"] = c.max_deg;
      x["max_rate_deg_s"] = c.max_rate_deg_s;
      x["max_accel_deg_s2"] = c.max_accel_deg_s2;
      x["backlash_deg"] = c.backlash_deg;
      x["home_deg"] = c.home_deg;
      x["plan_min_deg"] = deg_from_usteps(c, c.direction > 0 ? lo[ax] : hi[ax]);
      x["plan_max_deg"] = deg_from_usteps(c, c.direction > 0 ? hi[ax] : lo[ax]);
      x["plan_max_rate_deg_s"] = vmax[ax] / usteps_per_deg(c);
      x["plan_max_accel_deg_s2"] = amax[ax] / usteps_per_deg(c);
      j["mount"]["axes"].push_back(x);
    }
    j["dut1_s"] = h.dut1_s;
    j["time_bias_s"] = h.time_bias_s;
    j["refraction"] = h.refraction.model == RefractionModel::kNone ? "none" : "on";
    j["keyframes"] = kf.size();
    j["duration_s"] = static_cast<double>(t_last - t_first) * 1e-6;
    j["end_utc"] = iso(h.start + t_last, 6);
    nlohmann::ordered_json ws = nlohmann::ordered_json::array();
    for (const EmissionWindow& w : win)
      ws.push_back(
          {{"start_utc", iso(h.start + w.start_us, 6)}, {"end_utc", iso(h.start + w.end_us, 6)}});
    j["emission_windows"] = ws;
    j["emission_s"] = emission_s;
    print_energy(a, static_cast<double>(t_last - t_first) * 1e-6, &j);
    std::printf("%s\n", j.dump(2).c_str());
    return 0;
  }
  std::printf("format      lazo native v%u, %zu bytes (CRC ok)\n",
              static_cast<unsigned>(info.version), info.total_bytes);
  std::printf("satellite   NORAD %u, elements epoch %s\n", h.norad_id,
              shown(h.elements_epoch, 3).c_str());
  std::printf("station     %.6f, %.6f, %.1f m; dUT1 %.4f s, time bias %.3f s, refraction %s\n",
              h.station.lat_deg, h.station.lon_deg, h.station.height_m, h.dut1_s, h.time_bias_s,
              h.refraction.model == RefractionModel::kNone ? "none" : "on");
  std::printf("mount       %s\n", to_string(h.mount.type));
  show_model(h, nullptr);
  for (int ax = 0; ax < 2; ++ax) {
    const AxisConfig& c = h.mount.axis[ax];
    std::printf(
        "axis %d %-3s  %u x %u x %g = %g usteps/rev (%.5f deg), dir %+d, limits %g..%g deg, %g "
        "deg/s, %g deg/s^2, backlash %g, home %g\n",
        ax, host::axis_table_name(h.mount.type, ax), c.full_steps_per_rev, c.microsteps,
        c.gear_ratio, c.microsteps_per_rev(), c.deg_per_microstep(), static_cast<int>(c.direction),
        c.min_deg, c.max_deg, c.max_rate_deg_s, c.max_accel_deg_s2, c.backlash_deg, c.home_deg);
    std::printf("            plan: %.3f..%.3f deg, max rate %.3f deg/s, max accel %.3f deg/s^2\n",
                deg_from_usteps(c, c.direction > 0 ? lo[ax] : hi[ax]),
                deg_from_usteps(c, c.direction > 0 ? hi[ax] : lo[ax]), vmax[ax] / usteps_per_deg(c),
                amax[ax] / usteps_per_deg(c));
  }
  std::printf("keyframes   %zu, %s .. %s (%.3f s)\n", kf.size(),
              shown(h.start + t_first, 3).c_str(), shown(h.start + t_last, 3).c_str(),
              static_cast<double>(t_last - t_first) * 1e-6);
  std::printf("emission    %zu window(s), %.1f s\n", win.size(), emission_s);
  for (const EmissionWindow& w : win)
    std::printf("  %s .. %s\n", shown(h.start + w.start_us, 3).c_str(),
                shown(h.start + w.end_us, 3).c_str());
  print_energy(a, static_cast<double>(t_last - t_first) * 1e-6, nullptr);
  return 0;
}

int info_labosat(const std::vector<std::uint8_t>& d, const InfoArgs& a) {
  const LabosatFile f = decode_labosat_file(d, a.file);
  const LabosatHeader& h = f.header;
  const WordSteps steps = word_steps(f.words);
  const std::uint32_t* max_steps = steps.max;
  const std::uint64_t* total = steps.total;
  const std::uint32_t last_ms = f.words.empty() ? 0 : labosat_unpack(f.words.back()).time_ms;
  LabosatReplay rp(h, f.words.data(), f.words.size());
  double el_max = static_cast<double>(h.start_el_steps) * f.settings.el_deg_per_step;
  for (std::size_t i = 0; i < f.words.size(); ++i) {
    rp.advance(labosat_unpack(f.words[i]).time_ms);
    el_max = std::max(el_max, labosat_angles(rp.position(), f.settings).el_deg);
  }
  const LabosatAngles end = labosat_angles(rp.position(), f.settings);
  const Instant ref = Instant::from_unix_s(h.reference_time_s);
  if (a.format == "json") {
    nlohmann::ordered_json j;
    j["format"] = "labosat-v1";
    j["bytes"] = d.size();
    j["norad"] = f.norad_id;
    j["reference_time_s"] = h.reference_time_s;
    j["reference_utc"] = iso(ref, 0);
    j["word_count"] = h.word_count;
    j["start_el_steps"] = h.start_el_steps;
    j["culmination_ms"] = h.culmination_ms;
    j["az_direction"] = h.az_direction;
    j["start_az_steps"] = h.start_az_steps;
    j["az_deg_per_step"] = f.settings.az_deg_per_step;
    j["el_deg_per_step"] = f.settings.el_deg_per_step;
    j["dt_ms"] = f.dt_ms;
    j["duration_s"] = static_cast<double>(last_ms) * 1e-3;
    j["az_steps_total"] = total[0];
    j["el_steps_total"] = total[1];
    j["max_az_steps_per_word"] = max_steps[0];
    j["max_el_steps_per_word"] = max_steps[1];
    j["start_az_deg"] = h.start_az_steps * f.settings.az_deg_per_step;
    j["start_el_deg"] = h.start_el_steps * f.settings.el_deg_per_step;
    j["max_el_deg"] = el_max;
    j["end_az_deg"] = end.az_deg;
    j["end_el_deg"] = end.el_deg;
    print_energy(a, static_cast<double>(last_ms) * 1e-3, &j);
    std::printf("%s\n", j.dump(2).c_str());
    return 0;
  }
  std::printf("format      labosat-v1, %zu bytes (CRC ok), NORAD %u, sampled at %u ms\n", d.size(),
              f.norad_id, f.dt_ms);
  std::printf("reference   %s (%u unix s), %u words, last at +%.3f s\n", shown(ref, 0).c_str(),
              h.reference_time_s, h.word_count, static_cast<double>(last_ms) * 1e-3);
  std::printf("start       az %d steps (%.3f deg), el %d steps (%.3f deg), direction %+d\n",
              h.start_az_steps, h.start_az_steps * f.settings.az_deg_per_step, h.start_el_steps,
              h.start_el_steps * f.settings.el_deg_per_step, static_cast<int>(h.az_direction));
  if (h.culmination_ms == kLabosatNoCulmination) std::printf("culmination none\n");
  else
    std::printf("culmination +%u ms (%s)\n", h.culmination_ms,
                shown(ref + h.culmination_ms * 1000LL, 3).c_str());
  std::printf(
      "steps       az %llu in all (max %u per word), el %llu (max %u per word); %g / %g deg per "
      "step\n",
      static_cast<unsigned long long>(total[0]), max_steps[0],
      static_cast<unsigned long long>(total[1]), max_steps[1], f.settings.az_deg_per_step,
      f.settings.el_deg_per_step);
  std::printf("replay      max el %.3f deg, end az %.3f deg el %.3f deg\n", el_max, end.az_deg,
              end.el_deg);
  print_energy(a, static_cast<double>(last_ms) * 1e-3, nullptr);
  return 0;
}

int run_info(const InfoArgs& a) {
  const std::vector<std::uint8_t> d = host::read_file_bytes(a.file, "a plan file");
  if (d.size() >= 8 && std::memcmp(d.data(), kPlanMagic, 8) == 0) return info_native(d, a);
  if (d.size() >= 8 && std::memcmp(d.data(), kLabosatFileMagic, 8) == 0) return info_labosat(d, a);
  throw host::InputError(
      a.file + ": neither a lazo plan (magic 89 4C 5A 50) nor a labosat-v1 file (magic LABOSAT1)");
}

}  // namespace

Command add_plan(CLI::App& app) {
  auto args = std::make_shared<PlanArgs>();
  CLI::App* sub = app.add_subcommand(
      "plan", "Plan one pass for a mount and write it (lazo native or labosat-v1)");
  add_satellite_options(sub, args->elements, args->sat, true);
  add_pass_choice_options(sub, args->choice, "The next complete pass after --from (default now)");
  add_min_el_option(sub, args->min_el, "Pass threshold, deg (default 0)");
  add_filter_options(sub, args->filter, false);
  sub->add_option("--mount", args->mount,
                  "A mount name from the config, or a TOML file holding one [mount.X]")
      ->required();
  sub->add_option("--format", args->format, "lazo (native) or labosat-v1")
      ->check(CLI::IsMember({"lazo", "labosat-v1"}));
  sub->add_option("--dt-ms", args->dt_ms,
                  "Fixed step: keyframes (lazo) or samples (labosat-v1, default 1000)");
  sub->add_option("--max-interp-error-deg", args->max_err_deg,
                  "Error bound: adaptive keyframes (lazo) or the step (labosat-v1)");
  sub->add_option("--res-az-deg", args->res_az,
                  "labosat-v1: azimuth step, deg (default the mount's microstep)");
  sub->add_option("--res-el-deg", args->res_el,
                  "labosat-v1: elevation step, deg (default the mount's microstep)");
  sub->add_option("--start-el-deg", args->start_el,
                  "Plan only the part of the pass above this elevation (default --min-el)");
  add_number(sub, "--max-emission-error-deg", args->max_emission_err_deg,
             "lazo: no emission where the replayed beam is farther from the target (default 4 "
             "microsteps of the "
             "coarser axis; 180 = no limit)",
             Range{0, 180, true});
  sub->add_option("-o,--output", args->out, "Plan file to write (atomically)")->required();
  sub->add_option("--csv", args->csv,
                  "Also write a CSV: labosat-v1 words, or the native keyframes");
  sub->add_option(
      "--plot", args->plot,
      "Also draw the sky plot and the axes vs their limits (.png, .svg or .pdf; --format lazo)");
  add_element_file_flags(sub, args->no_checksum, args->strict);
  add_observer_options(sub, args->observer, true);
  return {sub, [args] { return run_plan(*args); }};
}

Command add_plan_info(CLI::App& app) {
  auto args = std::make_shared<InfoArgs>();
  CLI::App* sub = app.add_subcommand(
      "plan-info", "Decode a plan file (lazo native or labosat-v1): header and statistics");
  sub->add_option("file", args->file, "Plan file")->required();
  sub->add_option("--format", args->format, "table or json")
      ->check(CLI::IsMember({"table", "json"}));
  sub->add_option("--battery-mah", args->battery_mah,
                  "Warn when the pass needs more charge than this (board energy)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--lead-s", args->lead_s, "Board wake-up lead before the pass, s (default 60)")
      ->check(CLI::Range(0.0, 3600.0));
  return {sub, [args] { return run_info(*args); }};
}

}  // namespace lazo::cli
