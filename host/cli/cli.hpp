// The lazo command line: one CLI11 sub-command per file (cmd_*.cpp), registered in main.cpp.
// Every command reports bad usage or input as one line on stderr and exit 2, runtime failures
// with exit 1 (see lazo/host/io/errors.hpp).
#pragma once

#include <CLI/CLI.hpp>

#include <cstdint>
#include <cstdio>
#include <functional>
#include <string>

#include "lazo/host/io/time_text.hpp"
#include "lazo/time/instant.hpp"

namespace lazo::cli {

// A registered sub-command and what runs it once parsed (returns the exit code).
struct Command {
  CLI::App* app;
  std::function<int()> run;
};

Command add_tle(CLI::App& app);
Command add_propagate(CLI::App& app);
Command add_look(CLI::App& app);
Command add_passes(CLI::App& app);
Command add_next(CLI::App& app);
Command add_plan(CLI::App& app);
Command add_plan_info(CLI::App& app);
Command add_budget(CLI::App& app);
Command add_simulate(CLI::App& app);
Command add_tle_age(CLI::App& app);
Command add_upload(CLI::App& app);
Command add_board(CLI::App& app);
Command add_fetch(CLI::App& app);
Command add_track(CLI::App& app);

// ---- Shared argument helpers ----------------------------------------------------------------
// Every time option: ISO-8601 with a zone, now, today, tomorrow, +30m, now+2h, ...
// (host::parse_time; today/tomorrow in the output zone); InputError naming the option otherwise.
Instant parse_time_arg(const std::string& option, const std::string& text);
Instant now_utc();
// "now" of this command: the clock read once, so --from now --to now+2h is exactly 2 h.
Instant command_now();
// UTC ISO-8601 ("...Z"): CSV and JSON fields (*_utc) and machine-readable text.
std::string iso(Instant t, int digits = 3);
// The output zone (--tz, else the config's [defaults] tz, else UTC), set once by main before a
// command runs; `shown` formats a time for people in it ("...Z" or "...+02:00").
void set_output_zone(const host::TimeZone& zone);
const host::TimeZone& output_zone();
std::string shown(Instant t, int digits = 3);
// A table heading for a time column: "aos_utc" in UTC, "aos_local" in another zone.
std::string time_heading(const char* what);
// The length of a span of time, unsigned, as a person reads it ("9 min 36 s"; host::format_duration):
// the messages say "before"/"after" themselves.
std::string human_span(double seconds);
// The output zone as a figure's time axes take it (its name, its offset at t).
struct PlotZone {
  std::string name;
  std::int32_t utc_offset_s;
};
PlotZone plot_zone(Instant t);
// The --tz option (main.cpp adds it to the commands that print or read times).
inline constexpr const char* kTzHelp =
    "Output time zone for tables and summaries: UTC (default), local or a name like Europe/Madrid (config [defaults] tz); CSV and JSON stay UTC";
// Human age: "+1 d 02:03:04" style, signed (positive: the instant is after the epoch).
std::string format_age(std::int64_t us);

// A large stdout buffer for streaming output; flushed at exit.
void use_big_stdout_buffer();

}  // namespace lazo::cli
