// lazo budget --elements F --sat SEL --station S (--pass-at T | --next [--from T]) [--min-el D]
//             [--dp-km X | --dp-rsw-km R,A,C] [--clock-ppm P --since-sync-h H] [--sync-ms M]
//             [--res-az-deg R --res-el-deg R] [--refraction-residual F] [--interp-deg B]
//             [--hold-ms MS] [--margin K] [--mount NAME|FILE | --model-rms-arcsec R]
//             [--step-ms MS] [--format table|json] [--table]
//             [--dut1 S | --eop F] [--config F] [--plot FILE]
// The pointing error budget of one pass, sampled over it (lazo/executor/budget.hpp,
// docs/error-budget.md): the summary; with --table, first a row of every term per sample.
// JSON always carries the samples (a program reads the whole budget), so --table goes with the
// text format only.
#include <fmt/format.h>

#include <bit>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "cli.hpp"
#include "lazo/elements/elements.hpp"
#include "lazo/executor/budget.hpp"
#include "lazo/host/app/dp_age.hpp"
#include "lazo/host/app/observer.hpp"
#include "lazo/host/app/pass_select.hpp"
#include "lazo/host/app/plot_figures.hpp"
#include "lazo/host/app/satellite.hpp"
#include "lazo/host/io/elements_io.hpp"
#include "lazo/host/io/errors.hpp"
#include "lazo/host/io/mount_config.hpp"
#include "lazo/host/plot/plot.hpp"
#include "lazo/passes/passes.hpp"
#include "lazo/sgp4/sgp4.hpp"
#include "options.hpp"

