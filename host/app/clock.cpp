#include <fmt/format.h>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "lazo/host/app/clock.hpp"
#include "lazo/host/io/errors.hpp"

namespace lazo::app {

Instant now_utc() {
  const auto d = std::chrono::system_clock::now().time_since_epoch();
  return Instant{std::chrono::duration_cast<std::chrono::microseconds>(d).count()};
}

Instant command_now() {
  static const Instant now = now_utc();
  return now;
}

namespace {
host::TimeZone& zone_storage() {
  static host::TimeZone z;
  return z;
}
}  // namespace

void set_output_zone(const host::TimeZone& zone) {
  zone_storage() = zone;
  // The C library's zone is applied now (setenv TZ + tzset), before a command starts threads.
  (void)zone.offset_s(Instant{});
}
const host::TimeZone& output_zone() { return zone_storage(); }

std::string shown(Instant t, int digits) { return host::format_time(t, digits, output_zone()); }

std::string human_span(double seconds) { return host::format_duration(std::fabs(seconds)); }

PlotZone plot_zone(Instant t) { return PlotZone{output_zone().name(), output_zone().offset_s(t)}; }

std::string time_heading(const char* what) {
  return std::string(what) + (output_zone().is_utc() ? "_utc" : "_local");
}

Instant parse_time_arg(const std::string& option, const std::string& text) {
  return host::parse_time(option, text, command_now(), output_zone());
}

std::string iso(Instant t, int digits) {
  char buf[kIsoBufferSize];
  const std::size_t n = format_iso8601(t, digits, buf, sizeof buf);
  return std::string(buf, n);
}

std::string format_age(std::int64_t us) {
  const char sign = us < 0 ? '-' : '+';
  std::uint64_t a = static_cast<std::uint64_t>(us < 0 ? -us : us) / 1000000u;
  const std::uint64_t days = a / 86400;
  a %= 86400;
  return fmt::format("{}{}d {:02}:{:02}:{:02}", sign, days, a / 3600, (a / 60) % 60, a % 60);
}

}  // namespace lazo::app
