#include "config_defaults.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <optional>

#include "lazo/host/io/config.hpp"
#include "lazo/host/io/errors.hpp"

namespace lazo::cli {
namespace {

struct Spec {
  std::vector<std::string> needed;
  bool sat_registered = false;
  SatCount sat_count = SatCount::kOne;
  bool sat_required = false;
  std::string all_flag;
  std::function<bool()> when;
};

std::map<const CLI::App*, Spec>& specs() {
  static std::map<const CLI::App*, Spec> m;
  return m;
}

std::map<std::string, std::string>& origins() {
  static std::map<std::string, std::string> m;
  return m;
}

bool given(const CLI::Option* o) { return o != nullptr && o->count() > 0; }

// The config file as messages name it: ~/... under $HOME.
std::string shown(const std::filesystem::path& p) {
  if (p.empty()) return "a config file (--config FILE)";
  const std::string s = p.string();
  const char* home = std::getenv("HOME");
  if (home != nullptr && *home != '\0') {
    const std::string h = std::string(home) + (std::string(home).back() == '/' ? "" : "/");
    if (s.rfind(h, 0) == 0) return "~/" + s.substr(h.size());
  }
  return s;
}

std::string join(const std::vector<std::string>& v, const char* sep) {
  std::string out;
  for (const std::string& s : v) out += (out.empty() ? "" : sep) + s;
  return out;
}

}  // namespace

void forget_config_defaults() {
  specs().clear();
  origins().clear();
}

void need_option(CLI::App* sub, const std::string& option) {
  specs()[sub].needed.push_back(option);
}

void satellite_defaults(CLI::App* sub, SatCount count, bool required, const std::string& all_flag) {
  Spec& s = specs()[sub];
  s.sat_registered = true;
  s.sat_count = count;
  s.sat_required = required;
  s.all_flag = all_flag;
}

void defaults_when(CLI::App* sub, std::function<bool()> when) {
  specs()[sub].when = std::move(when);
}

std::vector<std::string> split_selectors(const std::string& sat) {
  std::vector<std::string> out;
  std::size_t pos = 0;
  while (pos <= sat.size()) {
    std::size_t end = sat.find_first_of(",\n", pos);
    if (end == std::string::npos) end = sat.size();
    std::string part = sat.substr(pos, end - pos);
    const auto b = part.find_first_not_of(" \t");
    part = b == std::string::npos ? std::string()
                                  : part.substr(b, part.find_last_not_of(" \t") - b + 1);
    if (part.empty())
      throw host::InputError(
          fmt::format("--sat: empty selector in \"{}\" (give --sat SEL[,SEL...])", sat));
    out.push_back(part);
    pos = end + 1;
  }
  return out;
}

std::string config_origin(const std::string& option) {
  const auto it = origins().find(option);
  return it == origins().end() ? std::string() : it->second;
}

void apply_config_defaults(CLI::App& sub) {
  const auto found = specs().find(&sub);
  const Spec spec = found == specs().end() ? Spec{} : found->second;
  if (spec.when && !spec.when()) return;
  const std::string command = "lazo " + sub.get_name();
  CLI::Option* station = sub.get_option_no_throw("--station");
  CLI::Option* elements = sub.get_option_no_throw("--elements");
  CLI::Option* min_el = sub.get_option_no_throw("--min-el");
  CLI::Option* sat = spec.sat_registered ? sub.get_option_no_throw("--sat") : nullptr;
  const bool all = !spec.all_flag.empty() && given(sub.get_option_no_throw(spec.all_flag));

  // --sat given: a one-satellite command refuses several.
  if (sat != nullptr && given(sat) && spec.sat_count == SatCount::kOne) {
    std::vector<std::string> sels;
    for (const std::string& r : sat->results())
      for (const std::string& s : split_selectors(r)) sels.push_back(s);
    if (sels.size() > 1)
      throw host::InputError(fmt::format("--sat: {} works on one satellite, got {}: {}", command,
                                         sels.size(), join(sels, ", ")));
  }

  const bool missing = (station != nullptr && !given(station)) ||
                       (elements != nullptr && !given(elements)) ||
                       (min_el != nullptr && !given(min_el)) ||
                       (sat != nullptr && !given(sat) && !all &&
                        (spec.sat_count == SatCount::kSeveral || spec.sat_required));
  if (!missing) return;

  CLI::Option* config_opt = sub.get_option_no_throw("--config");
  std::optional<std::filesystem::path> explicit_path;
  if (given(config_opt)) explicit_path = config_opt->as<std::string>();
  const host::Config config = host::load_config(explicit_path);
  const std::filesystem::path file =
      explicit_path ? *explicit_path
                    : (config.source.empty() ? host::default_config_path() : config.source);
  const std::string in = shown(file);
  const host::Defaults& d = config.defaults;

  std::map<std::string, bool> filled;
  const auto set = [&](CLI::Option* o, const std::string& key, const std::string& value) {
    try {
      o->run_callback_for_default();
      o->default_val(value);
    } catch (const CLI::Error& e) {
      throw host::InputError(fmt::format("[defaults] {} in {}: {}", key, in, e.what()));
    }
    filled[o->get_name()] = true;
    origins()[o->get_name()] = fmt::format("[defaults] {} in {}", key, in);
  };
  if (station != nullptr && !given(station) && d.station) set(station, "station", *d.station);
  if (elements != nullptr && !given(elements) && d.elements) set(elements, "elements", *d.elements);
  if (min_el != nullptr && !given(min_el) && d.min_el)
    set(min_el, "min_el", fmt::format("{}", *d.min_el));
  if (sat != nullptr && !given(sat) && !all && !d.satellites.empty()) {
    if (spec.sat_count == SatCount::kSeveral) {
      set(sat, "satellites", join(d.satellites, ","));
    } else if (spec.sat_required) {
      if (d.satellites.size() > 1)
        throw host::InputError(
            fmt::format("--sat: {} works on one satellite and [defaults] satellites in {} lists {} "
                        "({}): give --sat SEL",
                        command, in, d.satellites.size(), join(d.satellites, ", ")));
      set(sat, "satellites", d.satellites.front());
    }
  }

  const auto has = [&](const CLI::Option* o) {
    return given(o) || filled.count(o->get_name()) > 0;
  };
  std::vector<std::string> needed = spec.needed;  // the station first, then the elements
  std::stable_partition(needed.begin(), needed.end(),
                        [](const std::string& n) { return n == "--station"; });
  for (const std::string& name : needed) {
    const CLI::Option* o = sub.get_option_no_throw(name);
    if (o == nullptr || has(o)) continue;
    if (name == "--station")
      throw host::InputError(
          fmt::format("no station: give --station or set [defaults] station in {}", in));
    if (name == "--elements")
      throw host::InputError(fmt::format(
          "no elements: give --elements FILE (or celestrak:GROUP) or set [defaults] elements in {}",
          in));
    throw host::InputError(fmt::format("no {}: give it or set it in [defaults] in {}", name, in));
  }
  if (sat != nullptr && spec.sat_required && !all && !has(sat)) {
    if (spec.sat_count == SatCount::kSeveral)
      throw host::InputError(
          fmt::format("no satellites: give --sat SEL[,SEL...]{} or set [defaults] satellites in {}",
                      spec.all_flag.empty() ? "" : " or " + spec.all_flag, in));
    throw host::InputError(
        fmt::format("no satellite: give --sat SEL or set [defaults] satellites in {}", in));
  }
}

}  // namespace lazo::cli
