// Easycomm II, the serial ASCII rotator protocol Hamlib speaks (models 202 / 204), as a
// freestanding parser and responder for the board (docs/protocol-easycomm.md).
//
// Input is a byte stream; a LINE ends at LF or CR (CR LF counts once: an empty line is no
// request). Inside a line, tokens are separated by blanks (space, tab); each token is a
// two-letter command, optionally followed by its value without a blank:
//   AZx / ELy      set azimuth / elevation (either may be alone on a line); x, y decimal deg,
//                  '.' or ',' as the decimal separator (a comma-decimal locale's printf)
//   AZ / EL        a query when given without a value: "AZ EL" on one line is the combined
//                  query (Hamlib <= 4.5) answered "AZa EL e\n"; "AZ" or "EL" alone are the
//                  split queries of Hamlib >= 4.6, answered "AZa\n" / "ELe\n"
//   SA / SE        stop azimuth / elevation ("SA SE" stops both)
//   PARK           park
//   MU MD ML MR    jog up / down / left (CCW) / right (CW) until stopped (Hamlib `M 2|4|8|16 s`
//                  writes "MU\n", "MD\n", "ML\n", "MR\n": no speed on Easycomm II)
//   RESET          reset (Hamlib `R n` writes "RESET\n"; what it does is the firmware's choice)
//   VE             version, answered "VE<version>\n"
//   UP DN UM DM UR DR AO LO OP ...   accepted and ignored (radio fields of Easycomm I/II lines
//                  and the "XXX" placeholders Hamlib's Easycomm I writes), counted
// Every line yields one Request; a Request yields at most one reply line (LF only, numbers
// with 1 decimal), to be sent in ONE write: clients like Gpredict read a reply with one recv().
// Nothing is ever sent unsolicited.
//
// No heap, no exceptions, no I/O: the caller feeds bytes and owns the reply buffer.
#pragma once

#include <cstddef>
#include <cstdint>

namespace lazo::easycomm {

inline constexpr std::size_t kMaxLineBytes = 96;   // a longer line is discarded (too_long)
inline constexpr std::size_t kMaxReplyBytes = 48;  // "AZ-123456.7 EL-123456.7\n" fits; VE is cut

// What one line asks. Several parts may be present at once ("AZ10 EL20", "SA SE").
struct Request {
  bool set_az = false;
  bool set_el = false;
  double az_deg = 0;
  double el_deg = 0;
  bool query_az = false;
  bool query_el = false;
  bool stop_az = false;
  bool stop_el = false;
  bool park = false;
  bool move_up = false;     // MU
  bool move_down = false;   // MD
  bool move_left = false;   // ML (azimuth decreasing, CCW)
  bool move_right = false;  // MR (azimuth increasing, CW)
  bool reset = false;       // RESET
  bool version = false;
  std::uint8_t ignored_tokens = 0;  // known radio/IO tokens and unknown ones
  std::uint8_t bad_values = 0;      // "AZ12x": a set with an unreadable value (not applied)
  bool too_long = false;            // the line exceeded kMaxLineBytes and was discarded
  [[nodiscard]] bool any_action() const {
    return set_az || set_el || query_az || query_el || stop_az || stop_el || park || move_up ||
           move_down || move_left || move_right || reset || version;
  }
};

// Splits a byte stream into lines and parses each one. Holds at most one line.
class Parser {
 public:
  // Consumes bytes of `data` up to and including the end of the first complete non-empty line
  // and returns how many it consumed; *ready tells whether a line completed (then *out holds
  // it). Call again with the rest. Bytes of an unfinished line are kept for the next call.
  std::size_t feed(const char* data, std::size_t n, Request* out, bool* ready);
  // Discards a partial line (e.g. after a protocol switch or a timeout).
  void reset() {
    len_ = 0;
    overflow_ = false;
  }

 private:
  char line_[kMaxLineBytes];
  std::size_t len_ = 0;
  bool overflow_ = false;
};

// Parses one line (without its line end).
Request parse_line(const char* line, std::size_t n);

// The rotator's state a reply reports.
struct Position {
  double az_deg;
  double el_deg;
};

// Formats the reply a request asks for into out (cap bytes, NUL-terminated when room):
//   query_az && query_el -> "AZ%.1f EL%.1f\n";  query_az -> "AZ%.1f\n";  query_el -> "EL%.1f\n"
//   version -> "VE<version>\n" (when the line asked nothing else)
// Returns its length without the NUL; 0 when the request asks for no reply (or cap is too
// small: a reply is never cut).
std::size_t format_reply(const Request& r, Position p, const char* version, char* out,
                         std::size_t cap);

// Formats v with one decimal, rounded half away from zero ("-0.0" is written "0.0"); returns
// the length, 0 if it does not fit (or |v| >= 1e9, or v is not finite).
std::size_t format_tenths(double v, char* out, std::size_t cap);

// Protocol coexistence on one serial port (docs/protocol-easycomm.md): while the port is idle
// (no binary session open), the first byte of a message tells which protocol it is:
//   0x01              the legacy labosat-v1 upload (its session starts with 0x01)
//   0x80..0xFF        a lazo native binary frame (its sync/magic byte, 0x89 for a plan)
//   'A'..'Z' 'a'..'z' an Easycomm line; so are blanks and CR/LF between lines
//   anything else     none: drop it (line noise)
// A binary session then owns the port until it ends or times out; the classification applies
// only to the first byte of a message in the idle state.
enum class FirstByte : std::uint8_t { kEasycomm, kLegacyUpload, kNativeBinary, kOther };
FirstByte classify_first_byte(std::uint8_t b);

}  // namespace lazo::easycomm
