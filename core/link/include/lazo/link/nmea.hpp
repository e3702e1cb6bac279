// NMEA 0183 for the optional GPS receiver of the board (docs/board.md "GPS"): a
// byte-at-a-time sentence assembler and the two sentences the tracker needs, RMC (UTC time and
// date, status, position) and GGA (fix quality, satellites, position, altitude). Freestanding:
// no heap, no exceptions, no I/O; errors are values naming the field.
//
// Sentence: '$' address ',' fields... '*' hh CR LF, at most 82 characters from '$' to LF
// (NMEA 0183 4.11 section 5.3), printable ASCII only. The checksum (XOR of every byte between
// '$' and '*', two hex digits, either case) is REQUIRED and verified. The address is a talker
// (GP GPS, GN combined GNSS, GL GLONASS, GA Galileo, BD BeiDou) and a 3-letter formatter.
//
// Numbers are kept as exact fixed-point integers (no rounding when a sentence is read), so that
// a parsed sentence formatted again (format_rmc / format_gga, shortest decimals) parses to the
// same fields -- the property the fuzz target tests/fuzz/fuzz_nmea.cpp checks:
//   time of day       microseconds (hhmmss[.f{0,6}])
//   latitude/longitude   1e-7 arc minute, signed (ddmm.m{0,7} / dddmm.m{0,7} + hemisphere)
//   speed, course, magnetic variation, altitude, geoid separation, HDOP   1e-4 of the unit
//                     (at most 4 decimals; the 1e-4 m of altitude is far below any receiver's)
// A field with more decimals than that, a sign where none is allowed, or a blank inside is a
// kBadField error; an empty field is "absent" where the sentence allows it.
#pragma once

#include <cstddef>
#include <cstdint>

#include "lazo/base/result.hpp"
#include "lazo/time/instant.hpp"

namespace lazo::nmea {

inline constexpr std::size_t kMaxSentenceChars = 82;  // '$' .. LF inclusive
// '$' + body + '*hh' + CR LF <= 82: the body (address and fields) has at most 76 characters.
inline constexpr std::size_t kMaxBodyChars = kMaxSentenceChars - 6;

enum class Talker : std::uint8_t { kGP = 0, kGN, kGL, kGA, kBD };
const char* to_string(Talker t);  // "GP" ...

enum class SentenceType : std::uint8_t { kOther = 0, kRmc, kGga };

enum class NmeaErrorCode : std::uint8_t {
  kNone = 0,
  kTooLong,           // more than 82 characters (the rest up to the line end is dropped)
  kBadCharacter,      // a control or 8-bit byte inside the sentence
  kInterrupted,       // a new '$' before the line end of the previous sentence
  kNoChecksum,        // the line ended without "*hh"
  kBadChecksum,       // "*hh" not two hex digits followed by the line end
  kChecksumMismatch,  // the XOR does not match hh
  kBadAddress,        // not 5 letters/digits (e.g. a proprietary "$PUBX")
  kUnknownTalker,     // a talker other than GP GN GL GA BD
  kWrongSentence,     // parse_rmc on a GGA and the like
  kFieldCount,        // fewer or more fields than the sentence has
  kMissingField,      // an empty field that must be present (status A needs time, date, position)
  kBadField,          // a field that does not have its syntax
  kFieldRange,        // minute 60, latitude 91 deg, month 13, fix quality 9 ...
  kLeapSecond,        // 23:59:60 (a real UTC second, not representable as a lazo::Instant)
};
const char* to_string(NmeaErrorCode c);

enum class NmeaField : std::uint8_t {
  kNone = 0,
  kSentence,  // the whole sentence (assembler errors)
  kChecksum,
  kAddress,
  kTime,
  kStatus,
  kLatitude,
  kLatHemisphere,
  kLongitude,
  kLonHemisphere,
  kSpeed,
  kCourse,
  kDate,
  kMagVariation,
  kMagHemisphere,
  kMode,
  kNavStatus,
  kFixQuality,
  kSatellites,
  kHdop,
  kAltitude,
  kAltitudeUnit,
  kGeoidSeparation,
  kGeoidUnit,
  kDgpsAge,
  kDgpsStation,
};
const char* to_string(NmeaField f);

struct NmeaError {
  NmeaErrorCode code = NmeaErrorCode::kNone;
  NmeaField field = NmeaField::kNone;
};
// "checksum-mismatch in checksum" style text; returns the length written (NUL-terminated).
std::size_t describe(const NmeaError& e, char* out, std::size_t cap);

// ---- Assembler ------------------------------------------------------------------------------
// Bytes outside a sentence (before '$', after its line end) are ignored. A sentence ends at CR
// or LF (so CR LF, LF alone and CR alone all work); it is then checked and reported once.
class SentenceAssembler {
 public:
  enum class Event : std::uint8_t { kNone, kSentence, kError };
  Event push(std::uint8_t byte);
  // After kSentence: the body between '$' and '*' (address and fields, checksum verified).
  [[nodiscard]] const char* body() const { return buf_; }
  [[nodiscard]] std::size_t body_size() const { return body_n_; }
  // After kError: what was wrong with the sentence just dropped.
  [[nodiscard]] NmeaError error() const { return err_; }
  void reset() { state_ = State::kIdle; }

