// Rotators lazo drives in real time (lazo track, docs/track.md):
//   rotctld:HOST:PORT            Hamlib's network daemon, spoken directly over TCP with the
//                                extended response protocol ("+\set_pos ...": the echoed
//                                command, Key: value records, then "RPRT n" -- a reply whose end
//                                is always known, so no reply is ever mistaken for another)
//   hamlib:MODEL[:DEVICE[:SPEED]] a Hamlib backend in this process (libhamlib), e.g. hamlib:1
//                                (the dummy), hamlib:202:/dev/ttyUSB0:9600 (Easycomm II)
//   lazo:DEVICE[:BAUD]           a lazo board over its native link (docs/protocol.md, POINT):
//   lazo-tcp:HOST:PORT           its serial port (default 115200 baud), or TCP (a Wi-Fi bridge,
//                                `lazo-board --tcp`); az/el are the board's axis angles, set and
//                                read to the microstep
// Every failure is a RuntimeError whose one line names the rotator and the command (a bad
// specification is an InputError).
#pragma once

#include <chrono>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace lazo::host {

// The soft limits the rotator (or its daemon) reports: caps / dump_state.
struct RotatorLimits {
  double min_az_deg = 0;
  double max_az_deg = 360;
  double min_el_deg = 0;
  double max_el_deg = 90;
  bool south_zero = false;
};

struct RotatorPosition {
  double az_deg = 0;
  double el_deg = 0;
};

class Rotator {
 public:
  virtual ~Rotator() = default;
  Rotator() = default;
  Rotator(const Rotator&) = delete;
  Rotator& operator=(const Rotator&) = delete;

  // "rotctld 127.0.0.1:4533 (Dummy rotator)", "hamlib model 1 (Dummy)".
  [[nodiscard]] virtual std::string describe() const = 0;
  [[nodiscard]] virtual RotatorLimits limits() const = 0;
  virtual void set_position(double az_deg, double el_deg) = 0;
  virtual RotatorPosition position() = 0;
  virtual void stop() = 0;
  virtual void park() = 0;
  // The grid its set points land on, deg (a lazo board: its microstep, when both axes have the
  // same); 0: not known (a Hamlib backend rounds as its protocol does).
  [[nodiscard]] virtual double setpoint_step_deg() const { return 0; }
};

// Opens a rotator from its specification (above). timeout applies to every exchange. verbose:
// an in-process Hamlib backend writes its debug trace to stderr (off otherwise: a failure is
// one line).
std::unique_ptr<Rotator> open_rotator(
    std::string_view spec, std::chrono::milliseconds timeout = std::chrono::milliseconds(3000),
    bool verbose = false);

// ---- rotctld client, exposed for tests --------------------------------------------------------

// Splits an extended-protocol reply ("cmd:\nKey: value\n...\nRPRT n\n") into its records and the
// RPRT code. false when the text is not a complete reply.
struct RotctldReply {
  std::string echo;                                          // "get_pos:" line without the colon
  std::vector<std::pair<std::string, std::string>> records;  // "Azimuth" -> "9.62"
  int rprt = 0;
  [[nodiscard]] const std::string* find(std::string_view key) const;
};
bool parse_rotctld_reply(std::string_view text, RotctldReply* out);
// Hamlib's error name for a wire RPRT value ("EINVAL" for -1), "?" if unknown.
const char* hamlib_error_name(int rprt);

}  // namespace lazo::host
