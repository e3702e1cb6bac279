// lazo's TOML configuration: named stations (and, as lazo grows, mounts and defaults).
//   [station.unsam]
//   latitude = -34.587353     # geodetic, deg, north positive
//   longitude = -58.520116    # deg, east positive
//   height_m = 25             # above the WGS-84 ellipsoid
//   pressure_hpa = 1013       # optional, for --refraction station
//   temperature_c = 15        # optional
//   [elements]                # element age limits at the requested times (docs/passes.md)
//   soft_age_days_leo = 3     # past it: a warning with the expected error
//   soft_age_days_deep = 14   # deep space: period >= 225 min
//   hard_age_days_leo = 30    # past it: refused unless --allow-old-elements
//   hard_age_days_deep = 90
//   [magnitude]               # standard magnitudes by NORAD number (docs/passes.md)
//   25544 = -1.8
//   [defaults]                # what a command uses when its option is not given (docs/passes.md)
//   station = "unsam"         # --station: a [station.X] name or "LAT,LON[,ALT_M]"
//   satellites = ["ISS", 25544]  # --sat: favourites, NORAD ids or names
//   elements = "active.tle"   # --elements: a file (relative: to this file's directory) or
//   celestrak:GROUP min_el = 10               # --min-el, deg (-5..89) tz = "Europe/Madrid"      #
//   output time zone: UTC (default), local or an IANA name (--tz)
// Default file: $XDG_CONFIG_HOME/lazo/lazo.toml, else $HOME/.config/lazo/lazo.toml.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "lazo/sky/frames.hpp"

namespace lazo::host {

struct StationConfig {
  std::string name;  // "unsam", or the text of a LAT,LON[,ALT_M] spec
  Geodetic geodetic;
  std::optional<double> pressure_hpa;
  std::optional<double> temperature_c;
};

// How old elements may be at the times a command computes (|t - epoch|), in days.
struct ElementAgeLimits {
  double soft_leo_days = 3;
  double soft_deep_days = 14;
  double hard_leo_days = 30;
  double hard_deep_days = 90;
};

// [defaults]: the values of --station, --sat, --elements and --min-el when the command line
// does not give them (host/cli/config_defaults.hpp applies them).
struct Defaults {
  std::optional<std::string> station;   // a station name of the config or "LAT,LON[,ALT_M]"
  std::vector<std::string> satellites;  // favourites: selectors (NORAD id or name), none = empty
  std::optional<std::string>
      elements;  // a path (made relative to the config's directory) or celestrak:GROUP
  std::optional<double> min_el;   // deg
  std::optional<std::string> tz;  // --tz: "UTC", "local" or a zone of the system database
};

struct Config {
  std::filesystem::path source;  // empty when no file was read
  std::map<std::string, StationConfig> stations;
  ElementAgeLimits element_age;
  // [magnitude]: standard magnitudes (1000 km, phase 90 deg) by NORAD number, e.g. 25544 = -1.8
  std::map<std::uint32_t, double> standard_magnitudes;
  Defaults defaults;
};

// The default path (which need not exist).
std::filesystem::path default_config_path();
// explicit_path given: it must exist and parse (InputError otherwise). Not given: the default
// file if it exists, else an empty Config.
Config load_config(const std::optional<std::filesystem::path>& explicit_path);
// display_name names the file in messages; a relative [defaults] elements path is taken as
// relative to its directory.
Config parse_config(std::string_view toml_text, const std::string& display_name);

// "LAT,LON[,ALT_M]" (degrees, east-positive longitude, metres) or a station name from the
// config. Latitude must be within -90..90, longitude within -180..360, height -11..100 km.
// InputError names the option and the problem.
StationConfig resolve_station(const std::string& spec, const Config& config,
                              const std::string& option = "--station");

}  // namespace lazo::host
