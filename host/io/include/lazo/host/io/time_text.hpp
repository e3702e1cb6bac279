// Times as people type and read them (docs/passes.md, "Times").
//   Input:  ISO-8601 with a zone (Z or +HH:MM); now, today, tomorrow, yesterday, optionally
//   followed
//           by +DURATION or -DURATION; or a bare +DURATION / -DURATION (from now). DURATION is one
//           or more <integer><unit>, unit w, d, h, m (or min), s: "+1d2h", "now-30m",
//           "tomorrow+18h". today / tomorrow / yesterday are 00:00 of that day in the output zone;
//           a duration is elapsed time (tomorrow+18h on a DST-change day is not 18:00 on the wall
//           clock). A time without a zone ("2025-01-01T00:00:00") is refused, not taken as UTC.
//   Output: UTC ("...Z") by default; a TimeZone from the system database (POSIX TZ, tzdata)
//           prints the local time with its offset ("2025-03-30T03:15:00+02:00").
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "lazo/time/instant.hpp"

namespace lazo::host {

class TimeZone {
 public:
  TimeZone() = default;  // UTC
  // "UTC" (or "Z"), "local" (the TZ variable, else /etc/localtime) or an IANA name of the system
  // database (/usr/share/zoneinfo, or $TZDIR). InputError "<where>: ..." for an unknown name:
  // the C library would silently take it as UTC.
  static TimeZone resolve(const std::string& spec, const std::string& where);

  [[nodiscard]] bool is_utc() const { return utc_; }
  // "UTC", "Europe/Madrid", or for local the zone's name when it can be found.
  [[nodiscard]] const std::string& name() const { return name_; }
  // Local time minus UTC at t, in seconds (0 for UTC).
  [[nodiscard]] std::int32_t offset_s(Instant t) const;
  // 00:00 local of the day containing t, moved by `days` calendar days (the first instant of that
  // day when midnight does not exist there).
  [[nodiscard]] Instant start_of_day(Instant t, int days) const;

 private:
  bool utc_ = true;
  std::string name_ = "UTC";
  std::optional<std::string> tz_env_;  // the TZ value to apply; nullopt: unset (system default)
};

// Parses a time as above; `now` is the instant "now" means. InputError "<option>: ..." otherwise.
Instant parse_time(const std::string& option, std::string_view text, Instant now,
                   const TimeZone& zone);

// ISO-8601 in the zone: "...Z" for UTC, else the local time and its offset ("+02:00").
// digits: 0, 3 or 6 fractional digits.
std::string format_time(Instant t, int digits, const TimeZone& zone);

// A duration for people: "26 s", "10 min 26 s", "4 h 34 min", "2 d 3 h" (rounded to the last unit
// shown, a zero last unit dropped: "2 h"); under 10 s one decimal ("4.2 s"), under 1 s in ms (one
// decimal under 10 ms: a clock offset of "0.3 ms").
// Negative durations get a leading "-".
std::string format_duration(double seconds);

}  // namespace lazo::host
