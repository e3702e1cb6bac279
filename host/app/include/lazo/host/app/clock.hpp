// The time of a command: its "now" (the clock read once) and the output zone people read times
// in, set once before a command runs; parsing of time arguments and the formatting of instants
// and spans for messages and tables. Every part of a command (host/app, host/cli) reads times
// through these, so --from now --to now+2h is exactly 2 h and a message shows the zone of --tz.
#pragma once

#include <cstdint>
#include <string>

#include "lazo/host/io/time_text.hpp"
#include "lazo/time/instant.hpp"

namespace lazo::app {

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
// The length of a span of time, unsigned, as a person reads it ("9 min 36 s";
// host::format_duration): the messages say "before"/"after" themselves.
std::string human_span(double seconds);
// The output zone as a figure's time axes take it (its name, its offset at t).
struct PlotZone {
  std::string name;
  std::int32_t utc_offset_s;
};
PlotZone plot_zone(Instant t);
// Human age: "+1 d 02:03:04" style, signed (positive: the instant is after the epoch).
std::string format_age(std::int64_t us);

}  // namespace lazo::app
