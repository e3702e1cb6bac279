// Truth ephemerides: CCSDS OEM (Orbit Ephemeris Message, CCSDS 502.0-B-2/3) in KVN or NDM/XML,
// and SpaceX's MEME text format, read into time-ordered state vectors; and an interpolator
// that gives the state (and the TEME form SGP4 is compared in) at any instant inside them.
//
// Frames: REF_FRAME EME2000 (also written J2000) is kept as EME2000; ICRF/GCRF are accepted as
// EME2000 (they differ by the 0.023" frame bias, < 1 m at LEO radius: noted in `frame_note`);
// TEME is kept as TEME. MEME files carry no frame keyword: "MEME" is SpaceX's Mean Equator Mean
// Equinox of J2000, i.e. EME2000. Anything else (ITRF, ...) is refused. Only TIME_SYSTEM UTC is
// accepted (both data sets lazo uses are UTC); CENTER_NAME must be EARTH.
//
// Interpolation (EphemerisInterpolator), on the `nodes` states nearest in time, never across a
// segment boundary (OEM segments split at manoeuvres); at a node's own epoch the node's state is
// returned exactly. Two methods (Newton divided differences, velocity = the derivative):
//   kHermite   positions AND velocities (degree 2 nodes - 1); default for OEM, 6 nodes (degree 11).
//   kLagrange  positions only (degree nodes - 1); default for MEME, 8 nodes (degree 7): in the
//              SpaceX files the velocities stop being the derivative of the positions after ~48 h
//              (Hermite then errs by ~15 m while position-only Lagrange stays < 1 cm).
// Error measured on the real files by holding out every other state (twice the native spacing,
// an upper bound; tests/extended/test_ephemeris_files.cpp, docs/simulate.md): ISS OEM, first day,
// 8 min, Hermite 6: ~1 m max; Starlink MEME, 120 s, Lagrange 8: ~1 cm max.
//
// Errors are InputError naming file:line and what is wrong.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "lazo/sky/frames.hpp"
#include "lazo/time/instant.hpp"

namespace lazo::host {

enum class EphemerisFrame : std::uint8_t { kEme2000, kTeme };
const char* to_string(EphemerisFrame f);

struct EphemerisSegment {
  std::string object_name;
  std::string object_id;
  std::string ref_frame;  // as written in the file ("EME2000", "MEME")
  EphemerisFrame frame = EphemerisFrame::kEme2000;
  std::string frame_note;          // non-empty when the frame was taken as an equivalent
  std::vector<Instant> t;          // strictly increasing
  std::vector<StateVector> state;  // km, km/s
  std::vector<std::size_t> line;   // source line of each state (1-based)
};

struct Ephemeris {
  std::string source;       // display name (the path)
  std::string format;       // "OEM KVN", "OEM XML", "MEME"
  std::string object_name;  // of the first segment
  std::vector<EphemerisSegment> segments;
  [[nodiscard]] Instant start() const { return segments.front().t.front(); }
  [[nodiscard]] Instant stop() const { return segments.back().t.back(); }
  [[nodiscard]] std::size_t state_count() const;
};

// Detects the format from the content: '<' -> OEM XML, CCSDS_OEM_VERS -> OEM KVN, a line
// starting "ephemeris_start" in the header -> MEME.
Ephemeris read_ephemeris(const std::filesystem::path& path);
Ephemeris parse_ephemeris_text(std::string_view text, std::string_view display_name);
Ephemeris parse_oem_kvn(std::string_view text, std::string_view display_name);
Ephemeris parse_oem_xml(std::string_view text, std::string_view display_name);
Ephemeris parse_meme(std::string_view text, std::string_view display_name);

// Writers (used by the tests to generate synthetic files; a writer/reader round trip is exact
// to the printed digits: 6 decimals of km and 9 of km/s for OEM, as in the real files).
std::string format_oem_kvn(const Ephemeris& e);
std::string format_meme(const Ephemeris& e);

enum class InterpolationMethod : std::uint8_t { kHermite, kLagrange };
const char* to_string(InterpolationMethod m);

class EphemerisInterpolator {
 public:
  // The format's default method and node count.
  explicit EphemerisInterpolator(const Ephemeris& e);
  // nodes 0: the method's default (Hermite 6, Lagrange 8); else 2..16.
  EphemerisInterpolator(const Ephemeris& e, InterpolationMethod method, int nodes = 0);
  // State in the ephemeris' own frame at t; false outside every segment (or in a gap between
  // segments).
  bool state(Instant t, StateVector* out) const;
  // State in TEME (EME2000 rotated with precession.hpp), for comparison with SGP4.
  bool state_teme(Instant t, StateVector* out) const;
  [[nodiscard]] int nodes() const { return nodes_; }
  [[nodiscard]] InterpolationMethod method() const { return method_; }
  [[nodiscard]] const Ephemeris& ephemeris() const { return *e_; }

 private:
  const Ephemeris* e_;
  InterpolationMethod method_;
  int nodes_;
};

// Interpolation of n (time, state) nodes at at_s (seconds on any common origin): Hermite with
// the velocities or Lagrange of the positions alone; position and its derivative. n <= 16.
void interpolate_nodes(const double* t_s, const StateVector* s, int n, bool use_velocity,
                       double at_s, StateVector* out);

}  // namespace lazo::host