 private:
  enum class State : std::uint8_t { kIdle, kBody, kSum1, kSum2, kEnd, kSkip };
  Event fail(NmeaErrorCode c, NmeaField f, State next);
  char buf_[kMaxBodyChars + 1] = {};
  std::size_t body_n_ = 0;
  std::size_t total_ = 0;  // characters from '$'
  std::uint8_t xor_ = 0;
  std::uint8_t sum_ = 0;
  State state_ = State::kIdle;
  NmeaError err_{};
};

// The XOR checksum of a body (what follows '$' and precedes '*').
std::uint8_t checksum(const char* body, std::size_t n);

// ---- Address --------------------------------------------------------------------------------
struct Address {
  Talker talker = Talker::kGP;
  SentenceType type =
      SentenceType::kOther;  // kOther: a valid address the tracker ignores (GSV ...)
};
Result<Address, NmeaError> parse_address(const char* body, std::size_t n);

// ---- RMC: recommended minimum data ----------------------------------------------------------
//   $--RMC,hhmmss.ss,A,ddmm.mm,N,dddmm.mm,E,knots,course,ddmmyy,magvar,E,mode[,navstatus]*hh
// NMEA 2.0 sentences (11 fields, no mode), 2.3 (12, mode) and 4.1 (13, navigational status)
// are accepted. Status 'A' (valid) requires time, date and position; 'V' allows them empty.
// Two-digit years: 80..99 -> 1980..1999, 00..79 -> 2000..2079 (GPS began in 1980).
struct Rmc {
  Talker talker = Talker::kGP;
  bool valid = false;  // status A
  bool has_time_of_day = false;
  std::int64_t time_of_day_us = 0;            // microseconds after 00:00:00 UTC
  std::int32_t day = 0, month = 0, year = 0;  // has_date
  bool has_date = false;
  bool has_time = false;  // time of day and date both present
  Instant utc{};          // has_time: the UTC instant the sentence gives
  bool has_position = false;
  std::int64_t lat_e7_min = 0;  // + north, 1e-7 arc minute
  std::int64_t lon_e7_min = 0;  // + east
  bool has_speed = false;
  std::int64_t speed_e4_knots = 0;
  bool has_course = false;
  std::int64_t course_e4_deg = 0;  // true course, 0 <= course < 360
  bool has_mag_variation = false;
  std::int64_t mag_variation_e4_deg = 0;  // + east
  std::uint8_t field_count = 11;  // 11, 12 or 13 fields after the address (kept for formatting)
  char mode = '\0';               // A D E F M N P R S (12+ fields), '\0' empty
  char nav_status = '\0';         // S C U V (13 fields), '\0' empty
  [[nodiscard]] double lat_deg() const { return static_cast<double>(lat_e7_min) / 6.0e8; }
  [[nodiscard]] double lon_deg() const { return static_cast<double>(lon_e7_min) / 6.0e8; }
};
Result<Rmc, NmeaError> parse_rmc(const char* body, std::size_t n);

// ---- GGA: fix data --------------------------------------------------------------------------
//   $--GGA,hhmmss.ss,ddmm.mm,N,dddmm.mm,E,q,sats,hdop,alt,M,sep,M,age,station*hh
// Quality 0 = no fix, 1 GPS, 2 DGPS, 3 PPS, 4 RTK, 5 float RTK, 6 estimated, 7 manual, 8 sim.
// Ellipsoidal (WGS-84) height = altitude above mean sea level + geoid separation (h = H + N).
struct Gga {
  Talker talker = Talker::kGP;
  bool has_time_of_day = false;
  std::int64_t time_of_day_us = 0;
  bool has_position = false;
  std::int64_t lat_e7_min = 0;
  std::int64_t lon_e7_min = 0;
  std::uint8_t quality = 0;
  bool has_satellites = false;
  std::uint8_t satellites = 0;  // 0..99
  bool has_hdop = false;
  std::int64_t hdop_e4 = 0;
  bool has_altitude = false;
  std::int64_t altitude_e4_m = 0;  // above mean sea level
  bool has_geoid = false;
  std::int64_t geoid_separation_e4_m = 0;  // geoid above the WGS-84 ellipsoid
  bool has_dgps_age = false;
  std::int64_t dgps_age_e4_s = 0;
  bool has_dgps_station = false;
  std::uint16_t dgps_station = 0;  // 0..1023
  [[nodiscard]] bool has_ellipsoid_height() const { return has_altitude && has_geoid; }
  [[nodiscard]] double ellipsoid_height_m() const {
    return static_cast<double>(altitude_e4_m + geoid_separation_e4_m) * 1e-4;
  }
  [[nodiscard]] double lat_deg() const { return static_cast<double>(lat_e7_min) / 6.0e8; }
  [[nodiscard]] double lon_deg() const { return static_cast<double>(lon_e7_min) / 6.0e8; }
};
Result<Gga, NmeaError> parse_gga(const char* body, std::size_t n);

// ---- Writers (simulators, tests, the fuzz round trip) ---------------------------------------
// Whole sentences "$...*hh\r\n" with the shortest decimals that hold the value exactly.
// Return the length (NUL-terminated within cap), or 0 when cap is too small. The result may be
// longer than 82 characters only when the fields themselves are (a 7-decimal latitude ...).
std::size_t format_rmc(const Rmc& r, char* out, std::size_t cap);
std::size_t format_gga(const Gga& g, char* out, std::size_t cap);
// "$" body "*hh\r\n" for any body.
std::size_t format_sentence(const char* body, std::size_t n, char* out, std::size_t cap);

}  // namespace lazo::nmea
