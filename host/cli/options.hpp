// The options every command shares, defined once: the station and Earth orientation
// (add_observer_options), the element file and --sat (add_satellite_options), the pass
// filters (add_filter_options) and the choice of one pass (add_pass_choice_options). They fill
// the argument structs of host/app.
#pragma once

#include <CLI/CLI.hpp>

#include <string>

#include "cli.hpp"
#include "config_defaults.hpp"
#include "lazo/host/app/observer.hpp"
#include "lazo/host/app/pass_select.hpp"
#include "lazo/host/app/satellite.hpp"

namespace lazo::cli {

// --station, --config, --dut1, --eop, --allow-old-elements (and --refraction when asked).
void add_observer_options(CLI::App* sub, ObserverArgs& args, bool with_refraction);

// --elements FILE (needed: from the command line or [defaults] elements) and --sat SEL (needed
// when sat_required; kOne: one satellite, the favourites when they are one; kSeveral: "a,b" and
// repeated --sat, joined by newlines in `sat`, split by split_selectors; the favourites unless
// --all, which must be added before). config_defaults.hpp applies the config.
void add_satellite_options(CLI::App* sub, std::string& elements, std::string& sat,
                           bool sat_required, SatCount count = SatCount::kOne);

// --min-el (when with_min_el: the commands of one pass have their own), --dark, --sunlit,
// --eclipsed, --visible, --twilight.
void add_filter_options(CLI::App* sub, FilterArgs& a, bool with_min_el = true);

// --pass-at T | --next [--from T]: which pass, into the choice's pass_at, next and from;
// next_help: what --next means to the command.
void add_pass_choice_options(CLI::App* sub, PassChoice& c, const char* next_help);
// Exactly one of --pass-at and --next, --from only with --next (InputError: exit 2).
void check_pass_choice(const PassChoice& c);

// --no-checksum and --strict: how an element file is read (read_element_file).
void add_element_file_flags(CLI::App* sub, bool& no_checksum, bool& strict);

}  // namespace lazo::cli
