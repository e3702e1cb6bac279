// Writers: OMM CSV / JSON / XML and TLE text for a sequence of ElementSet.
// Numbers are written with std::to_chars' shortest round-trip form, so reading the output
// back gives bit-identical doubles; EPOCH carries all 6 fractional digits of the Instant.
#include <fmt/format.h>

#include <array>
#include <charconv>
#include <cstdint>
#include <iterator>
#include <string>
#include <string_view>

#include "lazo/base/text.hpp"
#include "lazo/elements/tle.hpp"
#include "lazo/host/io/elements_io.hpp"
#include "lazo/host/io/errors.hpp"
#include "lazo/time/instant.hpp"

namespace lazo::host {
namespace {

constexpr bool is_digit(char c) { return c >= '0' && c <= '9'; }

struct Num {
  std::array<char, 32> buf{};
  std::size_t len = 0;
  explicit Num(double v) {
    len = static_cast<std::size_t>(std::to_chars(buf.data(), buf.data() + buf.size(), v).ptr -
                                   buf.data());
  }
  [[nodiscard]] std::string_view view() const { return {buf.data(), len}; }
  // JSON readers take "-0" for the integer 0 and lose the sign; "-0.0" keeps it.
  [[nodiscard]] std::string_view json() const {
    return view() == "-0" ? std::string_view("-0.0") : view();
  }
};

// "2026-08-22T12:30:24.433632" (no zone letter: CelesTrak's form; python-sgp4 needs it).
std::string epoch_text(Instant t) {
  char buf[kIsoBufferSize];
  std::size_t n = format_iso8601(t, 6, buf, sizeof buf);
  if (n > 0 && buf[n - 1] == 'Z') --n;
  return std::string(buf, n);
}

// Replaces invalid UTF-8 (e.g. Latin-1 names from an old TLE file) by U+FFFD, so JSON and XML
// output stays well-formed.
std::string valid_utf8(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  std::size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    std::size_t len = 0;
    if (c < 0x80) len = 1;
    else if (c >= 0xC2 && c <= 0xDF) len = 2;
    else if (c >= 0xE0 && c <= 0xEF) len = 3;
    else if (c >= 0xF0 && c <= 0xF4) len = 4;
    bool ok = len > 0 && i + len <= s.size();
    for (std::size_t k = 1; ok && k < len; ++k)
      ok = (static_cast<unsigned char>(s[i + k]) & 0xC0u) == 0x80u;
    if (ok && len == 3) {
      const auto c1 = static_cast<unsigned char>(s[i + 1]);
      ok = !(c == 0xE0 && c1 < 0xA0) && !(c == 0xED && c1 >= 0xA0);  // overlong, surrogates
    } else if (ok && len == 4) {
      const auto c1 = static_cast<unsigned char>(s[i + 1]);
      ok = !(c == 0xF0 && c1 < 0x90) && !(c == 0xF4 && c1 >= 0x90);
    }
    if (ok) {
      out.append(s.substr(i, len));
      i += len;
    } else {
      out += "\xEF\xBF\xBD";
      ++i;
    }
  }
  return out;
}

std::string json_string(std::string_view s) {
  std::string out = "\"";
  for (const char c : valid_utf8(s)) {
    const auto u = static_cast<unsigned char>(c);
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      default:
        if (u < 0x20) out += fmt::format("\\u{:04x}", u);
        else out.push_back(c);
    }
  }
  out.push_back('"');
  return out;
}

std::string xml_text(std::string_view s) {
  std::string out;
  for (const char c : valid_utf8(s)) {
    const auto u = static_cast<unsigned char>(c);
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      default:
        // XML 1.0 allows no C0 control but tab, LF, CR.
        if (u < 0x20 && c != '\t' && c != '\n' && c != '\r') out += "\xEF\xBF\xBD";
        else out.push_back(c);
    }
  }
  return out;
}

std::string csv_field(std::string_view s) {
  const bool quote = s.find_first_of(",\"\r\n") != std::string_view::npos ||
                     (!s.empty() && (s.front() == ' ' || s.back() == ' '));
  if (!quote) return std::string(s);
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"') out.push_back('"');
    out.push_back(c);
  }
  out.push_back('"');
  return out;
}

