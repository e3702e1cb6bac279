// Term lists and the [mount.NAME.model] table (pointing_model_io.hpp).
#include "lazo/host/io/pointing_model_io.hpp"

#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <toml++/toml.h>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <system_error>

#include "toml_parse.hpp"

#include "lazo/base/text.hpp"
#include "lazo/host/io/errors.hpp"
#include "lazo/host/io/mount_config.hpp"
#include "lazo/host/io/read_file.hpp"

namespace lazo::host {
namespace {

bool is_scale(PointingTerm t) { return t == PointingTerm::kScale0 || t == PointingTerm::kScale1; }

// The float the model stores, printed shortest: reading it back gives the same float.
std::string value_text(const PointingModel& m, int i) { return fmt::format("{}", m.value[i]); }

bool parse_double(std::string_view s, double* out) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return false;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), *out);
  return ec == std::errc() && p == s.data() + s.size() && std::isfinite(*out);
}

// ---- Where the tables of a TOML text begin ----------------------------------------------------

// One table header line: its 0-based line index and its key path.
struct Header {
  std::size_t line;
  std::vector<std::string> path;
};

// The key path of a header's inside ("mount . \"my mount\" . model"); empty when it is not one
// this scanner understands (the verification by parsing then refuses the edit).
std::vector<std::string> header_path(std::string_view in) {
  std::vector<std::string> path;
  std::size_t i = 0;
  while (i <= in.size()) {
    while (i < in.size() && (in[i] == ' ' || in[i] == '\t')) ++i;
    if (i >= in.size()) return {};
    std::string key;
    if (in[i] == '"' || in[i] == '\'') {
      const char q = in[i];
      const std::size_t end = in.find(q, i + 1);
      if (end == std::string_view::npos) return {};
      key = std::string(in.substr(i + 1, end - i - 1));
      if (q == '"' && key.find('\\') != std::string::npos) return {};  // escapes: not handled
      i = end + 1;
    } else {
      const std::size_t b = i;
      while (i < in.size() && in[i] != '.' && in[i] != ' ' && in[i] != '\t') ++i;
      key = std::string(in.substr(b, i - b));
      if (key.empty()) return {};
    }
    path.push_back(key);
    while (i < in.size() && (in[i] == ' ' || in[i] == '\t')) ++i;
    if (i >= in.size()) return path;
    if (in[i] != '.') return {};
    ++i;
  }
  return path;
}

// The table headers of a TOML text and, per line, whether it holds anything but blanks and a
// comment. A small lexer: strings (basic, literal, multi-line) and the brackets of values
// spanning lines, so that a '[' inside them is not taken for a header.
struct Layout {
  std::vector<Header> headers;
  std::vector<std::size_t> line_start;  // byte offset of each line
  std::vector<bool> content;            // the line holds TOML other than a comment
};