namespace lazo::cli {
namespace {

struct BudgetArgs {
  FilterArgs filter;  // --dark, --sunlit, --eclipsed, --visible, --twilight (pass_select.hpp)
  std::string elements;
  std::string sat;
  PassChoice choice;  // --pass-at | --next [--from]
  double min_el_deg = 0.0;
  std::optional<double> dp_km;
  std::string dp_rsw_km;
  std::optional<double> clock_ppm;
  std::optional<double> since_sync_h;
  double sync_ms = 0.0;
  double res_az_deg = 0.05625;
  double res_el_deg = 0.05625;
  double refraction_residual = 0.1;
  double interp_deg = 0.0;
  double hold_ms = 0.0;
  double margin = 2.0;
  std::int64_t step_ms = 1000;
  std::string format = "table";
  bool table = false;  // --table: the per-sample rows before the summary (text format)
  std::string plot;
  bool no_checksum = false;
  bool strict = false;
  ObserverArgs observer;
  std::optional<double> dp_age_h;  // --dp-age-h with --dp-age-model (data/dp-age.csv)
  std::string dp_age_model;
  std::string mount;                       // the model residual: its [mount.NAME.model] RMS
  std::optional<double> model_rms_arcsec;  // or given
};

// The pointing-model residual term: --model-rms-arcsec, else the RMS of --mount's model; 0 and
// "" without either (or for an uncalibrated mount). source: where it came from, for the output.
double model_residual_deg(const BudgetArgs& a, std::string* source) {
  if (a.model_rms_arcsec) {
    *source = fmt::format("{} arcsec RMS (given)", *a.model_rms_arcsec);
    return *a.model_rms_arcsec / 3600.0;
  }
  if (a.mount.empty()) return 0.0;
  const host::NamedMount m = host::resolve_mount(
      a.mount, a.observer.config.empty() ? std::nullopt
                                         : std::optional<std::filesystem::path>(a.observer.config));
  if (m.config.model.empty()) {
    *source = fmt::format("none, mount {} has no pointing model (uncalibrated)", m.name);
    return 0.0;
  }
  if (!m.model.rms_arcsec)
    throw host::InputError(
        fmt::format("--mount: the model of mount {} ({}) has no rms_arcsec: give "
                    "--model-rms-arcsec",
                    m.name, m.source));
  std::string fitted;
  if (m.model.fitted) fitted = ", fitted " + iso(*m.model.fitted, 0);
  *source = fmt::format("{} arcsec RMS (mount {}'s model, {} terms{}{})", *m.model.rms_arcsec,
                        m.name, std::popcount(m.config.model.present), fitted,
                        m.model.sightings ? fmt::format(", {} sightings", *m.model.sightings)
                                          : std::string());
  return *m.model.rms_arcsec / 3600.0;
}

constexpr std::size_t kMaxSamples = 2'000'000;

budget::PositionError parse_rsw(const std::string& text) {
  double v[3] = {0, 0, 0};
  std::size_t start = 0;
  for (int k = 0; k < 3; ++k) {
    const std::size_t end = k < 2 ? text.find(',', start) : text.size();
    if (end == std::string::npos) break;
    const char* b = text.data() + start;
    const char* e = text.data() + end;
    auto [q, ec] = std::from_chars(b, e, v[k]);
    if (b == e || ec != std::errc() || q != e || !std::isfinite(v[k]) || v[k] < 0 || v[k] > 1000)
      throw host::InputError(fmt::format(
          "--dp-rsw-km: expected RADIAL,ALONG,CROSS in km (0..1000), got \"{}\"", text));
    if (k == 2) {
      budget::PositionError p;
      p.model = budget::PositionModel::kRsw;
      p.radial_km = v[0];
      p.along_km = v[1];
      p.cross_km = v[2];
      return p;
    }
    start = end + 1;
  }
  throw host::InputError(
      fmt::format("--dp-rsw-km: expected RADIAL,ALONG,CROSS in km (0..1000), got \"{}\"", text));
}

std::string f4(double v) { return fmt::format("{:.4f}", v); }

nlohmann::ordered_json sample_json(const budget::Sample& s) {
  nlohmann::ordered_json j;
  j["utc"] = iso(s.t, 3);
  j["az_deg"] = s.az_deg;
  j["el_deg"] = s.el_deg;
  j["range_km"] = s.range_km;
  j["rate_deg_s"] = s.rate_deg_s;
  j["position_az_sky_deg"] = s.position.az_sky_deg;
  j["position_el_deg"] = s.position.el_deg;
  j["position_worst_deg"] = s.position_worst_deg;
  j["reference_az_deg"] = s.reference.az_deg;
  j["reference_el_deg"] = s.reference.el_deg;
  j["clock_az_sky_deg"] = s.clock.az_sky_deg;
  j["clock_el_deg"] = s.clock.el_deg;
  j["clock_deg"] = s.clock_deg;
  j["refraction_deg"] = s.refraction_deg;
  j["mech_az_sky_rms_deg"] = s.mech_rms.az_sky_deg;
  j["mech_el_rms_deg"] = s.mech_rms.el_deg;
  j["mech_worst_deg"] = s.mech_worst_deg;
  j["sampling_deg"] = s.sampling_deg;
  j["prediction_rss_deg"] = s.prediction_rss_deg;
  j["rss_deg"] = s.rss_deg;
  j["worst_deg"] = s.worst_deg;
  j["beam_full_angle_deg"] = s.beam_full_angle_deg;
  j["spot_diameter_km"] = s.spot_diameter_km;
  return j;
}

// The budget's terms from the options: the position error (--dp-rsw-km, --dp-km, else the
// table by apogee; plus --dp-age-h) and where it came from (dp_source), clock, refraction, steps.
budget::BudgetSettings budget_settings(const BudgetArgs& a, const ElementSet& e,
                                       std::string* dp_source, std::string* model_source) {
  const DerivedOrbit orbit = derive_orbit(e);

  budget::BudgetSettings s;
  if (!a.dp_rsw_km.empty()) {
    s.position = parse_rsw(a.dp_rsw_km);
    *dp_source = fmt::format("radial {} / along {} / cross {} km RMS (given)", s.position.radial_km,
                             s.position.along_km, s.position.cross_km);
  } else if (a.dp_km) {
    s.position.dp_km = *a.dp_km;
    *dp_source = fmt::format("{} km (given), isotropic", *a.dp_km);
  } else {
    const auto dp = budget::dp_for_apogee_km(orbit.apogee_alt_km);
    if (!dp)
      throw host::InputError(fmt::format(
          "{} ({}): apogee {:.0f} km is outside the 200..1000 km dP table: give --dp-km", e.name,
          e.norad_id, orbit.apogee_alt_km));
    s.position.dp_km = *dp;
    *dp_source = fmt::format("{} km (SGP4 at epoch, table for apogee {:.0f} km), isotropic", *dp,
                             orbit.apogee_alt_km);
  }
  if (a.dp_age_h.has_value() != !a.dp_age_model.empty())
    throw host::InputError("--dp-age-h and --dp-age-model go together");
  if (a.dp_age_h) {
    if (!a.dp_rsw_km.empty())
      throw host::InputError(
          "--dp-age-h adds to an isotropic dP (the table or --dp-km), not to --dp-rsw-km");
    bool outside = false;
    const auto bands = host::load_dp_age_csv(a.dp_age_model);
    const host::DpAgeBand& b = host::dp_age_band(bands, orbit.apogee_alt_km, &outside);
    const double growth = b.growth_km(*a.dp_age_h);
    s.position.dp_km += growth;
    *dp_source +=
        fmt::format(" + {:.3f} km for element age {} h ({} band{}, {})", growth, *a.dp_age_h,
                    b.name, outside ? ", nearest: apogee outside every band" : "", a.dp_age_model);
  }
  s.clock = budget::ClockError{a.clock_ppm.value_or(0.0), a.since_sync_h.value_or(0.0), a.sync_ms};
  s.refraction = refraction_standard();
  s.refraction_residual_fraction = a.refraction_residual;
  s.step_az_deg = a.res_az_deg;
  s.step_el_deg = a.res_el_deg;
  s.interpolation_bound_deg = a.interp_deg;
  s.hold_interval_s = a.hold_ms / 1000.0;
  s.margin = a.margin;
  s.model_residual_deg = model_residual_deg(a, model_source);
  return s;
}

// What the outputs of a budget show, and the two outputs.
struct BudgetReport {
  const BudgetArgs& a;
  const Observer& obs;
  const ElementSet& e;
  const Pass& pass;
  const budget::BudgetSettings& s;
  const std::string& dp_source;
  const std::string& model_source;  // "" without a model term
  const std::vector<budget::Sample>& samples;
  const budget::Summary& sum;
  const budget::Sample& mx = samples[sum.max_rss_index];
  const budget::Sample& tca = sum.at_tca;
  const budget::Sample& lo = samples[sum.min_prediction_index];
  double clock_dt = budget::clock_error_s(s.clock);