// An international designator is ASCII ("1998-067A"): any other byte (from a damaged TLE) is
// written as '?', one byte for one, so that the OBJECT_ID stays within the 15 bytes the readers
// accept (U+FFFD would triple it and lazo could not read back what it wrote).
std::string ascii_designator(std::string s) {
  for (char& c : s)
    if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7F) c = '?';
  return s;
}

// The 17 values of one element set, as text, in CelesTrak's column order.
struct OmmRow {
  std::string name, object_id, epoch;
  Num mean_motion, eccentricity, inclination, raan, arg_pericenter, mean_anomaly;
  unsigned ephemeris_type;
  char classification;
  std::uint32_t norad, element_set_no, rev_at_epoch;
  Num bstar, ndot, nddot;

  explicit OmmRow(const ElementSet& e)
      : name(trim(field_view(e.name))),
        object_id(ascii_designator(omm_object_id(field_view(e.intl_designator)))),
        epoch(epoch_text(e.epoch)),
        mean_motion(e.mean_motion_rev_day),
        eccentricity(e.eccentricity),
        inclination(e.inclination_deg),
        raan(e.raan_deg),
        arg_pericenter(e.arg_perigee_deg),
        mean_anomaly(e.mean_anomaly_deg),
        ephemeris_type(e.ephemeris_type),
        classification(e.classification == '\0' ? 'U' : e.classification),
        norad(e.norad_id),
        element_set_no(e.element_set_no),
        rev_at_epoch(e.rev_at_epoch),
        bstar(e.bstar_per_earth_radii),
        ndot(e.mean_motion_dot_rev_day2),
        nddot(e.mean_motion_ddot_rev_day3) {}
};

std::string display(const ElementSet& e) {
  const std::string_view name = trim(field_view(e.name));
  if (name.empty()) return fmt::format("NORAD {}", e.norad_id);
  return fmt::format("{} ({})", name, e.norad_id);
}

}  // namespace

std::string omm_object_id(std::string_view designator) {
  const std::string_view d = trim(designator);
  // TLE form: YYNNNP{1,3}, e.g. "98067A", "26067CY".
  if (d.size() >= 6 && d.size() <= 8 && is_digit(d[0]) && is_digit(d[1]) && is_digit(d[2]) &&
      is_digit(d[3]) && is_digit(d[4])) {
    bool letters = true;
    for (std::size_t i = 5; i < d.size(); ++i)
      letters = letters && ((d[i] >= 'A' && d[i] <= 'Z') || (d[i] >= 'a' && d[i] <= 'z'));
    if (letters) {
      const int yy = (d[0] - '0') * 10 + (d[1] - '0');
      return fmt::format("{}{}-{}", yy >= 57 ? "19" : "20", d.substr(0, 2), d.substr(2));
    }
  }
  return std::string(d);
}

std::string format_omm_csv(std::span<const ElementSet> sets) {
  std::string out =
      "OBJECT_NAME,OBJECT_ID,EPOCH,MEAN_MOTION,ECCENTRICITY,INCLINATION,RA_OF_ASC_NODE,"
      "ARG_OF_PERICENTER,MEAN_ANOMALY,EPHEMERIS_TYPE,CLASSIFICATION_TYPE,NORAD_CAT_ID,"
      "ELEMENT_SET_NO,REV_AT_EPOCH,BSTAR,MEAN_MOTION_DOT,MEAN_MOTION_DDOT\n";
  auto it = std::back_inserter(out);
  for (const ElementSet& e : sets) {
    const OmmRow r(e);
    fmt::format_to(it, "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", csv_field(r.name),
                   csv_field(r.object_id), r.epoch, r.mean_motion.view(), r.eccentricity.view(),
                   r.inclination.view(), r.raan.view(), r.arg_pericenter.view(),
                   r.mean_anomaly.view(), r.ephemeris_type, r.classification, r.norad,
                   r.element_set_no, r.rev_at_epoch, r.bstar.view(), r.ndot.view(), r.nddot.view());
  }
  return out;
}

