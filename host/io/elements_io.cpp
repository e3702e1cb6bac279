// Element files: format detection by content, file reading with one-line errors, and the
// adapter from core's TleReader (errors as values) to InputError.
#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "lazo/base/text.hpp"
#include "lazo/elements/tle.hpp"
#include "lazo/host/io/celestrak.hpp"
#include "lazo/host/io/elements_io.hpp"
#include "lazo/host/io/errors.hpp"
#include "lazo/host/io/read_file.hpp"

namespace lazo::host {
namespace {

bool istarts_with(std::string_view s, std::string_view prefix) {
  return s.size() >= prefix.size() && iequals(s.substr(0, prefix.size()), prefix);
}

std::string_view strip_bom(std::string_view text) {
  if (text.size() >= 3 && text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
  return text;
}

// The first `n` non-blank lines (without line ends).
std::vector<std::string_view> first_lines(std::string_view text, std::size_t n) {
  std::vector<std::string_view> out;
  std::size_t p = 0;
  while (p < text.size() && out.size() < n) {
    std::size_t e = p;
    while (e < text.size() && text[e] != '\n' && text[e] != '\r') ++e;
    const std::string_view line = text.substr(p, e - p);
    if (!trim(line).empty()) out.push_back(line);
    p = e + 1;
  }
  return out;
}

constexpr std::string_view kOmmKeywords[] = {
    "OBJECT_NAME",         "OBJECT_ID",      "EPOCH",          "MEAN_MOTION",
    "ECCENTRICITY",        "INCLINATION",    "RA_OF_ASC_NODE", "ARG_OF_PERICENTER",
    "MEAN_ANOMALY",        "NORAD_CAT_ID",   "BSTAR",          "MEAN_MOTION_DOT",
    "CLASSIFICATION_TYPE", "ELEMENT_SET_NO", "REV_AT_EPOCH",
};

bool is_csv_header(std::string_view line) {
  if (line.find(',') == std::string_view::npos) return false;
  std::size_t p = 0;
  while (p <= line.size()) {
    std::size_t e = line.find(',', p);
    if (e == std::string_view::npos) e = line.size();
    std::string_view cell = trim(line.substr(p, e - p));
    if (cell.size() >= 2 && cell.front() == '"' && cell.back() == '"')
      cell = cell.substr(1, cell.size() - 2);
    for (const auto k : kOmmKeywords)
      if (iequals(cell, k)) return true;
    p = e + 1;
  }
  return false;
}

bool starts_tle_line(std::string_view line, char digit) {
  return line.size() >= 2 && line[0] == digit && line[1] == ' ';
}

// For messages: the start of the first line, quoted and cut.
std::string first_line_quoted(std::string_view text) {
  const auto lines = first_lines(text, 1);
  std::string_view l = lines.empty() ? std::string_view{} : trim(lines[0]);
  const bool cut = l.size() > 40;
  if (cut) l = l.substr(0, 37);
  std::string out = "\"";
  for (const char c : l) out.push_back((static_cast<unsigned char>(c) < 0x20) ? '?' : c);
  return out + (cut ? "...\"" : "\"");
}

// "27-33: eccentricity: ..." (or "2:27-33: ..." should core prefix the TLE's own line
// number) -> the text after any such line prefix.
std::string_view without_tle_line_prefix(std::string_view d) {
  std::size_t i = 0;
  while (i < d.size() && d[i] >= '0' && d[i] <= '9') ++i;
  if (i > 0 && i + 1 < d.size() && d[i] == ':' && d[i + 1] >= '0' && d[i + 1] <= '9')
    d.remove_prefix(i + 1);
  return d;
}

}  // namespace

std::string_view to_string(ElementFormat format) {
  switch (format) {
    case ElementFormat::kTle: return "TLE";
    case ElementFormat::kOmmCsv: return "OMM CSV";
    case ElementFormat::kOmmJson: return "OMM JSON";
    case ElementFormat::kOmmXml: return "OMM XML";
  }
  return "?";
}

std::optional<ElementFormat> element_format_from_name(std::string_view name) {
  name = trim(name);
  if (istarts_with(name, "omm-") || istarts_with(name, "omm_")) name.remove_prefix(4);
  for (const auto n : {"tle", "3le", "2le", "txt"})
    if (iequals(name, n)) return ElementFormat::kTle;
  if (iequals(name, "csv")) return ElementFormat::kOmmCsv;
  if (iequals(name, "json")) return ElementFormat::kOmmJson;
  if (iequals(name, "xml")) return ElementFormat::kOmmXml;
  return std::nullopt;
}

std::optional<ElementFormat> detect_element_format(std::string_view text) {
  text = strip_bom(text);
  const std::string_view t = trim(text);
  if (t.empty()) return std::nullopt;
  if (t.front() == '[' || t.front() == '{') return ElementFormat::kOmmJson;
  if (t.front() == '<') return ElementFormat::kOmmXml;
  const auto lines = first_lines(text, 2);
  if (starts_tle_line(lines[0], '1') || starts_tle_line(lines[0], '2') ||
      starts_tle_line(lines[0], '0'))
    return ElementFormat::kTle;
  if (is_csv_header(lines[0])) return ElementFormat::kOmmCsv;
  if (lines.size() > 1 && starts_tle_line(lines[1], '1')) return ElementFormat::kTle;
  return std::nullopt;
}

namespace {
// Line n (1-based) of text, without its line end.
std::string_view line_of(std::string_view text, std::uint32_t n) {
  std::size_t p = 0;
  for (std::uint32_t i = 1; i < n && p < text.size(); ++i) {
    const std::size_t e = text.find('\n', p);
    if (e == std::string_view::npos) return {};
    p = e + 1;
  }
  std::size_t e = text.find('\n', p);
  if (e == std::string_view::npos) e = text.size();
  std::string_view l = text.substr(p, e - p);
  if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
  return l;
}

// Who the bad set at `line` is: the catalog number of its line 1/2 and the name line before.
void identify(std::string_view text, std::uint32_t line, SkippedSet* s) {
  std::uint32_t first = line;  // line 1 of the set
  std::string_view l = line_of(text, line);
  if (starts_tle_line(l, '2') && line > 1 && starts_tle_line(line_of(text, line - 1), '1'))
    first = line - 1;
  const std::string_view l1 = line_of(text, first);
  if ((starts_tle_line(l1, '1') || starts_tle_line(l1, '2')) && l1.size() >= 7) {
    char five[5];
    for (std::size_t i = 0; i < 5; ++i) five[i] = l1[2 + i] == ' ' ? '0' : l1[2 + i];
    if (const auto id = parse_alpha5(five)) s->norad_id = *id;
  }
  if (first > 1) {
    std::string_view n = trim(line_of(text, first - 1));
    if (!n.empty() && !starts_tle_line(n, '1') && !starts_tle_line(n, '2')) {
      if (n.size() >= 2 && n[0] == '0' && n[1] == ' ') n.remove_prefix(2);
      s->name = std::string(trim(n));
    }
  }
}
}  // namespace

std::vector<ElementSet> parse_tle_text(std::string_view text, std::string_view display_name,
                                       const ReadOptions& options) {
  text = strip_bom(text);
  TleOptions topt;
  topt.verify_checksum = options.verify_checksum;
  topt.allow_trailing_text = options.allow_trailing_text;
  TleReader reader(text.data(), text.size(), topt);
  std::vector<ElementSet> out;
  out.reserve(static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')) / 2 +
              1);  // >= 2 lines a set
  for (;;) {
    const auto r = reader.next();
    if (r) {
      out.push_back(*r);
      continue;
    }
    if (r.error().end) return out;
    const std::uint32_t line = r.error().line;
    char buf[160];
    const std::size_t n = describe(r.error().error, buf, sizeof buf);
    std::string message = fmt::format("{}:{}:{}", display_name, line,
                                      without_tle_line_prefix(std::string_view(buf, n)));
    if (options.skipped == nullptr) throw InputError(message);
    SkippedSet s;
    s.message = std::move(message);
    identify(text, line, &s);
    options.skipped->push_back(std::move(s));
  }
}

std::vector<ElementSet> read_elements_text(std::string_view text, std::string_view display_name,
                                           const ReadOptions& options) {
  if (text.empty()) throw InputError(fmt::format("{}: empty file", display_name));
  text = strip_bom(text);
  const std::string_view t = trim(text);
  if (t.empty())
    throw InputError(fmt::format("{}: only blank lines, no element sets", display_name));
  std::optional<ElementFormat> format = options.format;
  if (!format) {
    if (istarts_with(t, "<!doctype html") || istarts_with(t, "<html"))
      throw InputError(fmt::format(
          "{}: an HTML page, not an element file (wrong URL, or an error or login page?)",
          display_name));
    format = detect_element_format(text);
    if (!format && istarts_with(t, "CCSDS_OMM_VERS"))
      throw InputError(fmt::format(
          "{}: OMM in KVN (keyword = value) form is not supported; use OMM CSV, JSON or XML",
          display_name));
  }
  if (!format)
    throw InputError(fmt::format(
        "{}: not an element file (expected TLE, OMM CSV, OMM JSON or OMM XML); it starts {}",
        display_name, first_line_quoted(text)));
  std::vector<ElementSet> sets;
  switch (*format) {
    case ElementFormat::kTle: sets = parse_tle_text(text, display_name, options); break;
    case ElementFormat::kOmmCsv: sets = parse_omm_csv(text, display_name, options.skipped); break;
    case ElementFormat::kOmmJson: sets = parse_omm_json(text, display_name, options.skipped); break;
    case ElementFormat::kOmmXml: sets = parse_omm_xml(text, display_name, options.skipped); break;
  }
  if (sets.empty() && options.skipped != nullptr && !options.skipped->empty())
    throw InputError(options.skipped->front().message);
  if (sets.empty())
    throw InputError(
        fmt::format("{}: no element sets in this {} file", display_name, to_string(*format)));
  return sets;
}

std::vector<ElementSet> read_elements(const std::filesystem::path& path,
                                      const ReadOptions& options) {
  namespace fs = std::filesystem;
  const std::string name = path.string();
  if (is_celestrak_source(name))
    return read_celestrak_source(name, options);  // celestrak:GROUP (celestrak.hpp)
  const std::string text = read_file_text(path, "an element file");
  return read_elements_text(text, name, options);
}

}  // namespace lazo::host