Layout scan(std::string_view t) {
  Layout out;
  enum class S { kNormal, kBasic, kLiteral, kMlBasic, kMlLiteral };
  S s = S::kNormal;
  int depth = 0;  // [ and { of values
  std::size_t line = 0;
  bool at_line_start = true;
  out.line_start.push_back(0);
  out.content.push_back(false);
  for (std::size_t i = 0; i < t.size(); ++i) {
    const char c = t[i];
    if (c == '\n') {
      ++line;
      out.line_start.push_back(i + 1);
      out.content.push_back(s == S::kMlBasic || s == S::kMlLiteral);
      at_line_start = true;
      continue;
    }
    if (s == S::kBasic) {
      if (c == '\\') ++i;
      else if (c == '"') s = S::kNormal;
      continue;
    }
    if (s == S::kLiteral) {
      if (c == '\'') s = S::kNormal;
      continue;
    }
    if (s == S::kMlBasic) {
      if (c == '\\') ++i;
      else if (t.substr(i, 3) == "\"\"\"") {
        i += 2;
        while (i + 1 < t.size() && t[i + 1] == '"') ++i;  // up to two quotes end the content
        s = S::kNormal;
      }
      continue;
    }
    if (s == S::kMlLiteral) {
      if (t.substr(i, 3) == "'''") {
        i += 2;
        while (i + 1 < t.size() && t[i + 1] == '\'') ++i;
        s = S::kNormal;
      }
      continue;
    }
    if (c == ' ' || c == '\t' || c == '\r') continue;
    if (c == '#') {
      while (i + 1 < t.size() && t[i + 1] != '\n') ++i;
      continue;
    }
    out.content[line] = true;
    if (at_line_start && depth == 0 && c == '[') {
      const bool array = i + 1 < t.size() && t[i + 1] == '[';
      const std::size_t b = i + (array ? 2 : 1);
      std::size_t e = b;
      // The header's end: the first ']' outside quotes.
      char q = 0;
      for (; e < t.size() && t[e] != '\n'; ++e) {
        if (q != 0) {
          if (t[e] == q) q = 0;
        } else if (t[e] == '"' || t[e] == '\'') q = t[e];
        else if (t[e] == ']') break;
      }
      Header h{line, array ? std::vector<std::string>{} : header_path(t.substr(b, e - b))};
      out.headers.push_back(h);
      i = e + (array ? 1 : 0);
      at_line_start = false;
      continue;
    }
    at_line_start = false;
    if (c == '"') s = t.substr(i, 3) == "\"\"\"" ? (i += 2, S::kMlBasic) : S::kBasic;
    else if (c == '\'') s = t.substr(i, 3) == "'''" ? (i += 2, S::kMlLiteral) : S::kLiteral;
    else if (c == '[' || c == '{') ++depth;
    else if ((c == ']' || c == '}') && depth > 0) --depth;
  }
  return out;
}

bool is_bare_key(const std::string& k) {
  if (k.empty()) return false;
  for (char c : k)
    if (!((c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' ||
          c == '-'))
      return false;
  return true;
}

std::string key_text(const std::string& k) {
  if (is_bare_key(k)) return k;
  std::string q = "\"";
  for (char c : k) {
    if (c == '"' || c == '\\') q += '\\';
    q += c;
  }
  return q + "\"";
}

// The document without mount.NAME.model, for the comparison of before and after.
toml::table without_model(toml::table t, const std::string& mount_name) {
  if (toml::table* mounts = t["mount"].as_table())
    if (toml::table* m = (*mounts)[mount_name].as_table()) m->erase("model");
  return t;
}

}  // namespace

std::string model_term_problem(PointingTerm t, double v) {
  if (!std::isfinite(v)) return "must be a finite number";
  if (is_scale(t)) {
    if (std::fabs(v) > kMaxModelScale)
      return fmt::format("must be within -{0}..{0} (a scale, dimensionless), got {1}",
                         kMaxModelScale, v);
  } else if (std::fabs(v) > kMaxModelAngleDeg) {
    return fmt::format("must be within -{0}..{0} deg, got {1}", kMaxModelAngleDeg, v);
  }
  return "";
}

std::string term_names(MountType type) {
  std::string s;
  for (int i = 0; i < kPointingTermCount; ++i)
    s += (i ? ", " : "") + std::string(pointing_term_name(static_cast<PointingTerm>(i), type));
  return s;
}

std::vector<std::pair<std::string, double>> split_term_list(std::string_view list,
                                                            const std::string& option) {
  std::vector<std::pair<std::string, double>> out;
  const auto bad = [&](std::string_view item, const std::string& why) {
    return InputError(
        fmt::format("{}: \"{}\": {} (expected NAME=VALUE,NAME=VALUE,..., e.g. "
                    "IA=1.3,IE=-0.4)",
                    option, item, why));
  };
  if (trim(list).empty()) throw bad(list, "no terms");
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = list.find(',', start);
    const std::string_view item = trim(list.substr(start, comma - start));
    const std::size_t eq = item.find('=');
    if (eq == std::string_view::npos) throw bad(item, "no '='");
    const std::string name(trim(item.substr(0, eq)));
    double v = 0;
    if (name.empty()) throw bad(item, "no term name");
    if (!parse_double(trim(item.substr(eq + 1)), &v)) throw bad(item, "the value is not a number");
    for (const auto& [n, x] : out)
      if (iequals(n, name)) throw bad(item, "term " + name + " given twice");
    out.emplace_back(name, v);
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return out;
}

