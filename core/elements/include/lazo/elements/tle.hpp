// Two-line element sets: parse (fixed columns, implied decimals, checksums, Alpha-5) and
// write. Pure text in, ElementSet out; errors say which line, columns and field failed.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "lazo/base/result.hpp"
#include "lazo/elements/elements.hpp"

namespace lazo {

enum class TleField : std::uint8_t {
  kLine,             // the line as a whole (length, line number)
  kLineNumber,       // column 1: '1' or '2'
  kCatalogNumber,    // columns 3-7
  kClassification,   // column 8
  kIntlDesignator,   // columns 10-17
  kEpochYear,        // columns 19-20
  kEpochDay,         // columns 21-32
  kMeanMotionDot,    // columns 34-43
  kMeanMotionDdot,   // columns 45-52
  kBstar,            // columns 54-61
  kEphemerisType,    // column 63
  kElementSetNo,     // columns 65-68
  kChecksum,         // column 69
  kInclination,      // line 2, columns 9-16
  kRaan,             // 18-25
  kEccentricity,     // 27-33
  kArgPerigee,       // 35-42
  kMeanAnomaly,      // 44-51
  kMeanMotion,       // 53-63
  kRevNumber,        // 64-68
  kCatalogMismatch,  // line 2 columns 3-7 differ from line 1
  kName,             // line 0
};
const char* to_string(TleField f);

enum class TleErrorCode : std::uint8_t {
  kTooShort,      // fewer than 69 columns
  kTrailingText,  // non-blank text after column 69
  kBadLineNumber,
  kExpectedDigits,  // "expected N digits"
  kBadNumber,       // not a number of the field's form
  kBadExponent,     // implied-exponent field malformed
  kOutOfRange,      // a value outside the field's physical range
  kChecksum,        // mod-10 checksum mismatch
  kMismatch,        // catalog numbers of line 1 and 2 differ
  kMissingLine2,    // line 1 without line 2
  kUnexpectedLine,  // a line that is neither name, 1 nor 2 where one was expected
  kBadCharacter,    // a control or non-ASCII byte in a text field (the designator)
};
const char* to_string(TleErrorCode c);

inline constexpr std::size_t kTleGotCapacity = 16;
struct TleError {
  TleErrorCode code;
  TleField field;
  std::uint8_t line;       // 0 (name), 1 or 2 within the element set
  std::uint8_t col_first;  // 1-based inclusive columns of the field
  std::uint8_t col_last;
  std::uint8_t expected;      // e.g. expected digit count, expected checksum
  std::uint8_t actual;        // e.g. the checksum found
  char got[kTleGotCapacity];  // the offending text (truncated, NUL-terminated)
};

// Writes a one-line description "COLUMNS: field: problem" without file or line prefix, e.g.
// "27-33: eccentricity: expected 7 digits, got \"00051x9\"" (the host prefixes "iss.tle:2:").
std::size_t describe(const TleError& e, char* out, std::size_t cap);

struct TleOptions {
  bool verify_checksum = true;
  bool allow_trailing_text = false;  // e.g. Vallado's SGP4-VER.TLE carries start/stop/step
};

// The modulo-10 checksum of columns 1-68 (digits count their value, '-' counts 1).
int tle_checksum(const char* line, std::size_t len);

// Why 5 characters are not an Alpha-5 catalog number, or an id has none.
enum class Alpha5Error : std::uint8_t {
  kBadLead,     // the first character is not a blank, a digit or an upper-case letter but I, O
  kBadDigit,    // a character after the first is not a digit (blanks only lead, before any digit)
  kBlank,       // all 5 characters are blank
  kOutOfRange,  // format_alpha5: the id is above 339999 ("Z9999")
};
const char* to_string(Alpha5Error e);

// Alpha-5: "25544" -> 25544, "A0000" -> 100000 ... "Z9999" -> 339999 (I and O are skipped).
// Leading blanks stand for zeros ("    5" -> 5).
Result<std::uint32_t, Alpha5Error> parse_alpha5(const char* five);
// Writes 5 characters (no NUL) into five[0..5) for ids up to 339999; kOutOfRange (nothing
// written) above.
Result<void, Alpha5Error> format_alpha5(std::uint32_t id, char* five);

// Parses lines 1 and 2 (without line terminators; a trailing '\r' is tolerated).
Result<ElementSet, TleError> parse_tle(const char* line1, std::size_t len1, const char* line2,
                                       std::size_t len2, const TleOptions& opt = {});

// Writes the two 69-column lines (with valid checksums, NUL-terminated) of an element set.
// Fails (with the offending field) when a value is not representable in the fixed columns (catalog
// number > 339999, eccentricity >= 1, inclination outside 0..180 deg, mean motion >= 100
// rev/day, exponent out of range...). RAAN, argument of perigee and mean anomaly outside
// 0..360 deg (legal in OMM) are written modulo 360.
struct TleLines {
  char line1[70];
  char line2[70];
};
Result<TleLines, TleField> format_tle(const ElementSet& e);

// Why TleReader::next() has no element set: the end of the text, or an error in a set.
struct TleReadError {
  bool end;            // no set left (line and error unused)
  std::uint32_t line;  // 1-based line number in the text of the line the error is in
  TleError error;
};
// "line 3: 27-33: eccentricity: expected 7 digits, got \"00051x9\"", or "end of the text".
std::size_t describe(const TleReadError& e, char* out, std::size_t cap);

// Streaming reader of a whole TLE text (2-line or 3-line sets, optional "0 " name prefix,
// LF / CRLF / CR line ends, blank lines, '#' comment lines). Call next() until it fails with
// `end`.
class TleReader {
 public:
  TleReader(const char* text, std::size_t len, const TleOptions& opt = {});
  // The next element set, or why there is none. After an error the reader skips to the next
  // set.
  [[nodiscard]] Result<ElementSet, TleReadError> next();

 private:
  // Why read_line() has no line: only the end of the text.
  enum class NoLine : std::uint8_t { kEndOfText };
  // The next line that is neither blank nor a comment (the look-ahead line first), without
  // its line end.
  Result<std::string_view, NoLine> read_line();
  const char* text_;
  std::size_t len_;
  std::size_t pos_ = 0;
  std::uint32_t line_no_ = 0;
  TleOptions opt_;
  // one line of look-ahead
  const char* pending_ = nullptr;
  std::size_t pending_len_ = 0;
  std::uint32_t pending_no_ = 0;
  bool has_pending_ = false;
};

}  // namespace lazo
