#include "lazo/host/io/mount_config.hpp"

#include <fmt/format.h>

#include <toml++/toml.h>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>

#include "toml_parse.hpp"

#include "lazo/host/io/config.hpp"
#include "lazo/host/io/errors.hpp"
#include "lazo/host/io/read_file.hpp"
#include "lazo/mount/mount.hpp"
#include "lazo/mount/pointing.hpp"
#include "lazo/time/instant.hpp"

namespace lazo::host {
namespace {

std::string where(const std::string& file, const toml::node& n, const std::string& key) {
  return fmt::format("{}:{}: {}", file, n.source().begin.line, key);
}

double number(const toml::node& n, const std::string& w) {
  if (n.is_integer() || n.is_floating_point()) {
    const double v = *n.value<double>();
    if (!std::isfinite(v)) throw InputError(fmt::format("{}: must be a finite number", w));
    return v;
  }
  throw InputError(fmt::format("{}: expected a number", w));
}

std::int64_t integer(const toml::node& n, const std::string& w) {
  if (const auto* i = n.as_integer()) return i->get();
  if (n.is_floating_point()) {
    const double v = *n.value<double>();
    if (std::isfinite(v) && std::nearbyint(v) == v && std::fabs(v) < 9e15)
      return static_cast<std::int64_t>(v);
  }
  throw InputError(fmt::format("{}: expected a whole number", w));
}

std::uint32_t positive_u32(const toml::node& n, const std::string& w) {
  const std::int64_t v = integer(n, w);
  if (v <= 0 || v > std::numeric_limits<std::uint32_t>::max())
    throw InputError(fmt::format("{}: must be a whole number >= 1, got {}", w, v));
  return static_cast<std::uint32_t>(v);
}

// Line of each key seen in an axis table, for messages of checks made after the whole table.
struct AxisLines {
  std::map<std::string, const toml::node*> nodes;
  const toml::node* table = nullptr;
  std::string key;  // "mount.NAME.az"
};

AxisConfig parse_axis(const toml::node& node, const std::string& file, const std::string& key,
                      AxisLines* lines) {
  const toml::table* t = node.as_table();
  if (t == nullptr) throw InputError(where(file, node, key) + ": expected a table of axis keys");
  AxisConfig a;
  lines->table = &node;
  lines->key = key;
  std::optional<std::int64_t> per_rev;
  bool have_full = false, have_micro = false, have_gear = false;
  for (const auto& [k, v] : *t) {
    const std::string field(k.str());
    const std::string w = where(file, v, key + "." + field);
    lines->nodes[field] = &v;
    if (field == "full_steps_per_rev") {
      a.full_steps_per_rev = positive_u32(v, w);
      have_full = true;
    } else if (field == "microsteps") {
      a.microsteps = positive_u32(v, w);
      have_micro = true;
    } else if (field == "gear_ratio") {
      a.gear_ratio = number(v, w);
      have_gear = true;
      if (!(a.gear_ratio > 0))
        throw InputError(fmt::format("{}: must be > 0, got {}", w, a.gear_ratio));
    } else if (field == "microsteps_per_rev") per_rev = positive_u32(v, w);
    else if (field == "direction") {
      const std::int64_t d = integer(v, w);
      if (d != 1 && d != -1) throw InputError(fmt::format("{}: must be 1 or -1, got {}", w, d));
      a.direction = static_cast<std::int8_t>(d);
    } else if (field == "min_deg") a.min_deg = number(v, w);
    else if (field == "max_deg") a.max_deg = number(v, w);
    else if (field == "max_rate_deg_s") a.max_rate_deg_s = number(v, w);
    else if (field == "max_accel_deg_s2") a.max_accel_deg_s2 = number(v, w);
    else if (field == "backlash_deg") a.backlash_deg = number(v, w);
    else if (field == "home_deg") a.home_deg = number(v, w);
    else
      throw InputError(
          w +
          ": unknown key (full_steps_per_rev, microsteps, gear_ratio, microsteps_per_rev, "
          "direction, "
          "min_deg, max_deg, max_rate_deg_s, max_accel_deg_s2, backlash_deg, home_deg)");
  }
  if (per_rev) {
    const std::string w = where(file, *lines->nodes["microsteps_per_rev"],
                                key + ".microsteps_per_rev");
    const double n = static_cast<double>(*per_rev);
    if (!have_full && !have_micro && !have_gear) {
      a.full_steps_per_rev = static_cast<std::uint32_t>(*per_rev);
      a.microsteps = 1;
      a.gear_ratio = 1.0;
    } else if (!have_gear) {
      if (!have_full) {
        if (*per_rev % a.microsteps != 0)
          throw InputError(fmt::format("{}: {} is not a multiple of microsteps = {}", w, *per_rev,
                                       a.microsteps));
        a.full_steps_per_rev = static_cast<std::uint32_t>(*per_rev / a.microsteps);
      }
      a.gear_ratio = n / (static_cast<double>(a.full_steps_per_rev) *
                          static_cast<double>(a.microsteps));
    } else if (!have_full) {
      const double full = n / (static_cast<double>(a.microsteps) * a.gear_ratio);
      // Range first: a tiny gear_ratio makes `full` huge or infinite, and converting a double
      // beyond uint32 (or inf) to uint32 is undefined behaviour.
      if (!(full < static_cast<double>(std::numeric_limits<std::uint32_t>::max())))
        throw InputError(fmt::format(
            "{}: {} / (microsteps {} * gear_ratio {}) = {} full steps is beyond 4294967295", w,
            *per_rev, a.microsteps, a.gear_ratio, full));
      if (std::fabs(full - std::nearbyint(full)) > 1e-9 * full || std::nearbyint(full) < 1)
        throw InputError(fmt::format(
            "{}: {} / (microsteps {} * gear_ratio {}) is not a whole number of full steps", w,
            *per_rev, a.microsteps, a.gear_ratio));
      a.full_steps_per_rev = static_cast<std::uint32_t>(std::nearbyint(full));
    }
    if (std::fabs(a.microsteps_per_rev() - n) > 1e-9 * n)
      throw InputError(
          fmt::format("{}: {} disagrees with full_steps_per_rev * microsteps * gear_ratio = {}", w,
                      *per_rev, a.microsteps_per_rev()));
  }
  return a;
}

// The file:line:key of the axis field an AxisError is about.
std::string axis_error_text(const AxisError& e, const AxisConfig& a, const AxisLines& l,
                            const std::string& file) {
  const auto at = [&](std::initializer_list<const char*> keys) {
    for (const char* k : keys) {
      auto it = l.nodes.find(k);
      if (it != l.nodes.end()) return where(file, *it->second, l.key + "." + k);
    }
    return where(file, *l.table, l.key + "." + *keys.begin());
  };
  switch (e.code) {
    case AxisErrorCode::kSteps:
      return at({"full_steps_per_rev", "microsteps", "microsteps_per_rev"}) + ": must be >= 1";
    case AxisErrorCode::kGearRatio:
      return at({"gear_ratio"}) + fmt::format(": must be > 0, got {}", e.value);
    case AxisErrorCode::kDirection: return at({"direction"}) + ": must be 1 or -1";
    case AxisErrorCode::kLimits:
      return at({"max_deg", "min_deg"}) +
             fmt::format(": min_deg ({}) must be below max_deg ({})", a.min_deg, a.max_deg);
    case AxisErrorCode::kRate:
      return at({"max_rate_deg_s"}) + fmt::format(": must be > 0, got {}", e.value);
    case AxisErrorCode::kAccel:
      return at({"max_accel_deg_s2"}) + fmt::format(": must be > 0, got {}", e.value);
    case AxisErrorCode::kBacklash:
      return at({"backlash_deg"}) +
             fmt::format(": must be within 0..{} deg, got {}", kMaxBacklashDeg, e.value);
    case AxisErrorCode::kHome:
      return at({"home_deg"}) + fmt::format(": {} is outside the soft limits {}..{} deg", e.value,
                                            a.min_deg, a.max_deg);
    case AxisErrorCode::kMicrostepRange:
      return at({"max_deg", "min_deg"}) +
             fmt::format(": {} deg is beyond the int32 microstep range", e.value);
  }
  return at({"min_deg"}) + ": invalid axis";
}

Alignment parse_alignment(const toml::node& node, const std::string& file, const std::string& key) {
  const toml::table* t = node.as_table();
  if (t == nullptr) throw InputError(where(file, node, key) + ": expected a table");
  Alignment al;
  for (const auto& [k, v] : *t) {
    const std::string field(k.str());
    const std::string w = where(file, v, key + "." + field);
    double* dst = nullptr;
    if (field == "az_offset_deg") dst = &al.az_offset_deg;
    else if (field == "el_index_deg") dst = &al.el_index_deg;
    else if (field == "tilt_north_deg") dst = &al.tilt_north_deg;
    else if (field == "tilt_east_deg") dst = &al.tilt_east_deg;
    else
      throw InputError(
          w + ": unknown key (az_offset_deg, el_index_deg, tilt_north_deg, tilt_east_deg)");
    *dst = number(v, w);
    if (dst != &al.az_offset_deg && std::fabs(*dst) > kMaxTiltDeg)
      throw InputError(fmt::format("{}: |{}| deg is more than {} deg", w, *dst, kMaxTiltDeg));
  }
  return al;
}

// [mount.NAME.model]: the fit's data and the terms by their names for the mount's type.
void parse_model(const toml::node& node, const std::string& file, const std::string& key,
                 MountType type, PointingModel* model, ModelInfo* info) {
  const toml::table* t = node.as_table();
  if (t == nullptr) throw InputError(where(file, node, key) + ": expected a table");
  *model = PointingModel{};
  *info = ModelInfo{};
  info->table = true;
  for (const auto& [k, v] : *t) {
    const std::string field(k.str());
    const std::string w = where(file, v, key + "." + field);
    if (field == "fitted_utc") {
      const std::string want =
          w + ": expected an ISO-8601 UTC time as a string (\"2026-12-24T21:30:00Z\")";
      if (!v.is_string()) throw InputError(want);
      const std::string text = *v.value<std::string>();
      const auto at = parse_iso8601(text.c_str(), text.size());
      if (!at) throw InputError(want);
      info->fitted = *at;
    } else if (field == "rms_arcsec") {
      const double x = number(v, w);
      if (x < 0) throw InputError(fmt::format("{}: must be >= 0, got {}", w, x));
      info->rms_arcsec = x;
    } else if (field == "sightings") {
      const std::int64_t n = integer(v, w);
      if (n < 0 || n > 1'000'000)
        throw InputError(fmt::format("{}: must be a whole number 0..1000000, got {}", w, n));
      info->sightings = static_cast<std::uint32_t>(n);
    } else if (field == "primary_home_switch") {
      const auto b = v.value<bool>();
      if (!v.is_boolean() || !b) throw InputError(w + ": expected true or false");
      info->primary_home_switch = *b;
      // on the wire with the model (the board homes the primary axis on its switch)
      if (*b) model->flags = static_cast<std::uint16_t>(model->flags | kModelFlagPrimaryHomeSwitch);
    } else {
      const auto named = pointing_term_from_name(field.c_str(), type);
      if (!named)
        throw InputError(fmt::format(
            "{}: unknown key for a {} mount's model (fitted_utc, rms_arcsec, sightings, "
            "primary_home_switch, or a term: {})",
            w, to_string(type), term_names(type)));
      const PointingTerm term = *named;
      if (model->has(term))
        throw InputError(fmt::format("{}: term {} given twice", w, pointing_term_name(term, type)));
      const double x = number(v, w);
      const std::string why = model_term_problem(term, x);
      if (!why.empty()) throw InputError(w + ": " + why);
      model->set(term, x);
    }
  }
}

NamedMount parse_one(const std::string& name, const toml::node& node, const std::string& file) {
  const std::string key = "mount." + name;
  const toml::table* t = node.as_table();
  if (t == nullptr) throw InputError(where(file, node, key) + ": expected a table");
  NamedMount m;
  m.name = name;
  m.source = file;
  const toml::node* type_node = t->get("type");
  if (type_node == nullptr)
    throw InputError(where(file, node, key) +
                     ": needs type (az-el, az-el-flip, equatorial, xy-ns, xy-ew)");
  const auto type_text = type_node->value<std::string>();
  const std::string tw = where(file, *type_node, key + ".type");
  if (!type_text) throw InputError(tw + ": expected a string");
  const auto type = mount_type_from_name(*type_text);
  if (!type)
    throw InputError(
        fmt::format("{}: unknown mount type \"{}\" (az-el, az-el-flip, equatorial, xy-ns, xy-ew)",
                    tw, *type_text));
  m.config.type = *type;
  const std::string names[2] = {axis_table_name(*type, 0), axis_table_name(*type, 1)};
  AxisLines lines[2];
  bool have[2] = {false, false};
  for (const auto& [k, v] : *t) {
    const std::string field(k.str());
    if (field == "type" || field == "description") continue;
    if (field == "alignment") {
      m.config.alignment = parse_alignment(v, file, key + ".alignment");
      continue;
    }
    if (field == "model") {
      parse_model(v, file, key + ".model", *type, &m.config.model, &m.model);
      continue;
    }
    bool matched = false;
    for (int i = 0; i < 2; ++i) {
      if (field == names[i]) {
        m.config.axis[i] = parse_axis(v, file, key + "." + field, &lines[i]);
        have[i] = matched = true;
      }
    }
    if (!matched)
      throw InputError(
          where(file, v, key + "." + field) +
          fmt::format(": unknown key for a {} mount (type, description, {}, {}, alignment, model)",
                      *type_text, names[0], names[1]));
  }
  for (int i = 0; i < 2; ++i) {
    if (!have[i])
      throw InputError(where(file, node, key) +
                       fmt::format(": needs an axis table \"{}\"", names[i]));
    const auto ok = validate_axis(m.config.axis[i], static_cast<std::uint8_t>(i));
    if (!ok) throw InputError(axis_error_text(ok.error(), m.config.axis[i], lines[i], file));
  }
  return m;
}

std::string read_text(const std::filesystem::path& path) {
  return read_file_text(path, "a TOML file");
}

std::string known_names(const MountSet& s) {
  std::string known;
  for (const auto& [k, v] : s.mounts) known += (known.empty() ? "" : ", ") + k;
  return known.empty() ? "none" : known;
}

}  // namespace

const char* axis_table_name(MountType type, int axis) {
  switch (type) {
    case MountType::kAzEl:
    case MountType::kAzElFlip: return axis == 0 ? "az" : "el";
    case MountType::kEquatorial: return axis == 0 ? "ha" : "dec";
    case MountType::kXyNorthSouth:
    case MountType::kXyEastWest: return axis == 0 ? "x" : "y";
  }
  return axis == 0 ? "axis0" : "axis1";
}

std::optional<MountType> mount_type_from_name(std::string_view name) {
  if (name == "az-el") return MountType::kAzEl;
  if (name == "az-el-flip") return MountType::kAzElFlip;
  if (name == "equatorial") return MountType::kEquatorial;
  if (name == "xy-ns") return MountType::kXyNorthSouth;
  if (name == "xy-ew") return MountType::kXyEastWest;
  return std::nullopt;
}

MountSet parse_mounts(std::string_view text, const std::string& display_name) {
  const toml::table root = detail::parse_toml(text, display_name);
  MountSet s;
  s.source = display_name;
  if (const toml::node* mt = root.get("mount")) {
    const toml::table* mounts = mt->as_table();
    if (mounts == nullptr)
      throw InputError(where(display_name, *mt, "mount") +
                       ": expected a table of mounts ([mount.NAME])");
    for (const auto& [k, v] : *mounts) {
      const std::string name(k.str());
      s.mounts.emplace(name, parse_one(name, v, display_name));
    }
  }
  return s;
}

MountSet load_mounts(const std::filesystem::path& path) {
  return parse_mounts(read_text(path), path.string());
}

NamedMount resolve_mount(const std::string& spec,
                         const std::optional<std::filesystem::path>& config_path,
                         const std::string& option) {
  if (spec.empty()) throw InputError(option + ": empty");
  std::error_code ec;
  const bool looks_like_file = spec.find('/') != std::string::npos ||
                               (spec.size() > 5 &&
                                spec.compare(spec.size() - 5, 5, ".toml") == 0) ||
                               std::filesystem::is_regular_file(spec, ec);
  if (looks_like_file) {
    const MountSet s = load_mounts(spec);
    if (s.mounts.size() != 1)
      throw InputError(
          fmt::format("{}: {} holds {} [mount.NAME] tables ({}); a mount file holds exactly one "
                      "(or give the name with "
                      "--config FILE)",
                      option, spec, s.mounts.size(), known_names(s)));
    return s.mounts.begin()->second;
  }
  const std::filesystem::path path = config_path ? *config_path : default_config_path();
  if (path.empty() || !std::filesystem::exists(path, ec)) {
    if (config_path) throw InputError(fmt::format("{}: config file not found", path.string()));
    throw InputError(fmt::format(
        "{}: unknown mount \"{}\" (no config file; give a mount TOML file or --config FILE)",
        option, spec));
  }
  const MountSet s = load_mounts(path);
  auto it = s.mounts.find(spec);
  if (it == s.mounts.end())
    throw InputError(fmt::format("{}: unknown mount \"{}\" in {} (known: {})", option, spec,
                                 s.source, known_names(s)));
  return it->second;
}

}  // namespace lazo::host
