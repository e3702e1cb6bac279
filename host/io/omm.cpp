// CCSDS OMM readers: CSV, JSON and XML in the shapes CelesTrak GP and Space-Track publish.
// All three collect one record as raw text per OMM keyword, then one converter checks and
// converts it, so the three formats accept and reject exactly the same values with the same
// messages. Only the "where" prefix differs: CSV "file:line", JSON/XML "file:line:column"
// (CelesTrak's JSON and XML put a whole catalog on very few lines).
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <optional>
#include <pugixml.hpp>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "lazo/base/text.hpp"
#include "lazo/host/io/elements_io.hpp"
#include "lazo/host/io/errors.hpp"
#include "lazo/time/instant.hpp"

namespace lazo::host {
namespace {

// ---- OMM keywords -------------------------------------------------------------------------
enum Field : std::size_t {
  kObjectName,
  kObjectId,
  kEpoch,
  kMeanMotion,
  kEccentricity,
  kInclination,
  kRaan,
  kArgPericenter,
  kMeanAnomaly,
  kEphemerisType,
  kClassificationType,
  kNoradCatId,
  kElementSetNo,
  kRevAtEpoch,
  kBstar,
  kMeanMotionDot,
  kMeanMotionDdot,
  // metadata that is checked when present, not stored
  kCenterName,
  kRefFrame,
  kTimeSystem,
  kMeanElementTheory,
  kFieldCount,
};

constexpr std::array<std::string_view, kFieldCount> kFieldNames = {
    "OBJECT_NAME",     "OBJECT_ID",           "EPOCH",
    "MEAN_MOTION",     "ECCENTRICITY",        "INCLINATION",
    "RA_OF_ASC_NODE",  "ARG_OF_PERICENTER",   "MEAN_ANOMALY",
    "EPHEMERIS_TYPE",  "CLASSIFICATION_TYPE", "NORAD_CAT_ID",
    "ELEMENT_SET_NO",  "REV_AT_EPOCH",        "BSTAR",
    "MEAN_MOTION_DOT", "MEAN_MOTION_DDOT",    "CENTER_NAME",
    "REF_FRAME",       "TIME_SYSTEM",         "MEAN_ELEMENT_THEORY",
};

constexpr std::array<Field, 9> kRequired = {kNoradCatId,    kEpoch,       kMeanMotion,
                                            kEccentricity,  kInclination, kRaan,
                                            kArgPericenter, kMeanAnomaly, kBstar};

std::optional<Field> find_field(std::string_view name) {
  name = trim(name);
  for (std::size_t i = 0; i < kFieldCount; ++i)
    if (iequals(name, kFieldNames[i])) return static_cast<Field>(i);
  return std::nullopt;
}

// The offending text for a message: quoted, escaped, cut after 40 characters.
std::string quote_got(std::string_view s) {
  constexpr std::size_t kMax = 40;
  std::string out = "\"";
  const bool cut = s.size() > kMax;
  if (cut) s = s.substr(0, kMax - 3);
  for (const char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out.push_back('\\');
      out.push_back(c);
    } else if (u < 0x20 || u == 0x7f) {
      out += fmt::format("\\x{:02x}", u);
    } else {
      out.push_back(c);
    }
  }
  if (cut) out += "...";
  out.push_back('"');
  return out;
}

// ---- Line and column of a byte offset (LF, CRLF and CR each end one line) -----------------
struct LineCol {
  std::uint32_t line;
  std::uint32_t col;
};
LineCol line_col_at(std::string_view text, std::size_t offset) {
  if (offset > text.size()) offset = text.size();
  std::uint32_t line = 1;
  std::size_t line_start = 0;
  for (std::size_t i = 0; i < offset; ++i) {
    if (text[i] == '\n' || (text[i] == '\r' && (i + 1 >= text.size() || text[i + 1] != '\n'))) {
      ++line;
      line_start = i + 1;
    }
  }
  return {line, static_cast<std::uint32_t>(offset - line_start + 1)};
}

std::string_view strip_bom(std::string_view text) {
  if (text.size() >= 3 && text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
  return text;
}

// ---- One raw record -----------------------------------------------------------------------
enum class Kind : std::uint8_t { kAbsent, kText, kNumber, kNull, kBool, kObject, kArray };

struct RawValue {
  Kind kind = Kind::kAbsent;
  std::string text;        // kText, kNumber (as written), kBool ("true"/"false")
  std::size_t offset = 0;  // byte offset in the input where known (CSV: the row; XML: element)
};

struct RawRecord {
  std::array<RawValue, kFieldCount> v;
  void clear() {
    for (auto& x : v) {
      x.kind = Kind::kAbsent;
      x.text.clear();
      x.offset = 0;
    }
  }
  [[nodiscard]] bool any_known() const {
    for (const auto& x : v)
      if (x.kind != Kind::kAbsent) return true;
    return false;
  }
};

// A rejected record: the message after the "where" prefix, and the field it concerns (to
// locate it), or none for a message about the record as a whole.
struct RecordError {
  std::optional<Field> field;
  std::string message;
};

[[noreturn]] void reject(Field f, std::string_view what) {
  throw RecordError{f, fmt::format("{}: {}", kFieldNames[f], what)};
}

// A rejected record as a SkippedSet: the message, and who it is (NORAD_CAT_ID when it reads as
// a number, OBJECT_NAME) so that asking for it can still be refused.
SkippedSet skipped_record(std::string message, const RawRecord& r) {
  SkippedSet s;
  s.message = std::move(message);
  const RawValue& id = r.v[kNoradCatId];
  if (id.kind == Kind::kText || id.kind == Kind::kNumber) {
    std::uint32_t n = 0;
    const std::string_view t = trim(id.text);
    const auto [q, ec] = std::from_chars(t.data(), t.data() + t.size(), n);
    if (ec == std::errc() && q == t.data() + t.size()) s.norad_id = n;
  }
  if (r.v[kObjectName].kind == Kind::kText) {
    s.name = std::string(trim(r.v[kObjectName].text));
  }
  return s;
}

std::string describe_value(const RawValue& v) {
  switch (v.kind) {
    case Kind::kNull: return "null";
    case Kind::kBool: return v.text;
    case Kind::kObject: return "an object";
    case Kind::kArray: return "an array";
    case Kind::kAbsent: return "nothing";
    case Kind::kText:
    case Kind::kNumber: break;
  }
  return quote_got(v.text);
}

// The text of a scalar field, or nullopt when the field is absent, null or blank.
std::optional<std::string_view> scalar_text(const RawRecord& r, Field f,
                                            std::string_view expected) {
  const RawValue& v = r.v[f];
  switch (v.kind) {
    case Kind::kAbsent:
    case Kind::kNull: return std::nullopt;
    case Kind::kBool:
    case Kind::kObject:
    case Kind::kArray: reject(f, fmt::format("expected {}, got {}", expected, describe_value(v)));
    case Kind::kText:
    case Kind::kNumber: break;
  }
  const std::string_view t = trim(v.text);
  if (t.empty()) return std::nullopt;
  return t;
}

std::string_view required_text(const RawRecord& r, Field f, std::string_view expected) {
  const auto t = scalar_text(r, f, expected);
  if (!t) reject(f, fmt::format("expected {}, got {}", expected, describe_value(r.v[f])));
  return *t;
}

// std::from_chars: locale-independent and correctly rounded. A leading '+' is accepted (it is
// valid in OMM/KVN); inf, nan and hexadecimal are not.
bool to_double(std::string_view s, double* out) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty() || s.front() == '+') return false;
  double v = 0;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v,
                                       std::chars_format::general);
  if (ec != std::errc{} || p != s.data() + s.size() || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

double number(const RawRecord& r, Field f, std::optional<double> fallback = std::nullopt) {
  const auto t = fallback ? scalar_text(r, f, "a number")
                          : std::optional{required_text(r, f, "a number")};
  if (!t) return *fallback;
  double v = 0;
  if (!to_double(*t, &v)) reject(f, fmt::format("expected a number, got {}", quote_got(*t)));
  return v;
}

double number_in(const RawRecord& r, Field f, double lo, double hi, bool hi_open,
                 std::string_view range) {
  const double v = number(r, f);
  if (!(v >= lo && (hi_open ? v < hi : v <= hi)))
    reject(f, fmt::format("{} is out of range {}", trim(r.v[f].text), range));
  return v;
}

// Unsigned integer in [lo, hi]; integral decimals such as "999.0" are accepted.
std::uint64_t integer(const RawRecord& r, Field f, std::uint64_t lo, std::uint64_t hi,
                      std::optional<std::uint64_t> fallback) {
  const auto t = fallback ? scalar_text(r, f, "an integer")
                          : std::optional{required_text(r, f, "an integer")};
  if (!t) return *fallback;
  std::string_view s = *t;
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  std::uint64_t v = 0;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  bool ok = !s.empty() && ec == std::errc{} && p == s.data() + s.size();
  bool out_of_range = false;
  if (!ok) {
    double d = 0;
    if (to_double(*t, &d) && d == std::floor(d)) {
      if (d < 0 || d > 1.8e19) {
        out_of_range = true;
      } else {
        v = static_cast<std::uint64_t>(d);
        ok = true;
      }
    } else if (ec == std::errc::result_out_of_range) {
      out_of_range = true;
    }
  }
  if (out_of_range || (ok && (v < lo || v > hi)))
    reject(f, fmt::format("{} is out of range {}..{}", *t, lo, hi));
  if (!ok) reject(f, fmt::format("expected an integer, got {}", quote_got(*t)));
  return v;
}

// Copies at most cap-1 bytes, never cutting a UTF-8 sequence in half; a cut text is trimmed
// again (a name cut after a space would keep a space that no reader gives back).
void copy_text(std::string_view s, char* dst, std::size_t cap) {
  std::size_t n = s.size() < cap - 1 ? s.size() : cap - 1;
  if (n < s.size())
    while (n > 0 && (static_cast<unsigned char>(s[n]) & 0xC0u) == 0x80u) --n;
  n = trim(s.substr(0, n)).size();  // s is trimmed at the front: only the end can change
  std::memcpy(dst, s.data(), n);
  dst[n] = '\0';
}

// A text field that goes into a NUL-terminated ElementSet array: a NUL byte would end it there
// and silently drop the rest ("ISS \0(ZARYA)" read as "ISS "), so it is refused.
std::optional<std::string_view> text_field(const RawRecord& r, Field f, std::string_view expected) {
  const auto t = scalar_text(r, f, expected);
  if (t && t->find('\0') != std::string_view::npos)
    reject(f, fmt::format("expected {} without NUL bytes, got {}", expected, quote_got(*t)));
  return t;
}

void expect_keyword(const RawRecord& r, Field f, std::initializer_list<std::string_view> allowed) {
  const auto t = scalar_text(r, f, "a name");
  if (!t) return;
  for (const auto a : allowed)
    if (iequals(*t, a)) return;
  std::string list;
  for (const auto a : allowed) list += (list.empty() ? "" : " or ") + std::string(a);
  reject(f, fmt::format("expected {}, got {}", list, quote_got(*t)));
}

ElementSet convert(const RawRecord& r) {
  if (!r.any_known())
    throw RecordError{std::nullopt, "not an OMM record (no keys such as NORAD_CAT_ID, EPOCH)"};
  std::vector<std::string_view> missing;
  for (const Field f : kRequired)
    if (r.v[f].kind == Kind::kAbsent) missing.push_back(kFieldNames[f]);
  if (!missing.empty())
    throw RecordError{std::nullopt,
                      fmt::format("missing {} {}", missing.size() == 1 ? "field" : "fields",
                                  fmt::join(missing, ", "))};

  expect_keyword(r, kCenterName, {"EARTH"});
  expect_keyword(r, kRefFrame, {"TEME"});
  expect_keyword(r, kTimeSystem, {"UTC"});
  expect_keyword(r, kMeanElementTheory, {"SGP4", "SGP4-XP"});

  ElementSet e;
  e.norad_id = static_cast<std::uint32_t>(integer(r, kNoradCatId, 1, 999'999'999, std::nullopt));
  if (const auto name = text_field(r, kObjectName, "a name"))
    copy_text(*name, e.name, kNameCapacity);
  if (const auto id = text_field(r, kObjectId, "a designator")) {
    if (id->size() >= kDesignatorCapacity)
      reject(kObjectId, fmt::format("expected at most {} characters, got {}",
                                    kDesignatorCapacity - 1, quote_got(*id)));
    copy_text(*id, e.intl_designator, kDesignatorCapacity);
  }
  if (const auto c = scalar_text(r, kClassificationType, "U, C or S")) {
    const char u = c->size() == 1 ? ascii_upper(c->front()) : '\0';
    if (u != 'U' && u != 'C' && u != 'S')
      reject(kClassificationType, fmt::format("expected U, C or S, got {}", quote_got(*c)));
    e.classification = u;
  }
  {
    const std::string_view t = required_text(r, kEpoch, "an ISO-8601 time");
    const auto parsed = parse_iso8601(t.data(), t.size());
    if (!parsed) {
      const TimeParseError& pe = parsed.error();
      reject(kEpoch, fmt::format("{} (at character {}), got {}", to_string(pe.code), pe.column,
                                 quote_got(t)));
    }
    e.epoch = *parsed;
  }
  e.mean_motion_rev_day = number(r, kMeanMotion);
  if (!(e.mean_motion_rev_day > 0))
    reject(kMeanMotion, fmt::format("{} is not positive", trim(r.v[kMeanMotion].text)));
  e.eccentricity = number_in(r, kEccentricity, 0.0, 1.0, true, "[0, 1)");
  e.inclination_deg = number_in(r, kInclination, 0.0, 180.0, false, "[0, 180] deg");
  e.raan_deg = number_in(r, kRaan, -360.0, 360.0, false, "[-360, 360] deg");
  e.arg_perigee_deg = number_in(r, kArgPericenter, -360.0, 360.0, false, "[-360, 360] deg");
  e.mean_anomaly_deg = number_in(r, kMeanAnomaly, -360.0, 360.0, false, "[-360, 360] deg");
  e.bstar_per_earth_radii = number(r, kBstar);
  e.mean_motion_dot_rev_day2 = number(r, kMeanMotionDot, 0.0);
  e.mean_motion_ddot_rev_day3 = number(r, kMeanMotionDdot, 0.0);
  e.ephemeris_type = static_cast<std::uint8_t>(integer(r, kEphemerisType, 0, 9, 0));
  e.element_set_no = static_cast<std::uint32_t>(integer(r, kElementSetNo, 0, 4'294'967'295u, 0));
  e.rev_at_epoch = static_cast<std::uint32_t>(integer(r, kRevAtEpoch, 0, 4'294'967'295u, 0));
  return e;
}

// ---- CSV (RFC 4180: quoted fields, "" inside quotes, CRLF/LF/CR) ----------------------------
class CsvScanner {
 public:
  CsvScanner(std::string_view text, std::string_view name) : t_(text), name_(name) {}

  // Reads the next non-blank record; false at the end of the text.
  bool next(std::vector<std::string>* fields, std::size_t* count, std::uint32_t* line,
            std::size_t* offset) {
    while (pos_ < t_.size()) {
      *line = line_;
      *offset = pos_;
      std::size_t n = 0;
      for (;;) {
        if (fields->size() <= n) fields->emplace_back();
        std::string& f = (*fields)[n];
        f.clear();
        read_field(&f);
        ++n;
        if (pos_ < t_.size() && t_[pos_] == ',') {
          ++pos_;
          continue;
        }
        end_line();
        break;
      }
      if (n == 1 && trim((*fields)[0]).empty()) continue;  // blank line
      *count = n;
      return true;
    }
    return false;
  }

 private:
  [[nodiscard]] bool at_line_end() const {
    return pos_ >= t_.size() || t_[pos_] == '\n' || t_[pos_] == '\r';
  }
  void end_line() {
    if (pos_ < t_.size() && t_[pos_] == '\r') {
      ++pos_;
      if (pos_ < t_.size() && t_[pos_] == '\n') ++pos_;
    } else if (pos_ < t_.size() && t_[pos_] == '\n') {
      ++pos_;
    }
    ++line_;
  }
  void read_field(std::string* f) {
    std::size_t p = pos_;
    while (p < t_.size() && (t_[p] == ' ' || t_[p] == '\t')) ++p;
    if (p < t_.size() && t_[p] == '"') {
      const std::uint32_t open_line = line_;
      pos_ = p + 1;
      for (;;) {
        if (pos_ >= t_.size())
          throw InputError(fmt::format("{}:{}: unterminated quoted field", name_, open_line));
        const char c = t_[pos_];
        if (c == '"') {
          if (pos_ + 1 < t_.size() && t_[pos_ + 1] == '"') {
            f->push_back('"');
            pos_ += 2;
            continue;
          }
          ++pos_;
          break;
        }
        if (c == '\n' || (c == '\r' && (pos_ + 1 >= t_.size() || t_[pos_ + 1] != '\n'))) ++line_;
        f->push_back(c);
        ++pos_;
      }
      while (pos_ < t_.size() && (t_[pos_] == ' ' || t_[pos_] == '\t')) ++pos_;
      if (!at_line_end() && t_[pos_] != ',')
        throw InputError(fmt::format("{}:{}: unexpected {} after a closing quote", name_, line_,
                                     quote_got(t_.substr(pos_, 1))));
      return;
    }
    const std::size_t b = pos_;
    while (!at_line_end() && t_[pos_] != ',') ++pos_;
    f->assign(t_.substr(b, pos_ - b));
  }

  std::string_view t_;
  std::string_view name_;
  std::size_t pos_ = 0;
  std::uint32_t line_ = 1;
};

// ---- JSON ---------------------------------------------------------------------------------
// nlohmann's SAX interface: no DOM, numbers arrive with their source text. It reports no
// positions for values, so a rejected record is located afterwards by json_locate().
using Json = nlohmann::json;

struct JsonProblem {
  std::size_t record = 0;      // index of the record (array element)
  std::optional<Field> field;  // key to point at, or the record itself
  std::string key_as_written;
  std::string message;
  bool syntax = false;  // a parse error at byte `offset`
  std::size_t offset = 0;
};

class OmmSax final : public nlohmann::json_sax<Json> {
 public:
  OmmSax(std::vector<ElementSet>* out, bool skip_records)
      : out_(out), skip_records_(skip_records) {}
  std::optional<JsonProblem> problem;
  // With skip_records: the rejected records (reading goes on), each with its raw values.
  std::vector<std::pair<JsonProblem, SkippedSet>> rejected;

  bool null() override { return scalar(Kind::kNull, "", "null"); }
  bool boolean(bool v) override {
    return scalar(Kind::kBool, v ? "true" : "false", v ? "true" : "false");
  }
  bool number_integer(number_integer_t v) override {
    return scalar(Kind::kNumber, fmt::format("{}", v), "a number");
  }
  bool number_unsigned(number_unsigned_t v) override {
    return scalar(Kind::kNumber, fmt::format("{}", v), "a number");
  }
  bool number_float(number_float_t, const string_t& s) override {
    return scalar(Kind::kNumber, s, "a number");
  }
  bool string(string_t& s) override { return scalar(Kind::kText, s, "a string"); }
  bool binary(binary_t&) override { return scalar(Kind::kText, "", "binary data"); }

  bool start_object(std::size_t) override {
    if (depth_ == 0) top_array_ = false;
    ++depth_;
    if (depth_ == record_depth() && (top_array_ || depth_ == 1)) {
      in_record_ = true;
      rec_.clear();
      field_.reset();
      return true;
    }
    return nested(Kind::kObject, "an object");
  }
  bool end_object() override {
    --depth_;
    if (in_record_ && depth_ == record_depth() - 1) {
      in_record_ = false;
      try {
        out_->push_back(convert(rec_));
      } catch (const RecordError& e) {
        JsonProblem p{record_, e.field, e.field ? keys_[*e.field] : std::string{}, e.message};
        if (!skip_records_) {
          problem = std::move(p);
          return false;
        }
        rejected.emplace_back(std::move(p), skipped_record(std::string{}, rec_));
      }
      ++record_;
    }
    return true;
  }
  bool start_array(std::size_t) override {
    if (depth_ == 0) {
      top_array_ = true;
      ++depth_;
      return true;
    }
    ++depth_;
    return nested(Kind::kArray, "an array");
  }
  bool end_array() override {
    --depth_;
    return true;
  }
  bool key(string_t& k) override {
    if (in_record_ && depth_ == record_depth()) {
      field_ = find_field(k);
      if (field_) keys_[*field_] = k;
    }
    return true;
  }
  bool parse_error(std::size_t position, const std::string&,
                   const nlohmann::detail::exception& ex) override {
    std::string what = ex.what();
    // "[json.exception.parse_error.101] parse error at line 1, column 5: syntax error ..."
    if (const auto c = what.find(": "); c != std::string::npos && what.find("column") < c)
      what = what.substr(c + 2);
    else if (const auto b = what.find("] "); b != std::string::npos) what = what.substr(b + 2);
    problem = JsonProblem{
        record_, std::nullopt, {}, "invalid JSON: " + what, true, position > 0 ? position - 1 : 0};
    return false;
  }

 private:
  [[nodiscard]] int record_depth() const { return top_array_ ? 2 : 1; }

  bool scalar(Kind kind, std::string_view text, std::string_view what) {
    if (depth_ == 0) {
      problem = JsonProblem{
          0, std::nullopt, {}, fmt::format("expected an array of OMM objects, got {}", what)};
      return false;
    }
    if (!in_record_ && top_array_ && depth_ == 1) {
      problem = JsonProblem{
          record_, std::nullopt, {}, fmt::format("expected an OMM object, got {}", what)};
      return false;
    }
    if (in_record_ && depth_ == record_depth() && field_) {
      RawValue& v = rec_.v[*field_];
      v.kind = kind;
      v.text.assign(text);
    }
    return true;
  }
  // An object or array opened at depth_ (already incremented).
  bool nested(Kind kind, std::string_view what) {
    if (top_array_ && depth_ == 2) {  // an array element that is not an object
      problem = JsonProblem{
          record_, std::nullopt, {}, fmt::format("expected an OMM object, got {}", what)};
      return false;
    }
    if (in_record_ && depth_ == record_depth() + 1 && field_) {
      rec_.v[*field_].kind = kind;
      rec_.v[*field_].text.clear();
      field_.reset();
    }
    return true;
  }

  std::vector<ElementSet>* out_;
  bool skip_records_ = false;
  int depth_ = 0;
  bool top_array_ = false;
  bool in_record_ = false;
  std::size_t record_ = 0;
  std::optional<Field> field_;
  RawRecord rec_;
  std::array<std::string, kFieldCount> keys_;
};

// Byte offset of record `index` of the (already validated) JSON text, and within it of the key
// `key` (as written) when it is found there.
std::size_t json_locate(std::string_view t, std::size_t index, std::string_view key) {
  int depth = 0;
  bool top_array = false;
  bool decided = false;
  bool expect_value = false;  // at depth 1 of the top array: a value starts here
  bool expect_key = false;    // inside the record: a key starts here
  std::size_t element = 0;
  bool in_target = false;
  std::size_t target_offset = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const char c = t[i];
    if (c == ' ' || c == '\t' || c == '\r' || c == '\n') continue;
    if (!decided) {
      decided = true;
      top_array = c == '[';
      if (!top_array) {
        if (index != 0) return 0;
        in_target = true;
        target_offset = i;
      }
    }
    const int record_depth = top_array ? 2 : 1;
    if (top_array && depth == 1 && expect_value && c != ']') {
      expect_value = false;
      if (element == index) {
        in_target = true;
        target_offset = i;
      } else if (in_target) {
        return target_offset;
      }
      ++element;
    }
    if (c == '"') {
      const std::size_t b = i + 1;
      std::size_t j = b;
      while (j < t.size() && t[j] != '"') j += t[j] == '\\' ? 2u : 1u;
      if (in_target && expect_key && depth == record_depth && t.substr(b, j - b) == key) return i;
      expect_key = false;
      i = j;
      continue;
    }
    if (c == '[' || c == '{') {
      ++depth;
      if (depth == 1 && top_array) expect_value = true;
      if (c == '{' && depth == record_depth) expect_key = true;
    } else if (c == ']' || c == '}') {
      if (in_target && depth == record_depth && c == '}' && (top_array || depth == 1))
        return target_offset;
      --depth;
    } else if (c == ',') {
      if (top_array && depth == 1) expect_value = true;
      if (depth == record_depth) expect_key = true;
    }
  }
  return in_target ? target_offset : 0;
}

// ---- XML ----------------------------------------------------------------------------------
std::string_view local_name(const char* qname) {
  std::string_view n = qname;
  if (const auto c = n.rfind(':'); c != std::string_view::npos) n.remove_prefix(c + 1);
  return n;
}

pugi::xml_node child_local(pugi::xml_node n, std::string_view name) {
  for (pugi::xml_node c = n.first_child(); c; c = c.next_sibling())
    if (c.type() == pugi::node_element && local_name(c.name()) == name) return c;
  return {};
}

// Offset of an element's '<' (pugixml reports its name, one byte later).
std::size_t node_offset(pugi::xml_node n) {
  const std::ptrdiff_t o = n.offset_debug();
  return o > 0 ? static_cast<std::size_t>(o - 1) : 0;
}

// Every leaf element under `root`, in document order, iteratively (a hostile file may nest
// deeper than the stack allows recursion).
void collect_leaves(pugi::xml_node root, RawRecord* rec) {
  pugi::xml_node cur = root.first_child();
  while (cur) {
    pugi::xml_node first_element_child;
    for (pugi::xml_node g = cur.first_child(); g; g = g.next_sibling())
      if (g.type() == pugi::node_element) {
        first_element_child = g;
        break;
      }
    if (cur.type() == pugi::node_element) {
      if (first_element_child) {
        cur = first_element_child;
        continue;
      }
      if (const auto f = find_field(local_name(cur.name()))) {
        RawValue& v = rec->v[*f];
        v.kind = Kind::kText;
        v.text = cur.text().get();
        v.offset = node_offset(cur);
      }
    }
    while (cur != root && !cur.next_sibling()) cur = cur.parent();
    if (cur == root) break;
    cur = cur.next_sibling();
  }
}

}  // namespace

// =============================================================================================
std::vector<ElementSet> parse_omm_csv(std::string_view text, std::string_view display_name,
                                      std::vector<SkippedSet>* skipped) {
  text = strip_bom(text);
  std::vector<ElementSet> out;
  out.reserve(
      static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')));  // rows <= lines
  CsvScanner scan(text, display_name);
  std::vector<std::string> cells;
  std::size_t count = 0;
  std::uint32_t line = 0;
  std::size_t offset = 0;
  if (!scan.next(&cells, &count, &line, &offset)) return out;

  // Header: column index -> field.
  const std::uint32_t header_line = line;
  std::vector<std::optional<Field>> column(count);
  std::array<bool, kFieldCount> seen{};
  for (std::size_t c = 0; c < count; ++c) {
    column[c] = find_field(cells[c]);
    if (!column[c]) continue;
    if (seen[*column[c]])
      throw InputError(fmt::format("{}:{}: duplicate column {}", display_name, header_line,
                                   kFieldNames[*column[c]]));
    seen[*column[c]] = true;
  }
  std::vector<std::string_view> missing;
  for (const Field f : kRequired)
    if (!seen[f]) missing.push_back(kFieldNames[f]);
  if (!missing.empty())
    throw InputError(fmt::format("{}:{}: missing {} {}", display_name, header_line,
                                 missing.size() == 1 ? "column" : "columns",
                                 fmt::join(missing, ", ")));

  const std::size_t columns = count;
  RawRecord rec;
  while (scan.next(&cells, &count, &line, &offset)) {
    if (count != columns) {
      std::string m = fmt::format("{}:{}: expected {} fields as in the header, got {}",
                                  display_name, line, columns, count);
      if (skipped == nullptr) throw InputError(m);
      rec.clear();  // whose row it is cannot be told with the columns shifted
      skipped->push_back(skipped_record(std::move(m), rec));
      continue;
    }
    rec.clear();
    for (std::size_t c = 0; c < columns; ++c) {
      if (!column[c]) continue;
      RawValue& v = rec.v[*column[c]];
      v.kind = Kind::kText;
      v.text.swap(cells[c]);
      v.offset = offset;
    }
    try {
      out.push_back(convert(rec));
    } catch (const RecordError& e) {
      std::string m = fmt::format("{}:{}: {}", display_name, line, e.message);
      if (skipped == nullptr) throw InputError(m);
      skipped->push_back(skipped_record(std::move(m), rec));
    }
  }
  return out;
}

std::vector<ElementSet> parse_omm_json(std::string_view text, std::string_view display_name,
                                       std::vector<SkippedSet>* skipped) {
  text = strip_bom(text);
  std::vector<ElementSet> out;
  OmmSax sax(&out, skipped != nullptr);
  const bool ok = Json::sax_parse(text.begin(), text.end(), &sax);
  if (!ok || sax.problem) {
    const JsonProblem p = sax.problem.value_or(JsonProblem{0, std::nullopt, {}, "invalid JSON"});
    const std::size_t at = p.syntax ? p.offset : json_locate(text, p.record, p.key_as_written);
    const LineCol lc = line_col_at(text, at);
    throw InputError(fmt::format("{}:{}:{}: {}", display_name, lc.line, lc.col, p.message));
  }
  for (auto& [p, set] : sax.rejected) {  // located once the whole text is known to be valid JSON
    const LineCol lc = line_col_at(text, json_locate(text, p.record, p.key_as_written));
    set.message = fmt::format("{}:{}:{}: {} (record {})", display_name, lc.line, lc.col, p.message,
                              p.record);
    skipped->push_back(std::move(set));
  }
  return out;
}

std::vector<ElementSet> parse_omm_xml(std::string_view text, std::string_view display_name,
                                      std::vector<SkippedSet>* skipped) {
  text = strip_bom(text);
  std::vector<ElementSet> out;
  pugi::xml_document doc;
  const pugi::xml_parse_result res = doc.load_buffer(text.data(), text.size(), pugi::parse_default,
                                                     pugi::encoding_utf8);
  const auto where = [&](std::size_t offset) {
    const LineCol lc = line_col_at(text, offset);
    return fmt::format("{}:{}:{}", display_name, lc.line, lc.col);
  };
  if (!res)
    throw InputError(fmt::format("{}: invalid XML: {}", where(static_cast<std::size_t>(res.offset)),
                                 res.description()));

  const pugi::xml_node root = doc.document_element();
  if (!root) throw InputError(fmt::format("{}: invalid XML: no root element", where(0)));
  std::vector<pugi::xml_node> omms;
  const std::string_view root_name = local_name(root.name());
  if (root_name == "ndm") {
    for (pugi::xml_node c = root.first_child(); c; c = c.next_sibling()) {
      if (c.type() != pugi::node_element) continue;
      if (local_name(c.name()) == "COMMENT" || local_name(c.name()) == "MESSAGE_ID") continue;
      if (local_name(c.name()) != "omm")
        throw InputError(
            fmt::format("{}: expected <omm> in <ndm>, got <{}>", where(node_offset(c)), c.name()));
      omms.push_back(c);
    }
  } else if (root_name == "omm") {
    omms.push_back(root);
  } else {
    throw InputError(fmt::format("{}: expected an <ndm> or <omm> root element, got <{}>",
                                 where(node_offset(root)), root.name()));
  }

  RawRecord rec;
  for (const pugi::xml_node omm : omms) {
    const pugi::xml_node body = child_local(omm, "body");
    bool any_segment = false;
    for (pugi::xml_node seg = body ? body.first_child() : pugi::xml_node{}; seg;
         seg = seg.next_sibling()) {
      if (seg.type() != pugi::node_element || local_name(seg.name()) != "segment") continue;
      any_segment = true;
      rec.clear();
      collect_leaves(seg, &rec);
      try {
        out.push_back(convert(rec));
      } catch (const RecordError& e) {
        const std::size_t at = e.field && rec.v[*e.field].kind != Kind::kAbsent
                                   ? rec.v[*e.field].offset
                                   : node_offset(seg);
        std::string m = fmt::format("{}: {}", where(at), e.message);
        if (skipped == nullptr) throw InputError(m);
        skipped->push_back(skipped_record(std::move(m), rec));
      }
    }
    if (!any_segment)
      throw InputError(fmt::format("{}: <omm> without <body><segment>", where(node_offset(omm))));
  }
  return out;
}

}  // namespace lazo::host
