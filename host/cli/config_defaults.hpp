// The config's [defaults] (lazo/host/io/config.hpp) as the values of options the command line left
// out, for every command in one place. After CLI11 has parsed a sub-command and before it runs,
// main.cpp calls apply_config_defaults: each of these options the sub-command has and the user
// did not give takes the config's value, as if typed:
//   --station   [defaults] station
//   --elements  [defaults] elements
//   --min-el    [defaults] min_el
//   --sat       [defaults] satellites (only where a command asked for it, below)
// An option the command registered as needed (add_observer_options: --station;
// add_satellite_options: --elements, a required --sat) and still without a value is refused in
// one line naming both the option and the config key:
//   no station: give --station or set [defaults] station in ~/.config/lazo/lazo.toml
// The config file is --config when the command has it and it was given, else the default file
// (config.hpp); it is read only when an option is missing.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <string>
#include <vector>

namespace lazo::cli {

// What --sat of a command takes.
enum class SatCount {
  kOne,      // one satellite (look, plan, budget, track, upload): several are refused
  kSeveral,  // passes, next: --sat a,b and repeated --sat, each selector must match
};

// `option` ("--station", "--elements") must have a value when the command runs.
void need_option(CLI::App* sub, const std::string& option);
// How --sat of sub takes the favourites: kOne uses them when the config lists exactly one and
// `required`; kSeveral uses them all unless `all_flag` (e.g. "--all") was given; `required`:
// no --sat, no favourites (and no all_flag) is refused.
void satellite_defaults(CLI::App* sub, SatCount count, bool required,
                        const std::string& all_flag = {});
// Defaults apply to sub only when `when()` holds after parsing (upload: in elements mode).
void defaults_when(CLI::App* sub, std::function<bool()> when);

// Forgets every registration and origin above (run.hpp: a new command line in the same process).
void forget_config_defaults();

// Fills sub's missing options from the config and checks the needed ones (InputError).
void apply_config_defaults(CLI::App& sub);

// The selectors of a --sat value: "iss,25544" and repeated --sat (joined by CLI11) split at
// commas and newlines, blanks trimmed; an empty one is an InputError.
std::vector<std::string> split_selectors(const std::string& sat);
// Where the value of `option` came from when the config gave it ("[defaults] satellites in
// FILE"), else empty: for messages.
std::string config_origin(const std::string& option);

}  // namespace lazo::cli