PointingModel terms_for_type(const std::vector<std::pair<std::string, double>>& terms,
                             MountType type, const std::string& option) {
  PointingModel m;
  for (const auto& [name, v] : terms) {
    const auto named = pointing_term_from_name(name.c_str(), type);
    if (!named)
      throw InputError(fmt::format("{}: unknown term \"{}\" for a {} mount ({})", option, name,
                                   to_string(type), term_names(type)));
    const PointingTerm t = *named;
    const std::string why = model_term_problem(t, v);
    if (!why.empty())
      throw InputError(fmt::format("{}: {}={}: {}", option, pointing_term_name(t, type), v, why));
    m.set(t, v);
  }
  return m;
}

PointingModel parse_term_list(std::string_view list, MountType type, const std::string& option) {
  return terms_for_type(split_term_list(list, option), type, option);
}

std::string format_term_list(const PointingModel& m, MountType type) {
  std::string s;
  for (int i = 0; i < kPointingTermCount; ++i) {
    const auto t = static_cast<PointingTerm>(i);
    if (!m.has(t)) continue;
    s += fmt::format("{}{}={}", s.empty() ? "" : ",", pointing_term_name(t, type),
                     value_text(m, i));
  }
  return s;
}

std::string model_table_text(const std::string& mount_name, MountType type, const PointingModel& m,
                             const ModelInfo& info) {
  std::string s = fmt::format("[mount.{}.model]\n", key_text(mount_name));
  s += "# pointing model (docs/pointing-model.md): terms in deg, scales dimensionless\n";
  if (info.fitted) {
    char t[40];
    format_iso8601(*info.fitted, 0, t, sizeof t);
    s += fmt::format("fitted_utc = \"{}\"\n", t);
  }
  if (info.rms_arcsec) s += fmt::format("rms_arcsec = {}\n", *info.rms_arcsec);
  if (info.sightings) s += fmt::format("sightings = {}\n", *info.sightings);
  s += fmt::format("primary_home_switch = {}\n", info.primary_home_switch ? "true" : "false");
  for (int i = 0; i < kPointingTermCount; ++i) {
    const auto t = static_cast<PointingTerm>(i);
    if (m.has(t)) s += fmt::format("{} = {}\n", pointing_term_name(t, type), value_text(m, i));
  }
  return s;
}