std::string format_omm_json(std::span<const ElementSet> sets) {
  if (sets.empty()) return "[]\n";
  std::string out = "[\n";
  auto it = std::back_inserter(out);
  bool first = true;
  for (const ElementSet& e : sets) {
    const OmmRow r(e);
    if (!first) out += ",\n";
    first = false;
    fmt::format_to(it,
                   "    {{\n"
                   "        \"OBJECT_NAME\": {},\n"
                   "        \"OBJECT_ID\": {},\n"
                   "        \"EPOCH\": \"{}\",\n"
                   "        \"MEAN_MOTION\": {},\n"
                   "        \"ECCENTRICITY\": {},\n"
                   "        \"INCLINATION\": {},\n"
                   "        \"RA_OF_ASC_NODE\": {},\n"
                   "        \"ARG_OF_PERICENTER\": {},\n"
                   "        \"MEAN_ANOMALY\": {},\n"
                   "        \"EPHEMERIS_TYPE\": {},\n"
                   "        \"CLASSIFICATION_TYPE\": \"{}\",\n"
                   "        \"NORAD_CAT_ID\": {},\n"
                   "        \"ELEMENT_SET_NO\": {},\n"
                   "        \"REV_AT_EPOCH\": {},\n"
                   "        \"BSTAR\": {},\n"
                   "        \"MEAN_MOTION_DOT\": {},\n"
                   "        \"MEAN_MOTION_DDOT\": {}\n"
                   "    }}",
                   json_string(r.name), json_string(r.object_id), r.epoch, r.mean_motion.json(),
                   r.eccentricity.json(), r.inclination.json(), r.raan.json(),
                   r.arg_pericenter.json(), r.mean_anomaly.json(), r.ephemeris_type,
                   r.classification, r.norad, r.element_set_no, r.rev_at_epoch, r.bstar.json(),
                   r.ndot.json(), r.nddot.json());
  }
  out += "\n]\n";
  return out;
}

std::string format_omm_xml(std::span<const ElementSet> sets, std::optional<Instant> creation_date) {
  std::string out =
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<ndm xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
      "xsi:noNamespaceSchemaLocation=\"https://sanaregistry.org/r/ndmxml_unqualified/"
      "ndmxml-2.0.0-master-2.0.xsd\">\n";
  const std::string created = creation_date ? epoch_text(*creation_date) : std::string{};
  auto it = std::back_inserter(out);
  for (const ElementSet& e : sets) {
    const OmmRow r(e);
    fmt::format_to(it,
                   "  <omm id=\"CCSDS_OMM_VERS\" version=\"2.0\">\n"
                   "    <header>\n"
                   "      {}\n"
                   "      <ORIGINATOR>lazo</ORIGINATOR>\n"
                   "    </header>\n"
                   "    <body>\n"
                   "      <segment>\n"
                   "        <metadata>\n"
                   "          <OBJECT_NAME>{}</OBJECT_NAME>\n"
                   "          <OBJECT_ID>{}</OBJECT_ID>\n"
                   "          <CENTER_NAME>EARTH</CENTER_NAME>\n"
                   "          <REF_FRAME>TEME</REF_FRAME>\n"
                   "          <TIME_SYSTEM>UTC</TIME_SYSTEM>\n"
                   "          <MEAN_ELEMENT_THEORY>{}</MEAN_ELEMENT_THEORY>\n"
                   "        </metadata>\n"
                   "        <data>\n"
                   "          <meanElements>\n"
                   "            <EPOCH>{}</EPOCH>\n"
                   "            <MEAN_MOTION>{}</MEAN_MOTION>\n"
                   "            <ECCENTRICITY>{}</ECCENTRICITY>\n"
                   "            <INCLINATION>{}</INCLINATION>\n"
                   "            <RA_OF_ASC_NODE>{}</RA_OF_ASC_NODE>\n"
                   "            <ARG_OF_PERICENTER>{}</ARG_OF_PERICENTER>\n"
                   "            <MEAN_ANOMALY>{}</MEAN_ANOMALY>\n"
                   "          </meanElements>\n"
                   "          <tleParameters>\n"
                   "            <EPHEMERIS_TYPE>{}</EPHEMERIS_TYPE>\n"
                   "            <CLASSIFICATION_TYPE>{}</CLASSIFICATION_TYPE>\n"
                   "            <NORAD_CAT_ID>{}</NORAD_CAT_ID>\n"
                   "            <ELEMENT_SET_NO>{}</ELEMENT_SET_NO>\n"
                   "            <REV_AT_EPOCH>{}</REV_AT_EPOCH>\n"
                   "            <BSTAR>{}</BSTAR>\n"
                   "            <MEAN_MOTION_DOT>{}</MEAN_MOTION_DOT>\n"
                   "            <MEAN_MOTION_DDOT>{}</MEAN_MOTION_DDOT>\n"
                   "          </tleParameters>\n"
                   "        </data>\n"
                   "      </segment>\n"
                   "    </body>\n"
                   "  </omm>\n",
                   created.empty() ? std::string("<CREATION_DATE/>")
                                   : fmt::format("<CREATION_DATE>{}</CREATION_DATE>", created),
                   xml_text(r.name), xml_text(r.object_id),
                   e.ephemeris_type == 4 ? "SGP4-XP" : "SGP4", r.epoch, r.mean_motion.view(),
                   r.eccentricity.view(), r.inclination.view(), r.raan.view(),
                   r.arg_pericenter.view(), r.mean_anomaly.view(), r.ephemeris_type,
                   r.classification, r.norad, r.element_set_no, r.rev_at_epoch, r.bstar.view(),
                   r.ndot.view(), r.nddot.view());
  }
  out += "</ndm>\n";
  return out;
}

