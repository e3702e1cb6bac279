// lazo tle-age FILE... [--sat SEL] [--max-age-h H] [--bins E1,E2,...] [--csv FILE]
//               [--pairs-csv FILE] [--plot FILE] [--format table|json]
// Element-set age statistics over histories of element sets (host/tle_age.hpp): every set
// propagated to the epochs of the others of the same object, differences in radial/along/cross
// by age bin, and the dP(age) fit; with the reference design's measurement for comparison.
// --plot draws the pairs, the bins' median and 90 % and the fit (tle_age_figure). The output
// files are written all or none (AtomicOutputs).
#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "atomic_outputs.hpp"
#include "cli.hpp"
#include "lazo/host/app/plot_figures.hpp"
#include "lazo/host/app/tle_age.hpp"
#include "lazo/host/io/elements_io.hpp"
#include "lazo/host/io/ephemeris.hpp"
#include "lazo/host/io/errors.hpp"
#include "lazo/host/plot/plot.hpp"

namespace lazo::cli {
namespace {

// --max-age-h and --truth-hours: up to ten years, in hours.
constexpr Range kTenYearsOfHours{0, 24 * 3650, true, false, "", "{0}: must be in (0, 87600]"};

struct AgeArgs {
  std::vector<std::string> files;
  std::string sat;
  double max_age_h = 720;
  std::string bins;
  std::string csv;
  std::string pairs_csv;
  std::string plot;
  std::string format = "table";
  std::string truth;
  double truth_hours = 24;
  double truth_step_min = 10;
};

// The reference design's measurement (~500 km smallsat): dP at -2 / 6 / 40 h.
constexpr double kRefAge[3] = {-2, 6, 40};
constexpr double kRefDp[3] = {2.25, 3.03, 8.1};
constexpr double kRefHalfWidth[3] = {1, 1, 4};

std::vector<double> parse_edges(const std::string& text) {
  std::vector<double> e;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t end = std::min(text.find(',', start), text.size());
    double v = 0;
    const auto [p, ec] = std::from_chars(text.data() + start, text.data() + end, v);
    if (ec != std::errc() || p != text.data() + end || !std::isfinite(v))
      throw host::InputError(
          fmt::format("--bins: expected comma-separated hours, got \"{}\"", text));
    if (!e.empty() && v <= e.back()) throw host::InputError("--bins: edges must increase");
    e.push_back(v);
    start = end + 1;
  }
  if (e.size() < 2) throw host::InputError("--bins: at least two edges");
  return e;
}

// What tle-age computes: the pairs of every object's history (against each other or the
// ephemeris), their bins, the fitted dP(age) model and the reference design's ages.
struct AgeResult {
  std::vector<double> edges;
  std::vector<std::vector<ElementSet>> files;
  std::vector<host::AgePair> pairs;
  std::size_t failed = 0, sets_used = 0, selected = 0;
  std::map<std::uint32_t, std::string> objects;
  std::optional<host::Ephemeris> eph;
  std::optional<host::EphemerisInterpolator> ip;
  std::vector<host::AgeBin> bins;
  host::DpAgeModel model;
  double ours[3];
  std::size_t ours_n[3];
  std::string names;
};

void check_outputs(const AgeArgs& a) {
  if (!a.plot.empty()) {
    if (a.plot == a.csv || a.plot == a.pairs_csv)
      throw host::InputError("--plot names the same file as --csv or --pairs-csv");
    (void)host::plot::format_for_path(a.plot);  // a bad extension fails before the work
  }
  if (!a.csv.empty() && a.csv == a.pairs_csv)
    throw host::InputError("--pairs-csv names the same file as --csv");
}

void collect_pairs(const AgeArgs& a, AgeResult& r) {
  for (const std::string& f : a.files) r.files.push_back(host::read_elements(f));
  if (!a.truth.empty()) {
    r.eph.emplace(host::read_ephemeris(a.truth));
    r.ip.emplace(*r.eph);
  }
  for (const auto& sets : r.files) {
    std::vector<const ElementSet*> chosen;
    if (!a.sat.empty()) {
      chosen = host::select_all(sets, a.sat);
      r.selected += chosen.size();
    } else {
      for (const ElementSet& e : sets) chosen.push_back(&e);
    }
    std::map<std::uint32_t, std::vector<const ElementSet*>> by_id;
    for (const ElementSet* e : chosen) by_id[e->norad_id].push_back(e);
    for (const auto& [id, hist] : by_id) {
      std::size_t bad = 0;
      const auto p = r.ip ? host::truth_pairs(hist, *r.ip, r.eph->start(),
                                              std::min(r.eph->stop(),
                                                       r.eph->start() + static_cast<std::int64_t>(
                                                                            a.truth_hours * 3.6e9)),
                                              static_cast<std::int64_t>(a.truth_step_min * 6e7),
                                              a.max_age_h, &bad)
                          : host::age_pairs(hist, a.max_age_h, &bad);
      r.pairs.insert(r.pairs.end(), p.begin(), p.end());
      r.failed += bad;
      r.sets_used += hist.size();
      r.objects[id] = hist.front()->name;
    }
  }
  if (!a.sat.empty() && r.selected == 0)
    throw host::InputError(fmt::format("--sat {}: no element set of the files matches", a.sat));
  if (r.pairs.empty())
    throw host::InputError(
        "no pair of element sets of one object within --max-age-h (a history needs >= 2 sets with "
        "different epochs)");
}

void fit(AgeResult& r) {
  r.bins = host::age_bins(r.pairs, r.edges);
  r.model = host::fit_dp_age(r.bins);
  for (int k = 0; k < 3; ++k)
    r.ours[k] = host::median_near(r.pairs, kRefAge[k], kRefHalfWidth[k], &r.ours_n[k]);

  for (const auto& [id, n] : r.objects)
    r.names += fmt::format("{}{} ({})", r.names.empty() ? "" : ", ", n, id);
}

void write_files(const AgeArgs& a, const AgeResult& r) {
  AtomicOutputs outs;
  if (!a.csv.empty()) {
    std::string c =
        "lo_h,hi_h,count,median_age_h,median_km,p68_km,p95_km,median_radial_km,median_along_km,"
        "median_cross_km\n";
    for (const auto& b : r.bins)
      c += fmt::format("{},{},{},{:.3f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f}\n", b.lo_h,
                       b.hi_h, b.count, b.median_age_h, b.median_km, b.p68_km, b.p95_km,
                       b.median_radial_km, b.median_along_km, b.median_cross_km);
    outs.add(a.csv, c);
  }
  if (!a.pairs_csv.empty()) {
    std::string c = "from_epoch,to_epoch,age_h,radial_km,along_km,cross_km,total_km\n";
    for (const auto& p : r.pairs)
      c += fmt::format("{},{},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f}\n", iso(p.from_epoch, 3),
                       iso(p.to_epoch, 3), p.age_h, p.radial_km, p.along_km, p.cross_km,
                       p.total_km);
    outs.add(a.pairs_csv, c);
  }
  if (!a.plot.empty()) {
    const std::string who = r.objects.size() <= 2
                                ? r.names
                                : fmt::format("{} objects ({} ...)", r.objects.size(),
                                              r.objects.begin()->second);
    const std::string title = fmt::format(
        "Element-set age: {}, {} sets, {} pairs, {}", who, r.sets_used, r.pairs.size(),
        r.eph ? "SGP4 vs the ephemeris " + std::string(std::filesystem::path(a.truth).filename())
              : "SGP4 from each set vs the others at their epochs");
    const std::vector<std::uint8_t> bytes = host::plot::render_bytes(
        host::tle_age_figure(r.pairs, r.bins, r.model, title), host::plot::format_for_path(a.plot));
    outs.add(a.plot, bytes.data(), bytes.size());
  }
  outs.commit();
}

void print_json(const AgeResult& r) {
  nlohmann::ordered_json j;
  j["objects"] = r.names;
  j["element_sets"] = r.sets_used;
  j["pairs"] = r.pairs.size();
  j["failed"] = r.failed;
  nlohmann::ordered_json jb = nlohmann::ordered_json::array();
  for (const auto& b : r.bins)
    jb.push_back({{"lo_h", b.lo_h},
                  {"hi_h", b.hi_h},
                  {"count", b.count},
                  {"median_age_h", b.median_age_h},
                  {"median_km", b.median_km},
                  {"p68_km", b.p68_km},
                  {"p95_km", b.p95_km},
                  {"median_radial_km", b.median_radial_km},
                  {"median_along_km", b.median_along_km},
                  {"median_cross_km", b.median_cross_km}});
  j["bins"] = jb;
  j["model"] = {{"dp0_km", r.model.dp0_km},
                {"k_km", r.model.k_km},
                {"p", r.model.p},
                {"rms_log", r.model.rms_log},
                {"bins", r.model.bins}};
  nlohmann::ordered_json ref = nlohmann::ordered_json::array();
  for (int k = 0; k < 3; ++k)
    ref.push_back({{"age_h", kRefAge[k]},
                   {"reference_km", kRefDp[k]},
                   {"median_km", r.ours[k]},
                   {"pairs", r.ours_n[k]},
                   {"model_km", r.model.at(kRefAge[k])}});
  j["reference_design"] = ref;
  const std::string t = j.dump(1) + "\n";
  std::fwrite(t.data(), 1, t.size(), stdout);
}

void print_text(const AgeArgs& a, const AgeResult& r) {
  std::string o =
      fmt::format("{} element sets of {}; {} pairs within {} h ({} propagations failed)\n",
                  r.sets_used, r.names, r.pairs.size(), a.max_age_h, r.failed);
  if (r.eph)
    o += fmt::format(
        "truth: {} ({}, {} .. first {} h, every {} min), rotated EME2000 -> TEME\nage: truth "
        "instant minus the set's epoch; km\n",
        a.truth, r.eph->format, iso(r.eph->start(), 0), a.truth_hours, a.truth_step_min);
  else
    o += "age: epoch of the reference set minus epoch of the propagated one (negative: propagated "
         "backwards); km\n";
  o += fmt::format("{:>8} {:>8} {:>6} {:>8} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9}\n", "from_h",
                   "to_h", "pairs", "age_h", "median", "p68", "p95", "radial", "along", "cross");
  for (const auto& b : r.bins) {
    if (b.count == 0) continue;
    o += fmt::format(
        "{:>8g} {:>8g} {:>6} {:>8.2f} {:>9.3f} {:>9.3f} {:>9.3f} {:>9.3f} {:>9.3f} {:>9.3f}\n",
        b.lo_h, b.hi_h, b.count, b.median_age_h, b.median_km, b.p68_km, b.p95_km,
        b.median_radial_km, b.median_along_km, b.median_cross_km);
  }
  o += fmt::format(
      "model       dP(age) = {:.3f} km + {:.4g} km x |age_h|^{:.2f}  (fit to {} bin medians, rms "
      "{:.2f} in ln)\n",
      r.model.dp0_km, r.model.k_km, r.model.p, r.model.bins, r.model.rms_log);
  o += "reference   the design's ~500 km smallsat: age_h  reference_km  ours_median_km (pairs)  "
       "model_km\n";
  for (int k = 0; k < 3; ++k)
    o += fmt::format("            {:>6g} {:>13.2f} {:>15.3f} ({:>5}) {:>9.3f}\n", kRefAge[k],
                     kRefDp[k], r.ours[k], r.ours_n[k], r.model.at(kRefAge[k]));
  if (!a.plot.empty()) o += fmt::format("plot        {}\n", a.plot);
  if (std::fwrite(o.data(), 1, o.size(), stdout) != o.size())
    throw host::RuntimeError("cannot write to stdout");
}

int run(const AgeArgs& a) {
  AgeResult r;
  r.edges = a.bins.empty() ? host::default_age_edges_h() : parse_edges(a.bins);
  check_outputs(a);
  collect_pairs(a, r);
  fit(r);
  write_files(a, r);
  if (a.format == "json") print_json(r);
  else print_text(a, r);
  return 0;
}

}  // namespace