std::string replace_mount_model(std::string_view text, const std::string& display_name,
                                const std::string& mount_name, const PointingModel& m,
                                const ModelInfo& info) {
  const MountSet before = parse_mounts(text, display_name);
  const auto it = before.mounts.find(mount_name);
  if (it == before.mounts.end())
    throw InputError(
        fmt::format("{}: no [mount.{}] to store the model in", display_name, key_text(mount_name)));
  const MountType type = it->second.config.type;
  const Layout lay = scan(text);
  const auto line_at = [&](std::size_t l) {
    return l < lay.line_start.size() ? lay.line_start[l] : text.size();
  };
  const auto is_mount = [&](const Header& h, bool model) {
    return h.path.size() >= 2 && h.path[0] == "mount" && h.path[1] == mount_name &&
           (!model || (h.path.size() == 3 && h.path[2] == "model"));
  };
  std::string table = model_table_text(mount_name, type, m, info);
  std::string out;
  std::size_t model_h = lay.headers.size(), last_h = lay.headers.size();
  for (std::size_t k = 0; k < lay.headers.size(); ++k) {
    if (is_mount(lay.headers[k], true)) model_h = k;
    if (is_mount(lay.headers[k], false)) last_h = k;
  }
  if (model_h < lay.headers.size()) {
    // Replace the table's lines up to its last line of content: the blank lines and comments
    // before the next header stay with what follows.
    const std::size_t from = lay.headers[model_h].line;
    const std::size_t next = model_h + 1 < lay.headers.size() ? lay.headers[model_h + 1].line
                                                              : lay.line_start.size();
    std::size_t last = from;
    for (std::size_t l = from; l < next; ++l)
      if (lay.content[l]) last = l;
    out = std::string(text.substr(0, line_at(from))) + table +
          std::string(text.substr(std::min(line_at(last + 1), text.size())));
  } else if (it->second.model.table) {
    throw InputError(fmt::format(
        "{}: mount.{}.model is not a [mount.{}.model] table (inline or dotted keys): write it "
        "as one to have it replaced",
        display_name, key_text(mount_name), key_text(mount_name)));
  } else if (last_h < lay.headers.size()) {
    // After the last line of content of the mount's last table.
    const std::size_t from = lay.headers[last_h].line;
    const std::size_t next = last_h + 1 < lay.headers.size() ? lay.headers[last_h + 1].line
                                                             : lay.line_start.size();
    std::size_t last = from;
    for (std::size_t l = from; l < next; ++l)
      if (lay.content[l]) last = l;
    std::string head(text.substr(0, std::min(line_at(last + 1), text.size())));
    if (!head.empty() && head.back() != '\n') head += '\n';
    const std::string tail(text.substr(std::min(line_at(last + 1), text.size())));
    out = head + "\n" + table + (tail.empty() || tail.front() == '\n' ? "" : "\n") + tail;
  } else {
    std::string head(text);
    if (!head.empty() && head.back() != '\n') head += '\n';
    out = head + (head.empty() ? "" : "\n") + table;
  }

  // The check: the same document but for the model, and the model read back as given.
  const auto refused = [&](const std::string& why) {
    return InputError(fmt::format("{}: cannot store the model of mount {} in this file: {}",
                                  display_name, mount_name, why));
  };
  toml::table t_before = detail::parse_toml(text, display_name), t_after;
  try {
    t_after = toml::parse(out, display_name);
  } catch (const toml::parse_error& e) {
    throw refused(fmt::format("the edited text does not parse ({})", e.description()));
  }
  if (without_model(t_before, mount_name) != without_model(t_after, mount_name))
    throw refused("the edit would change more than the model");
  const MountSet back_set = parse_mounts(out, display_name);
  const NamedMount& back = back_set.mounts.at(mount_name);
  if (back.config.model.present != m.present || !back.model.table)
    throw refused("the model does not read back");
  for (int i = 0; i < kPointingTermCount; ++i)
    if (m.has(static_cast<PointingTerm>(i)) && back.config.model.value[i] != m.value[i])
      throw refused("the model does not read back");
  ModelInfo want = info;
  want.table = true;
  if (!(back.model == want)) throw refused("the model's fit data does not read back");
  return out;
}

void write_mount_model(const std::filesystem::path& path, const std::string& mount_name,
                       const PointingModel& m, const ModelInfo& info) {
  const std::string name = path.string();
  const std::string text = replace_mount_model(read_file_text(path, "a TOML file"), name,
                                               mount_name, m, info);
  const std::string tmp = name + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (f == nullptr) throw RuntimeError(name + ": cannot create " + tmp);
  bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  struct stat st {};
  if (::stat(name.c_str(), &st) == 0) ok = ::fchmod(fileno(f), st.st_mode & 07777) == 0 && ok;
  ok = std::fflush(f) == 0 && ::fsync(fileno(f)) == 0 && ok;
  ok = std::fclose(f) == 0 && ok;
  if (!ok) {
    std::remove(tmp.c_str());
    throw RuntimeError(name + ": write error");
  }
  if (std::rename(tmp.c_str(), name.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw RuntimeError(name + ": cannot rename " + tmp + " into place");
  }
}

}  // namespace lazo::host