namespace {

// The name line of a three-line set, "" for no name. A line break in the name (OMM allows
// one) would end the line early: CR and LF are written as '?', one byte for one, as the OMM
// writers do with a damaged OBJECT_ID. Any name the format detection would recognise on its
// own ("0 ...", "1 ...", "2 ...", '<', '[', '{', a CSV header) gets the "0 " prefix of the 3LE
// form: the file stays a TLE file and the reader, which strips one "0 ", reads the name back.
std::string tle_name_line(std::string_view name) {
  if (name.empty()) return {};
  std::string line;
  if (detect_element_format(name).has_value()) line = "0 ";
  for (char c : name) line += (c == '\n' || c == '\r') ? '?' : c;
  line += '\n';
  return line;
}

}  // namespace

std::string format_tle_text(std::span<const ElementSet> sets, bool with_names) {
  std::string out;
  for (const ElementSet& e : sets) {
    const auto lines = format_tle(e);
    if (!lines) {
      const std::int32_t year = to_civil(e.epoch).year;
      std::string why;
      if (e.norad_id > 339'999)
        why = fmt::format(
            "catalog number {} is past the TLE limit 339999 (Alpha-5 Z9999); use an OMM format",
            e.norad_id);
      else if (year < 1957 || year > 2056)
        why = fmt::format("epoch year {} is outside the TLE range 1957..2056", year);
      else if (!(e.eccentricity >= 0 && e.eccentricity < 1))
        why = fmt::format("eccentricity {} is outside [0, 1)", Num(e.eccentricity).view());
      else why = "a value does not fit its fixed TLE columns";
      throw InputError(fmt::format("{}: cannot be written as a TLE: {}", display(e), why));
    }
    if (with_names) out += tle_name_line(trim(field_view(e.name)));
    fmt::format_to(std::back_inserter(out), "{}\n{}\n", lines->line1, lines->line2);
  }
  return out;
}

std::string write_elements(std::span<const ElementSet> sets, ElementFormat format) {
  switch (format) {
    case ElementFormat::kTle: return format_tle_text(sets, true);
    case ElementFormat::kOmmCsv: return format_omm_csv(sets);
    case ElementFormat::kOmmJson: return format_omm_json(sets);
    case ElementFormat::kOmmXml: return format_omm_xml(sets);
  }
  return {};
}

}  // namespace lazo::host
