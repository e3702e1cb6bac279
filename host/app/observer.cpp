#include "lazo/host/app/observer.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>

#include "lazo/host/io/errors.hpp"

namespace lazo::app {

namespace {
RefractionSettings parse_refraction(const std::string& text, const host::StationConfig& st) {
  if (text == "none") return refraction_none();
  if (text == "standard") return refraction_standard();
  double p = 0, t = 0;
  if (text == "station") {
    if (!st.pressure_hpa || !st.temperature_c)
      throw host::InputError(fmt::format(
          "--refraction station: station \"{}\" has no pressure_hpa/temperature_c in the config",
          st.name));
    p = *st.pressure_hpa;
    t = *st.temperature_c;
  } else {
    const auto comma = text.find(',');
    const auto num = [&](std::string_view s, double* out) {
      const char* b = s.data();
      const char* e = b + s.size();
      auto [q, ec] = std::from_chars(b, e, *out);
      return !s.empty() && ec == std::errc() && q == e;
    };
    if (comma == std::string::npos || !num(std::string_view(text).substr(0, comma), &p) ||
        !num(std::string_view(text).substr(comma + 1), &t))
      throw host::InputError(fmt::format(
          "--refraction: expected none, standard, station or P_HPA,T_C, got \"{}\"", text));
  }
  auto r = refraction_custom(p, t);
  if (!r)
    throw host::InputError(
        fmt::format("--refraction: {} ({} hPa, {} C)", to_string(r.error()), p, t));
  return *r;
}
}  // namespace

Observer::Observer(const ObserverArgs& a) {
  const host::Config config = host::load_config(
      a.config.empty() ? std::nullopt : std::optional<std::filesystem::path>(a.config));
  station_ = host::resolve_station(a.station, config);
  refraction_ = parse_refraction(a.refraction, station_);
  age_policy_ = ElementAgePolicy{config.element_age, a.allow_old_elements};
  magnitudes_ = config.standard_magnitudes;
  if (a.dut1_s) {
    if (!std::isfinite(*a.dut1_s) || std::fabs(*a.dut1_s) > 0.9)
      throw host::InputError(fmt::format("--dut1: {} s is outside -0.9..0.9 s", *a.dut1_s));
    dut1_s_ = a.dut1_s;
  }
  if (!a.eop.empty()) eop_ = host::EopTable::load(a.eop);
}

double Observer::dut1_at(Instant t) const {
  if (eop_) return eop_->at(t).ut1_minus_utc_s;
  return dut1_s_.value_or(0.0);
}

PolarMotion Observer::polar_motion_at(Instant t) const {
  if (!eop_) return {};
  const host::EopSample s = eop_->at(t);
  return PolarMotion{s.xp_arcsec, s.yp_arcsec};
}

StationFrame Observer::frame_at(Instant t) const {
  auto f = make_station_frame(station_.geodetic, polar_motion_at(t));
  if (!f) throw host::InputError(fmt::format("--station: {}", to_string(f.error())));
  return *f;
}

std::string Observer::ut1_note() const {
  if (eop_) return fmt::format("UT1-UTC and polar motion from {}", eop_->source());
  if (dut1_s_) return fmt::format("UT1-UTC = {} s (--dut1), no polar motion", *dut1_s_);
  return "note: UT1-UTC not given (--dut1 or --eop); using 0 s: up to 0.9 s of UT1 error moves a "
         "LEO satellite ~0.45 km";
}

}  // namespace lazo::app