  void print_json() const;
  void print_text() const;
};

void BudgetReport::print_json() const {
  nlohmann::ordered_json j;
  j["norad"] = e.norad_id;
  j["name"] = e.name;
  j["pass"] = {{"aos_utc", iso(pass.aos.t)},
               {"tca_utc", iso(pass.tca.t)},
               {"los_utc", iso(pass.los.t)},
               {"max_el_deg", pass.tca.el_geometric_deg},
               {"min_el_deg", a.min_el_deg}};
  j["settings"] = {{"dp", dp_source},
                   {"dp_km", s.position.dp_km},
                   {"clock_error_s", clock_dt},
                   {"refraction_residual_fraction", s.refraction_residual_fraction},
                   {"res_az_deg", s.step_az_deg},
                   {"res_el_deg", s.step_el_deg},
                   {"interp_deg", s.interpolation_bound_deg},
                   {"hold_ms", a.hold_ms},
                   {"margin", s.margin},
                   {"step_ms", a.step_ms}};
  if (!model_source.empty()) {
    j["settings"]["model_residual_deg"] = s.model_residual_deg;
    j["settings"]["model_residual_arcsec"] = s.model_residual_deg * 3600.0;
    j["settings"]["model"] = model_source;
  }
  nlohmann::ordered_json arr = nlohmann::ordered_json::array();
  for (const budget::Sample& x : samples) arr.push_back(sample_json(x));
  j["samples"] = std::move(arr);
  j["summary"] = {{"max_rss_deg", sum.max_rss_deg},
                  {"max_rss_utc", iso(mx.t)},
                  {"max_worst_deg", sum.max_worst_deg},
                  {"max_reference_az_deg", sum.max_reference_az_deg},
                  {"at_tca", sample_json(tca)},
                  {"beam_full_angle_deg", sum.max_beam_full_angle_deg},
                  {"beam_full_angle_mrad", sum.max_beam_full_angle_deg * kDegToRad * 1e3},
                  {"spot_diameter_km", sum.max_spot_diameter_km},
                  {"theta_mec_deg", sum.theta_mec_deg},
                  {"min_prediction_rss_deg", lo.prediction_rss_deg},
                  {"mec_ratio", sum.mec_ratio},
                  {"verdict", budget::to_string(sum.verdict)},
                  {"verdict_text", budget::explain(sum.verdict)}};
  const std::string text = j.dump(1) + "\n";
  if (std::fwrite(text.data(), 1, text.size(), stdout) != text.size())
    throw host::RuntimeError("cannot write to stdout");
  std::fprintf(stderr, "lazo: %s\n", obs.ut1_note().c_str());
}

void BudgetReport::print_text() const {
  use_big_stdout_buffer();
  std::string out;
  out += fmt::format("{} ({}): pass AOS {} / TCA {} (max el {:.2f} deg) / LOS {}, above {} deg\n",
                     e.name, e.norad_id, shown(pass.aos.t, 0), shown(pass.tca.t, 0),
                     pass.tca.el_geometric_deg, shown(pass.los.t, 0), a.min_el_deg);
  out += fmt::format(
      "dP {}; clock error {:.6g} s; refraction residual {:.0f} %; steps az {} / el {} deg; margin "
      "{}\n",
      dp_source, clock_dt, 100.0 * s.refraction_residual_fraction, s.step_az_deg, s.step_el_deg,
      s.margin);
  if (!model_source.empty() && s.model_residual_deg == 0)
    out += fmt::format("pointing model residual: {}\n", model_source);
  else if (!model_source.empty())
    out += fmt::format("pointing model residual {} deg ({}); in the RSS, {} x in the worst case\n",
                       f4(s.model_residual_deg), model_source, budget::kModelWorstFactor);
  if (a.table) {
    out +=
        "angles in deg; pos/clk/mech as on-sky RMS (az x cos el, el); ref = reference formula "
        "(whole dP per axis, az on the axis)\n";
    const std::size_t tw = output_zone().is_utc() ? 20 : 25;  // "...Z" or "...+02:00" (--tz)
    out += fmt::format(
        "{:<{}} {:>8} {:>7} {:>8} {:>7} {:>7} {:>8} {:>7} {:>7} {:>7} {:>7} {:>7} {:>7} {:>7}\n",
        output_zone().is_utc() ? "utc" : "local", tw, "az", "el", "range_km", "pos_az", "pos_el",
        "ref_az", "ref_el", "clock", "refr", "mech", "interp", "rss", "worst");
    for (const budget::Sample& x : samples) {
      out += fmt::format(
          "{:<{}} {:>8.3f} {:>7.3f} {:>8.1f} {:>7.4f} {:>7.4f} {:>8.4f} {:>7.4f} {:>7.4f} {:>7.4f} "
          "{:>7.4f} {:>7.4f} {:>7.4f} {:>7.4f}\n",
          shown(x.t, 0), tw, x.az_deg, x.el_deg, x.range_km, x.position.az_sky_deg,
          x.position.el_deg, x.reference.az_deg, x.reference.el_deg, x.clock_deg, x.refraction_deg,
          std::hypot(x.mech_rms.az_sky_deg, x.mech_rms.el_deg), x.sampling_deg, x.rss_deg,
          x.worst_deg);
    }
    out += "\n";
  }
  out += fmt::format("summary ({} samples every {} ms{})\n", sum.count, a.step_ms,
                     a.table ? "" : "; --table lists them");
  out += fmt::format(
      "  max RSS        {} deg at {} (el {:.2f}, range {:.1f} km); max worst case {} deg\n",
      f4(sum.max_rss_deg), shown(mx.t, 0), mx.el_deg, mx.range_km, f4(sum.max_worst_deg));
  out += fmt::format(
      "  at culmination {} (el {:.2f}, range {:.1f} km): position {} / {} deg (az x cos el / el), "
      "clock {}, refraction {}, "
      "mechanics {}, RSS {}, worst {}\n",
      shown(tca.t, 0), tca.el_deg, tca.range_km, f4(tca.position.az_sky_deg),
      f4(tca.position.el_deg), f4(tca.clock_deg), f4(tca.refraction_deg),
      f4(std::hypot(tca.mech_rms.az_sky_deg, tca.mech_rms.el_deg)), f4(tca.rss_deg),
      f4(tca.worst_deg));
  out += fmt::format(
      "  reference formula at culmination: az {} / el {} deg (max az over the pass {} deg)\n",
      f4(tca.reference.az_deg), f4(tca.reference.el_deg), f4(sum.max_reference_az_deg));
  out += fmt::format(
      "  beam needed    full angle {} deg ({:.3f} mrad) = 2 x {} x max RSS; spot diameter up to "
      "{:.2f} km at the satellite\n",
      f4(sum.max_beam_full_angle_deg), sum.max_beam_full_angle_deg * kDegToRad * 1e3, s.margin,
      sum.max_spot_diameter_km);
  out += fmt::format(
      "  theta_mec      {} deg vs smallest dtheta (position + clock RSS) {} deg at el {:.2f}: "
      "ratio {:.3f}, {}\n",
      sum.theta_mec_deg, f4(lo.prediction_rss_deg), lo.el_deg, sum.mec_ratio,
      budget::to_string(sum.verdict));
  out += fmt::format("  verdict        {}\n", budget::explain(sum.verdict));
  out += fmt::format("  {}\n", obs.ut1_note());
  if (std::fwrite(out.data(), 1, out.size(), stdout) != out.size())
    throw host::RuntimeError("cannot write to stdout");
}

int run(const BudgetArgs& a) {
  check_pass_choice(a.choice);
  if (a.dp_km && !a.dp_rsw_km.empty())
    throw host::InputError("give only one of --dp-km and --dp-rsw-km");
  if (a.table && a.format == "json")
    throw host::InputError(
        "--table goes with the text format: --format json always carries every sample "
        "(\"samples\")");
  if (a.clock_ppm.has_value() != a.since_sync_h.has_value())
    throw host::InputError("--clock-ppm and --since-sync-h go together");
  // Their ranges after the pair rule (a lone --clock-ppm is refused for its missing pair first).
  for (const auto& [option, v, range] :
       {std::tuple{"--clock-ppm", a.clock_ppm, Range{-1e4, 1e4}},
        std::tuple{"--since-sync-h", a.since_sync_h, Range{0, 24.0 * 366.0}}})
    if (v && !in_range(*v, range)) refuse_out_of_range(option, number_text(*v), range);
  if (!a.plot.empty()) (void)host::plot::format_for_path(a.plot);

  const Observer obs(a.observer);
  const Satellite sat = load_satellite(a.elements, a.sat, a.no_checksum, a.strict);
  const ElementSet& e = sat.elements;
  if (!a.mount.empty() && a.model_rms_arcsec)
    throw host::InputError("give only one of --mount and --model-rms-arcsec");
  std::string dp_source, model_source;
  const budget::BudgetSettings s = budget_settings(a, e, &dp_source, &model_source);

  PassSettings ps;
  ps.compute_lighting = false;
  Instant t_ref{};
  const Pass pass = select_pass(
      sat.prop, e, obs, ps,
      PassChoice{a.choice.pass_at, a.choice.next, a.choice.from, a.min_el_deg, &a.filter}, &t_ref);
  const StationFrame frame = obs.frame_at(t_ref);
  const double dut1 = obs.dut1_at(t_ref);

  const std::int64_t step_us = a.step_ms * 1000;
  const std::size_t n = budget::sample_count(pass.aos.t, pass.los.t, step_us);
  if (n > kMaxSamples)
    throw host::InputError(
        fmt::format("--step-ms {}: {} samples, more than {}", a.step_ms, n, kMaxSamples));
  std::vector<budget::Sample> samples(n);
  const auto r = budget::evaluate_pass(sat.prop, frame, dut1, pass.aos.t, pass.los.t, step_us,
                                       pass.tca.t, s, samples.data(), samples.size());
  if (!r) {
    if (r.error() == budget::BudgetError::kPropagation)
      throw host::InputError(
          fmt::format("{} ({}): SGP4 fails inside the pass", e.name, e.norad_id));
    throw host::InputError(fmt::format("budget: {}", budget::to_string(r.error())));
  }
  const budget::Summary& sum = *r;
  if (!a.plot.empty()) {
    const std::string title =
        fmt::format("{} ({}) over {}: pass {} .. {}, max el {:.1f} deg; dP {}", e.name, e.norad_id,
                    obs.station().name, shown(pass.aos.t, 0), shown(pass.los.t, 0),
                    pass.tca.el_geometric_deg, dp_source);
    host::plot::render_file(
        host::budget_figure(samples.data(), sum.count, sum.theta_mec_deg, title,
                            s.position.model == budget::PositionModel::kIsotropic ? s.position.dp_km
                                                                                  : 0.0),
        a.plot);
  }

  const BudgetReport report{a, obs, e, pass, s, dp_source, model_source, samples, sum};
  if (a.format == "json") report.print_json();
  else report.print_text();
  return 0;
}

}  // namespace

Command add_budget(CLI::App& app) {
  auto a = std::make_shared<BudgetArgs>();
  CLI::App* sub = app.add_subcommand("budget",
                                     "Pointing error budget of one pass, term by term over time");
  add_satellite_options(sub, a->elements, a->sat, true);
  add_pass_choice_options(sub, a->choice, "The first pass that rises after --from");
  add_number(sub, "--min-el", a->min_el_deg,
             "Budget the part of the pass above this elevation, deg (default 0)", Range{-5, 89});
  add_filter_options(sub, a->filter, false);
  add_number(sub, "--dp-km", a->dp_km,
             "Position error, km, isotropic 3-D RMS (default: the SGP4 table by apogee)",
             Range{0, 10000});
  sub->add_option("--dp-rsw-km", a->dp_rsw_km, "Position error as RADIAL,ALONG,CROSS RMS km");
  sub->add_option("--clock-ppm", a->clock_ppm, "Clock drift, ppm (with --since-sync-h)");
  sub->add_option("--since-sync-h", a->since_sync_h, "Hours since the clock was set");
  add_number(sub, "--sync-ms", a->sync_ms, "Error of the clock setting, ms", Range{-1e6, 1e6});
  add_number(sub, "--res-az-deg", a->res_az_deg, "Azimuth step, deg (default 0.05625)",
             Range{0, 90});
  add_number(sub, "--res-el-deg", a->res_el_deg, "Elevation step, deg (default 0.05625)",
             Range{0, 90});
  add_number(sub, "--refraction-residual", a->refraction_residual,
             "Refraction left after correction, fraction (default 0.1)", Range{0, 1});
  add_number(sub, "--interp-deg", a->interp_deg, "Interpolation error bound, deg (default 0)",
             Range{0, 90});
  add_number(sub, "--hold-ms", a->hold_ms,
             "The mount holds each point this long: adds rate x hold (default 0)", Range{0, 60000});
  add_number(sub, "--margin", a->margin, "Beam half-angle = margin x RSS (default 2)",
             Range{1, 100});
  sub->add_option("--mount", a->mount,
                  "Add the residual of this mount's pointing model ([mount.NAME.model] "
                  "rms_arcsec; a name from --config or a TOML file)");
  add_number(sub, "--model-rms-arcsec", a->model_rms_arcsec,
             "Add a pointing-model residual of this RMS on the sky, arcsec", Range{0, 36000});
  add_number(sub, "--step-ms", a->step_ms, "Sampling step of the budget, ms (default 1000)",
             Range{1, 60000, false, false, "", kWholeMillisecondsMessage});
  sub->add_option("--format", a->format, "table or json")->check(CLI::IsMember({"table", "json"}));
  sub->add_flag(
      "--table", a->table,
      "Also print every sample's terms before the summary (text format; JSON always has them)");
  sub->add_option(
      "--plot", a->plot,
      "Also draw the budget vs elevation (reference figure 2.6 style; .png, .svg or .pdf)");
  add_element_file_flags(sub, a->no_checksum, a->strict);
  add_number(sub, "--dp-age-h", a->dp_age_h,
             "Element age at the pass, hours: adds the band's dP(age) growth k|age|^p to dP",
             Range{-24.0 * 366, 24.0 * 366});
  sub->add_option("--dp-age-model", a->dp_age_model,
                  "dP(age) bands (data/dp-age.csv, from make accuracy)");
  add_observer_options(sub, a->observer, false);
  return {sub, [a] { return run(*a); }};
}

}  // namespace lazo::cli
