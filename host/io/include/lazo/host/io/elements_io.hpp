// Element files: read TLE (2- or 3-line) and CCSDS OMM (CSV, JSON, XML as distributed by
// CelesTrak GP and Space-Track) into lazo::ElementSet, write them back in any of these
// formats, and pick one satellite out of a file by NORAD id or name.
//
// Every reading error is a lazo::host::InputError whose one-line message names the file, the
// line (and for JSON/XML, where a whole catalog may sit on one line, the column) and the
// field, e.g.
//   active.csv:17: ECCENTRICITY: expected a number, got "0.00x"
//   iss.json:25:9: MEAN_MOTION: expected a number, got "fast"
//   iss.tle:2:27-33: eccentricity: expected 7 digits, got "00051x9"
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "lazo/elements/elements.hpp"
#include "lazo/time/instant.hpp"

namespace lazo::host {

enum class ElementFormat : std::uint8_t {
  kTle,      // 2-line or 3-line (name + 2 lines, optional "0 " name prefix)
  kOmmCsv,   // header row with OMM keywords, one element set per row
  kOmmJson,  // array of flat objects keyed by OMM keywords (or one such object)
  kOmmXml,   // CCSDS NDM/XML: <ndm><omm>... or a bare <omm>
};
// A NUL-terminated char array field of ElementSet (name, designator), never reading past its end.
template <std::size_t N>
std::string_view field_view(const char (&a)[N]) {
  std::size_t n = 0;
  while (n < N && a[n] != '\0') ++n;
  return {a, n};
}

// "TLE", "OMM CSV", "OMM JSON", "OMM XML".
std::string_view to_string(ElementFormat format);
// User-facing names, case-insensitive: "tle" (also "3le", "2le", "txt"), "csv", "json", "xml"
// (each also with an "omm-" prefix). nullopt for anything else.
std::optional<ElementFormat> element_format_from_name(std::string_view name);

// Detects the format from the content (never from a file extension): a UTF-8 BOM and leading
// blank lines are skipped; '[' or '{' -> JSON, '<' -> XML, a first line with a comma and an
// OMM keyword (OBJECT_NAME, NORAD_CAT_ID, EPOCH, ...) -> CSV, a first line starting "1 ", "2 "
// or "0 ", or a second line starting "1 " -> TLE. nullopt when none applies.
std::optional<ElementFormat> detect_element_format(std::string_view text);

// An element set that could not be read and was skipped (ReadOptions::skipped).
struct SkippedSet {
  std::string message;         // "file:line:cols: reason", as the error would have been (OMM JSON
                               // adds "(record N)", N counted from 0)
  std::uint32_t norad_id = 0;  // from the set's line 1/2 (OMM: NORAD_CAT_ID) when readable, else 0
  std::string name;            // the 3LE name line before it (OMM: OBJECT_NAME), when there is one
};

struct ReadOptions {
  bool verify_checksum = true;          // TLE: reject a line whose mod-10 checksum is wrong
  bool allow_trailing_text = false;     // TLE: accept text after column 69 (SGP4-VER.TLE)
  std::optional<ElementFormat> format;  // force a format instead of detecting it
  // When set, a malformed set is recorded here and reading goes on with the next set (a file
  // whose every set is bad still throws the first error). TLE: any error of a set. OMM: a
  // record whose values are rejected (and a CSV row with the wrong number of fields); what
  // leaves the rest unreadable (invalid JSON or XML, a bad CSV header, an unterminated quote)
  // still throws.
  std::vector<SkippedSet>* skipped = nullptr;
};

// Reads a whole element file. Throws InputError for a missing, unreadable or empty file, a
// directory, content of no known format, a file with no element set, and the first malformed
// record; RuntimeError when reading fails midway. Element sets keep the file's order.
std::vector<ElementSet> read_elements(const std::filesystem::path& path,
                                      const ReadOptions& options = {});
// The same for text already in memory; display_name prefixes every message ("<stdin>", a URL).
std::vector<ElementSet> read_elements_text(std::string_view text, std::string_view display_name,
                                           const ReadOptions& options = {});

// Readers of one format (no detection; an input without records yields an empty vector).
// Unknown OMM keys/columns are ignored. Required OMM keys: NORAD_CAT_ID, EPOCH, MEAN_MOTION,
// ECCENTRICITY, INCLINATION, RA_OF_ASC_NODE, ARG_OF_PERICENTER, MEAN_ANOMALY, BSTAR; the others
// default (name and OBJECT_ID empty, CLASSIFICATION_TYPE U, the rest 0). When present,
// CENTER_NAME must be EARTH, REF_FRAME TEME, TIME_SYSTEM UTC, MEAN_ELEMENT_THEORY SGP4 or SGP4-XP.
// Keys are matched case-insensitively. EPOCH is ISO-8601 (calendar or day-of-year form, up
// to microseconds, no zone = UTC) and becomes the Instant exactly; numbers are parsed with
// std::from_chars (locale-independent, correctly rounded). OBJECT_ID is kept as written
// ("1998-067A"); OBJECT_NAME is trimmed and cut to 63 bytes on a UTF-8 character boundary.
std::vector<ElementSet> parse_tle_text(std::string_view text, std::string_view display_name,
                                       const ReadOptions& options = {});
// skipped: as ReadOptions::skipped (nullptr: the first rejected record throws).
std::vector<ElementSet> parse_omm_csv(std::string_view text, std::string_view display_name,
                                      std::vector<SkippedSet>* skipped = nullptr);
std::vector<ElementSet> parse_omm_json(std::string_view text, std::string_view display_name,
                                       std::vector<SkippedSet>* skipped = nullptr);
std::vector<ElementSet> parse_omm_xml(std::string_view text, std::string_view display_name,
                                      std::vector<SkippedSet>* skipped = nullptr);

// Writers. OMM output has CelesTrak's 17 keys in CelesTrak's order; numbers are written in the
// shortest form that reads back to the identical double; EPOCH with 6 fractional digits and no
// zone letter (as CelesTrak, and as python-sgp4's reader requires); OBJECT_ID in OMM form
// ("98067A" from a TLE becomes "1998-067A"). CSV lines end in LF; JSON is CelesTrak's
// "json-pretty" layout; XML is an <ndm> of one <omm> per element set, with an empty
// CREATION_DATE unless one is given.
std::string format_omm_csv(std::span<const ElementSet> sets);
std::string format_omm_json(std::span<const ElementSet> sets);
std::string format_omm_xml(std::span<const ElementSet> sets,
                           std::optional<Instant> creation_date = std::nullopt);
// TLE text: for each set an optional name line (with_names and a non-empty name) and the two
// lines, LF line ends. Throws InputError naming the satellite when one cannot be written as a
// TLE (catalog number above 339999, i.e. past Alpha-5; epoch outside 1957..2056; a value too
// wide for its fixed columns).
std::string format_tle_text(std::span<const ElementSet> sets, bool with_names = true);
std::string write_elements(std::span<const ElementSet> sets, ElementFormat format);

// International designator in OMM form: "98067A" -> "1998-067A" (TLE years 57..99 -> 19xx,
// 00..56 -> 20xx; surrounding blanks dropped); anything else is returned trimmed, unchanged.
std::string omm_object_id(std::string_view designator);

// ---- Selecting a satellite ----------------------------------------------------------------
// Selector grammar (surrounding blanks ignored):
//  - all digits, or Alpha-5 ("A0000" = 100000, case-insensitive): a NORAD catalog number;
//    if no element set has that number, a satellite whose name is exactly the selector;
//  - otherwise a name: case-insensitive exact match first; else an international designator
//    ("1998-067A" or "98067A"); else a case-insensitive substring of the name.
// select_all returns every element set that matches, in file order (all the history of one
// object, or all objects whose names match). It never returns an empty vector: no match is an
// InputError.
std::vector<const ElementSet*> select_all(const std::vector<ElementSet>& sets,
                                          std::string_view selector);
// One object: when the matches belong to more than one NORAD id, InputError listing the
// candidates ("NAME (id)", the first 10, then "and N more"). When a file holds several
// element sets of that object (a history), the one with the LATEST epoch is returned (on
// equal epochs the later one in the file): the freshest elements are what a tracker wants.
const ElementSet& select(const std::vector<ElementSet>& sets, std::string_view selector);
// As select, but of the object's element sets returns the one whose epoch is nearest to t
// (on a tie the later one in the file): for working over a history.
const ElementSet& select_nearest_epoch(const std::vector<ElementSet>& sets,
                                       std::string_view selector, Instant t);
// The result refers into `sets`: a temporary vector would leave it dangling.
const ElementSet& select(std::vector<ElementSet>&&, std::string_view) = delete;
const ElementSet& select_nearest_epoch(std::vector<ElementSet>&&, std::string_view,
                                       Instant) = delete;
std::vector<const ElementSet*> select_all(std::vector<ElementSet>&&, std::string_view) = delete;

}  // namespace lazo::host
