// lazo tle FILE [--sat SEL] [--format table|json] [--at T|now] [--no-checksum]
// Parses, validates and shows element sets: epoch (UTC), age, derived orbit.
#include <fmt/format.h>

#include <cmath>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli.hpp"
#include "lazo/host/app/satellite.hpp"
#include "lazo/host/io/elements_io.hpp"
#include "lazo/host/io/errors.hpp"
#include "lazo/sgp4/sgp4.hpp"
#include "options.hpp"

namespace lazo::cli {
namespace {

struct TleArgs {
  std::string file;
  std::string sat;
  std::string format = "table";
  std::string at = "now";
  bool no_checksum = false;
};

const char* regime_name(const ElementSet& e) {
  auto p = sgp4::Propagator::create(e);
  if (!p) return "invalid";
  if (p->regime() == sgp4::Regime::kNearEarth) return "near-earth";
  switch (p->resonance()) {
    case sgp4::Resonance::kOneDay: return "deep-space 24h";
    case sgp4::Resonance::kHalfDay: return "deep-space 12h";
    case sgp4::Resonance::kNone: break;
  }
  return "deep-space";
}

int run(const TleArgs& a) {
  const std::vector<ElementSet> sets = read_element_file(a.file, a.no_checksum);
  std::vector<const ElementSet*> shown;
  if (a.sat.empty()) {
    for (const ElementSet& e : sets) shown.push_back(&e);
  } else {
    shown = host::select_all(sets, a.sat);
  }
  const Instant at = parse_time_arg("--at", a.at);

  if (a.format == "json") {
    nlohmann::ordered_json out = nlohmann::ordered_json::array();
    for (const ElementSet* e : shown) {
      const DerivedOrbit d = derive_orbit(*e);
      nlohmann::ordered_json j;
      j["norad"] = e->norad_id;
      j["name"] = e->name;
      j["intl_designator"] = e->intl_designator;
      j["classification"] = std::string(1, e->classification);
      j["epoch_utc"] = iso(e->epoch, 6);
      j["age_s"] = static_cast<double>(at - e->epoch) / 1e6;
      j["mean_motion_rev_day"] = e->mean_motion_rev_day;
      j["eccentricity"] = e->eccentricity;
      j["inclination_deg"] = e->inclination_deg;
      j["raan_deg"] = e->raan_deg;
      j["arg_perigee_deg"] = e->arg_perigee_deg;
      j["mean_anomaly_deg"] = e->mean_anomaly_deg;
      j["mean_motion_dot_rev_day2"] = e->mean_motion_dot_rev_day2;
      j["mean_motion_ddot_rev_day3"] = e->mean_motion_ddot_rev_day3;
      j["bstar_per_earth_radii"] = e->bstar_per_earth_radii;
      j["element_set_no"] = e->element_set_no;
      j["rev_at_epoch"] = e->rev_at_epoch;
      j["period_min"] = d.period_min;
      j["semi_major_axis_km"] = d.semi_major_axis_km;
      j["perigee_alt_km"] = d.perigee_alt_km;
      j["apogee_alt_km"] = d.apogee_alt_km;
      j["regime"] = regime_name(*e);
      out.push_back(std::move(j));
    }
    fmt::print("{}\n", out.dump(2));
    return 0;
  }

  const std::size_t tw = cli::output_zone().is_utc() ? 24 : 29;  // "...Z" or "...+02:00" (--tz)
  fmt::print("{:>9}  {:<24}  {:<{}}  {:>14}  {:>8}  {:>9}  {:>9}  {:>9}  {:>9}  {}\n", "norad",
             "name", cli::time_heading("epoch"), tw, "age", "incl_deg", "ecc", "period_min",
             "perigee_km", "apogee_km", "regime");
  for (const ElementSet* e : shown) {
    const DerivedOrbit d = derive_orbit(*e);
    fmt::print(
        "{:>9}  {:<24}  {:<{}}  {:>14}  {:>8.4f}  {:>9.7f}  {:>9.2f}  {:>9.1f}  {:>9.1f}  {}\n",
        e->norad_id, std::string(e->name).substr(0, 24), cli::shown(e->epoch, 3), tw,
        format_age(at - e->epoch), e->inclination_deg, e->eccentricity, d.period_min,
        d.perigee_alt_km, d.apogee_alt_km, regime_name(*e));
  }
  if (a.at == "now") fmt::print("age relative to now ({})\n", cli::shown(at, 0));
  else fmt::print("age relative to {}\n", cli::shown(at, 3));
  return 0;
}

}  // namespace

Command add_tle(CLI::App& app) {
  auto args = std::make_shared<TleArgs>();
  CLI::App* sub = app.add_subcommand("tle", "Parse, validate and show element sets (TLE or OMM)");
  sub->add_option("file", args->file, "Element file (TLE, OMM CSV/JSON/XML)")->required();
  sub->add_option("--sat", args->sat, "NORAD id or name (unique substring) to show");
  sub->add_option("--format", args->format, "table or json")
      ->check(CLI::IsMember({"table", "json"}));
  sub->add_option(
      "--at", args->at,
      "Reference instant for the age (ISO-8601 with Z or an offset, now, -2d, ...; default now)");
  sub->add_flag("--no-checksum", args->no_checksum, "Accept TLE lines with wrong checksums");
  return {sub, [args] { return run(*args); }};
}

}  // namespace lazo::cli