Command add_tle_age(CLI::App& app) {
  auto a = std::make_shared<AgeArgs>();
  CLI::App* sub = app.add_subcommand(
      "tle-age",
      "Element-set age: SGP4 from each set vs the others of the same object, by age; dP(age) fit");
  sub->add_option("FILES", a->files, "Element files holding histories (TLE, OMM CSV/JSON/XML)")
      ->required();
  sub->add_option("--sat", a->sat, "Only this satellite (NORAD id or name) of each file");
  add_number(sub, "--max-age-h", a->max_age_h, "Largest |age| paired, hours (default 720)",
             kTenYearsOfHours);
  sub->add_option("--bins", a->bins,
                  "Age bin edges, hours, comma-separated (default -168,...,720)");
  sub->add_option("--csv", a->csv, "Write the bins as CSV");
  sub->add_option("--pairs-csv", a->pairs_csv, "Write every pair as CSV");
  sub->add_option(
      "--plot", a->plot,
      "Plot the differences against age, the bins' median and 90 %, the fit (.png, .svg or .pdf)");
  sub->add_option("--truth", a->truth,
                  "Compare with this ephemeris (OEM/MEME) instead of the other element sets");
  add_number(sub, "--truth-hours", a->truth_hours,
             "Use the first H hours of the ephemeris (default 24: they are predictions)",
             kTenYearsOfHours);
  add_number(sub, "--truth-step-min", a->truth_step_min,
             "Sample the ephemeris every M minutes (default 10)",
             Range{0.01, 1440, false, false, "", "{0}: must be in [{2}, {3}]"});
  sub->add_option("--format", a->format, "table or json")->check(CLI::IsMember({"table", "json"}));
  return {sub, [a] { return run(*a); }};
}

}  // namespace lazo::cli
