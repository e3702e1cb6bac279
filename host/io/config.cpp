#include "lazo/host/io/config.hpp"

#include <fmt/format.h>

#include <toml++/toml.h>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>

#include <vector>
#include "toml_parse.hpp"

#include "lazo/base/text.hpp"
#include "lazo/host/io/errors.hpp"
#include "lazo/host/io/read_file.hpp"
#include "lazo/host/io/time_text.hpp"

namespace lazo::host {
namespace {

void check_geodetic(const Geodetic& g, const std::string& where) {
  if (!std::isfinite(g.lat_deg) || g.lat_deg < -90.0 || g.lat_deg > 90.0)
    throw InputError(fmt::format("{}: latitude {} is outside -90..90 deg", where, g.lat_deg));
  if (!std::isfinite(g.lon_deg) || g.lon_deg < -180.0 || g.lon_deg > 360.0)
    throw InputError(fmt::format("{}: longitude {} is outside -180..360 deg", where, g.lon_deg));
  if (!std::isfinite(g.height_m) || g.height_m < kMinStationHeightM ||
      g.height_m > kMaxStationHeightM)
    throw InputError(fmt::format("{}: height {} m is outside {}..{} m", where, g.height_m,
                                 kMinStationHeightM, kMaxStationHeightM));
}

double number_of(const toml::node& n, const std::string& where) {
  if (auto v = n.value<double>()) return *v;
  throw InputError(fmt::format("{}: expected a number", where));
}

std::string at(const std::string& file, const toml::source_region& r, const std::string& key) {
  return fmt::format("{}:{}: {}", file, r.begin.line, key);
}

std::string string_of(const toml::node& n, const std::string& where) {
  if (auto v = n.value<std::string>()) return *v;
  throw InputError(fmt::format("{}: expected a string", where));
}

// [defaults] station: checked now (a name of this config, or coordinates), used as --station.
std::string default_station(const toml::node& n, const std::string& where, const Config& c) {
  const std::string spec = std::string(trim(string_of(n, where)));
  resolve_station(spec, c, where);
  return spec;
}

// [defaults] satellites: an array of names and NORAD ids (or one string); a comma separates
// selectors on the command line (--sat a,b), so it cannot be part of one.
std::vector<std::string> default_satellites(const toml::node& n, const std::string& where) {
  std::vector<std::string> out;
  const auto one = [&](const toml::node& e, const std::string& w) {
    if (auto id = e.value_exact<std::int64_t>()) {
      if (*id < 1 || *id > 999'999'999)
        throw InputError(fmt::format("{}: NORAD id {} is outside 1..999999999", w, *id));
      out.push_back(std::to_string(*id));
      return;
    }
    const auto text = e.value_exact<std::string>();
    if (!text) throw InputError(w + ": expected a NORAD id or a satellite name");
    const std::string sel = std::string(trim(*text));
    if (sel.empty()) throw InputError(w + ": empty satellite name");
    if (sel.find(',') != std::string::npos)
      throw InputError(fmt::format("{}: \"{}\": one satellite per entry, no commas", w, sel));
    out.push_back(sel);
  };
  if (const toml::array* a = n.as_array()) {
    for (std::size_t i = 0; i < a->size(); ++i) one((*a)[i], fmt::format("{}[{}]", where, i));
  } else {
    one(n, where);
  }
  return out;
}

// [defaults] elements: celestrak:GROUP as it is; a path, "~/" expanded, relative to the
// directory of the config file.
std::string default_elements(const toml::node& n, const std::string& where,
                             const std::string& config_file) {
  std::string v = std::string(trim(string_of(n, where)));
  if (v.empty()) throw InputError(where + ": empty (an element file or celestrak:GROUP)");
  if (v.size() >= 10 && std::equal(v.begin(), v.begin() + 10, "celestrak:", [](char a, char b) {
        return (a >= 'A' && a <= 'Z' ? static_cast<char>(a - 'A' + 'a') : a) == b;
      }))
    return v;
  if (v.rfind("~/", 0) == 0) {
    const char* home = std::getenv("HOME");
    if (home == nullptr || *home == '\0')
      throw InputError(fmt::format("{}: \"{}\" starts with ~/ and HOME is not set", where, v));
    return (std::filesystem::path(home) / v.substr(2)).string();
  }
  const std::filesystem::path p(v);
  if (p.is_absolute()) return v;
  return (std::filesystem::path(config_file).parent_path() / p).string();
}

double default_min_el(const toml::node& n, const std::string& where) {
  const double v = number_of(n, where);
  if (!std::isfinite(v) || v < -5.0 || v > 89.0)
    throw InputError(fmt::format("{}: {} is outside -5..89 deg", where, v));
  return v;
}

}  // namespace

std::filesystem::path default_config_path() {
  if (const char* x = std::getenv("XDG_CONFIG_HOME"); x != nullptr && *x != '\0')
    return std::filesystem::path(x) / "lazo" / "lazo.toml";
  if (const char* h = std::getenv("HOME"); h != nullptr && *h != '\0')
    return std::filesystem::path(h) / ".config" / "lazo" / "lazo.toml";
  return {};
}

Config parse_config(std::string_view text, const std::string& display_name) {
  const toml::table root = detail::parse_toml(text, display_name);
  Config c;
  c.source = display_name;
  if (const toml::node* st = root.get("station")) {
    const toml::table* stations = st->as_table();
    if (stations == nullptr)
      throw InputError(at(display_name, st->source(), "station") +
                       ": expected a table of stations");
    for (const auto& [key, node] : *stations) {
      const std::string name(key.str());
      const std::string where = at(display_name, node.source(), "station." + name);
      const toml::table* t = node.as_table();
      if (t == nullptr) throw InputError(where + ": expected a table");
      StationConfig s;
      s.name = name;
      bool have_lat = false, have_lon = false;
      for (const auto& [k, v] : *t) {
        const std::string field(k.str());
        const std::string w = at(display_name, v.source(), "station." + name + "." + field);
        if (field == "latitude") {
          s.geodetic.lat_deg = number_of(v, w);
          have_lat = true;
        } else if (field == "longitude") {
          s.geodetic.lon_deg = number_of(v, w);
          have_lon = true;
        } else if (field == "height_m") s.geodetic.height_m = number_of(v, w);
        else if (field == "pressure_hpa") s.pressure_hpa = number_of(v, w);
        else if (field == "temperature_c") s.temperature_c = number_of(v, w);
        else
          throw InputError(
              w + ": unknown key (latitude, longitude, height_m, pressure_hpa, temperature_c)");
      }
      if (!have_lat || !have_lon) throw InputError(where + ": needs latitude and longitude");
      check_geodetic(s.geodetic, where);
      c.stations.emplace(name, s);
    }
  }
  if (const toml::node* el = root.get("elements")) {
    const toml::table* t = el->as_table();
    if (t == nullptr)
      throw InputError(at(display_name, el->source(), "elements") + ": expected a table");
    ElementAgeLimits& l = c.element_age;
    for (const auto& [k, v] : *t) {
      const std::string field(k.str());
      const std::string w = at(display_name, v.source(), "elements." + field);
      double* dst = field == "soft_age_days_leo"    ? &l.soft_leo_days
                    : field == "soft_age_days_deep" ? &l.soft_deep_days
                    : field == "hard_age_days_leo"  ? &l.hard_leo_days
                    : field == "hard_age_days_deep" ? &l.hard_deep_days
                                                    : nullptr;
      if (dst == nullptr)
        throw InputError(w +
                         ": unknown key (soft_age_days_leo, soft_age_days_deep, hard_age_days_leo, "
                         "hard_age_days_deep)");
      *dst = number_of(v, w);
      if (!std::isfinite(*dst) || *dst <= 0 || *dst > 36600)
        throw InputError(fmt::format("{}: {} is outside (0, 36600] days", w, *dst));
    }
    const std::string w = at(display_name, el->source(), "elements");
    if (l.soft_leo_days > l.hard_leo_days)
      throw InputError(w + ": soft_age_days_leo is above hard_age_days_leo");
    if (l.soft_deep_days > l.hard_deep_days)
      throw InputError(w + ": soft_age_days_deep is above hard_age_days_deep");
  }
  if (const toml::node* mg = root.get("magnitude")) {
    // Standard magnitudes by NORAD number: 25544 = -1.8 (docs/passes.md "Magnitude").
    const toml::table* t = mg->as_table();
    if (t == nullptr)
      throw InputError(at(display_name, mg->source(), "magnitude") +
                       ": expected a table of NORAD = magnitude");
    for (const auto& [k, v] : *t) {
      const std::string key(k.str());
      const std::string w = at(display_name, v.source(), "magnitude." + key);
      std::uint32_t norad = 0;
      const auto [end, ec] = std::from_chars(key.data(), key.data() + key.size(), norad);
      if (ec != std::errc() || end != key.data() + key.size() || norad == 0 || norad > 999'999'999)
        throw InputError(w + ": the key must be a NORAD catalog number (e.g. 25544 = -1.8)");
      const double m = number_of(v, w);
      if (!std::isfinite(m) || m < -15.0 || m > 25.0)
        throw InputError(fmt::format("{}: {} is outside -15..25", w, m));
      c.standard_magnitudes[norad] = m;
    }
  }
  if (const toml::node* df = root.get("defaults")) {
    const toml::table* t = df->as_table();
    if (t == nullptr)
      throw InputError(at(display_name, df->source(), "defaults") + ": expected a table");
    for (const auto& [k, v] : *t) {
      const std::string field(k.str());
      const std::string w = at(display_name, v.source(), "defaults." + field);
      if (field == "station") c.defaults.station = default_station(v, w, c);
      else if (field == "satellites") c.defaults.satellites = default_satellites(v, w);
      else if (field == "elements") c.defaults.elements = default_elements(v, w, display_name);
      else if (field == "min_el") c.defaults.min_el = default_min_el(v, w);
      else if (field == "tz") {
        const auto s = v.value<std::string>();
        if (!s)
          throw InputError(w +
                           ": expected a string (UTC, local or a zone name like Europe/Madrid)");
        (void)TimeZone::resolve(*s, w);  // an unknown zone is refused here, with the file and line
        c.defaults.tz = *s;
      } else {
        throw InputError(w + ": unknown key (station, satellites, elements, min_el, tz)");
      }
    }
  }
  return c;
}

Config load_config(const std::optional<std::filesystem::path>& explicit_path) {
  const std::filesystem::path path = explicit_path ? *explicit_path : default_config_path();
  std::error_code ec;
  if (path.empty() || !std::filesystem::exists(path, ec)) {
    if (explicit_path) throw InputError(fmt::format("{}: config file not found", path.string()));
    return {};
  }
  const std::string text = read_file_text(path, "a TOML file");
  return parse_config(text, path.string());
}

StationConfig resolve_station(const std::string& spec, const Config& config,
                              const std::string& option) {
  if (spec.empty()) throw InputError(option + ": empty");
  const bool numeric = spec.find(',') != std::string::npos;
  if (!numeric) {
    auto it = config.stations.find(spec);
    if (it != config.stations.end()) return it->second;
    std::string known;
    for (const auto& [k, v] : config.stations) known += (known.empty() ? "" : ", ") + k;
    if (config.source.empty())
      throw InputError(fmt::format(
          "{}: unknown station \"{}\" (no config file; give LAT,LON[,ALT_M] or --config FILE)",
          option, spec));
    throw InputError(fmt::format("{}: unknown station \"{}\" in {} (known: {})", option, spec,
                                 config.source.string(), known.empty() ? "none" : known));
  }
  std::vector<double> v;
  std::size_t pos = 0;
  while (pos <= spec.size()) {
    std::size_t comma = spec.find(',', pos);
    if (comma == std::string::npos) comma = spec.size();
    std::string_view part(spec.data() + pos, comma - pos);
    while (!part.empty() && part.front() == ' ') part.remove_prefix(1);
    while (!part.empty() && part.back() == ' ') part.remove_suffix(1);
    double x = 0;
    const char* b = part.data();
    if (!part.empty() && *b == '+') ++b;
    auto [p, ec] = std::from_chars(b, part.data() + part.size(), x);
    if (part.empty() || ec != std::errc() || p != part.data() + part.size())
      throw InputError(fmt::format("{}: expected LAT,LON[,ALT_M] in degrees and metres, got \"{}\"",
                                   option, spec));
    v.push_back(x);
    pos = comma + 1;
  }
  if (v.size() < 2 || v.size() > 3)
    throw InputError(fmt::format("{}: expected LAT,LON[,ALT_M] in degrees and metres, got \"{}\"",
                                 option, spec));
  StationConfig s;
  s.name = spec;
  s.geodetic = Geodetic{v[0], v[1], v.size() == 3 ? v[2] : 0.0};
  check_geodetic(s.geodetic, option);
  return s;
}

}  // namespace lazo::host
