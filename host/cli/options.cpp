#include "options.hpp"

#include "lazo/host/io/errors.hpp"

namespace lazo::cli {

// --dark and --twilight: a Sun elevation, deg.
constexpr Range kSunElevationRange{-90, 90, false, false, " deg"};

void add_observer_options(CLI::App* sub, ObserverArgs& a, bool with_refraction) {
  sub->add_option("--station", a.station,
                  "LAT,LON[,ALT_M] (deg, east positive, m above WGS-84) or a name from the config "
                  "(default: [defaults] station)");
  need_option(sub, "--station");
  sub->add_option("--config", a.config, "TOML config (default $XDG_CONFIG_HOME/lazo/lazo.toml)");
  auto* dut1 = sub->add_option(
      "--dut1", a.dut1_s,
      "UT1-UTC in seconds (|dUT1| < 0.9 s)");  // range: Observer (upload has its own --dut1)
  auto* eop = sub->add_option("--eop", a.eop, "IERS finals2000A file for UT1-UTC and polar motion");
  dut1->excludes(eop);
  sub->add_flag("--allow-old-elements", a.allow_old_elements,
                "Compute from elements past the age limit (config [elements]; default 30 d LEO, 90 "
                "d deep space)");
  if (with_refraction) {
    sub->add_option("--refraction", a.refraction,
                    "none (geometric), standard (1010 hPa, 10 C), station (the config's "
                    "pressure/temperature) or P_HPA,T_C");
  }
}

void add_satellite_options(CLI::App* sub, std::string& elements, std::string& sat,
                           bool sat_required, SatCount count) {
  sub->add_option(
      "--elements", elements,
      "Element file (TLE, OMM CSV/JSON/XML) or celestrak:GROUP (default: [defaults] elements)");
  need_option(sub, "--elements");
  // Repeated --sat is joined ("a\nb"): one-satellite commands refuse it in one line, passes and
  // next take every selector (config_defaults.hpp).
  sub->add_option("--sat", sat,
                  count == SatCount::kSeveral
                      ? "NORAD ids or names: --sat a,b or repeated (default: [defaults] satellites)"
                      : "NORAD id or name (default: [defaults] satellites when it lists one)")
      ->multi_option_policy(CLI::MultiOptionPolicy::Join);
  satellite_defaults(sub, count, sat_required);
}

void add_filter_options(CLI::App* sub, FilterArgs& a, bool with_min_el) {
  if (with_min_el)
    add_min_el_option(sub, a.min_el_deg,
                      "Minimum elevation in degrees (geometric unless --refraction)");
  add_number(
      sub, "--dark", a.dark_sun_el_deg,
      "Keep passes with the station's Sun at or below this elevation at TCA (e.g. -6, -12, -18)",
      kSunElevationRange);
  auto* s = sub->add_flag(
      "--sunlit", a.sunlit,
      "Keep passes in which the satellite is sunlit at some time above the threshold");
  auto* e = sub->add_flag(
      "--eclipsed", a.eclipsed,
      "Keep passes in which the satellite is in Earth's shadow at some time above the threshold");
  s->excludes(e);
  sub->add_flag("--visible", a.visible,
                "Keep passes with a visible interval: above the threshold, sunlit, station's Sun "
                "below --twilight");
  add_number(sub, "--twilight", a.twilight_deg,
             "Sun elevation limit of the visible interval, deg (default: --dark if given, else -6)",
             kSunElevationRange);
}

void add_pass_choice_options(CLI::App* sub, PassChoice& c, const char* next_help) {
  sub->add_option("--pass-at", c.pass_at,
                  "The pass in progress at T, or the first after T (ISO-8601 with Z or an offset, "
                  "now, +2h, tomorrow, ...)");
  sub->add_flag("--next", c.next, next_help);
  sub->add_option("--from", c.from, "With --next: search from here (default now)");
}

void check_pass_choice(const PassChoice& c) {
  if (c.pass_at.empty() == !c.next)
    throw host::InputError("give exactly one of --pass-at T and --next");
  if (!c.next && !c.from.empty()) throw host::InputError("--from goes with --next, not --pass-at");
}

void add_element_file_flags(CLI::App* sub, bool& no_checksum, bool& strict) {
  sub->add_flag("--no-checksum", no_checksum, "Accept TLE lines with wrong checksums");
  sub->add_flag("--strict", strict,
                "Refuse the whole element file when one set in it is malformed (default: skip it "
                "with a warning)");
}

}  // namespace lazo::cli
