// The optional GPS receiver of the board (docs/board.md "GPS"): NMEA 0183 RMC + GGA
// on a second serial port for position and time, and the receiver's PPS output, whose edges
// the board timestamps in its micros() time base, to discipline the RTC.
//
// Convention (the default, `GpsConfig::edge_after_sentence_s = 1`): the PPS edge marks the
// start of a UTC second, and the RMC / GGA the receiver sends AFTER that edge carry the time of
// that (preceding) edge -- u-blox, MediaTek, SiRF and Garmin receivers at 1 Hz. The sentence
// therefore tells what the FOLLOWING edge is: floor_s(RMC time) + 1 s. The app associates a
// sentence only with the first edge after it, and only when the sentence arrived after the
// edge before that one (a sentence is never used twice or across a missed edge). Receivers
// that announce the next pulse before it (some Trimble timing receivers) use
// edge_after_sentence_s = 0.
//
// At each PPS edge with a valid fix (RMC status A and GGA quality >= 1 of the same second,
// younger than fix_timeout_us), the RTC error is measured: e = RTC at the edge - GPS time of
// the edge.
//   * Before the GPS first set the RTC, or when the edge's sentence differs from the RTC by
//     >= kCoarseUs: the RTC is SET (a step) to the sentence's time, but only when two
//     consecutive edges agree (the second edge's GPS time is the first's + the whole seconds
//     between them on the board's clock), so that one bad sentence never moves the clock.
//   * Once set: the edge is the whole second nearest the RTC (the sentence, when one is
//     associated, must agree), so an edge counts even when its sentence was late or lost; the
//     sub-second phase is corrected at every edge (the RTC is set to the GPS time),
//     and the drift between edges -- (e - residual after the previous correction) / elapsed --
//     is accumulated into the RTC's rate error in ppm (positive: the RTC runs fast), published
//     every kPpmWindowUs of GPS time (the first window's running value until then).
// A phase error that moved more than kMaxPhaseUs + 2000 ppm since the last correction is a
// spurious edge (line noise), ignored. Between edges the RTC free-runs, so its error before
// each correction is the drift of one second (50 us at 50 ppm); without PPS or fix it keeps
// free-running with its own rate error (the ppm STATUS reports; not compensated).
//
// Freestanding (no heap, no exceptions, no I/O): the Tracker feeds it bytes and edges.
#pragma once

#include <cstddef>
#include <cstdint>

#include "lazo/link/nmea.hpp"
#include "lazo/sky/frames.hpp"
#include "lazo/time/instant.hpp"

namespace lazo::fw {

struct GpsConfig {
  bool station_from_gps = false;  // the elements-mode station position comes from the fix
  std::int8_t edge_after_sentence_s =
      1;  // the edge after a sentence of time T is floor_s(T) + this
  std::int64_t fix_timeout_us = 3'000'000;  // a fix older than this is no fix
  std::int64_t pps_timeout_us = 2'500'000;  // no edge for this long: not disciplined
};

enum class GpsState : std::uint8_t {
  kNone = 0,         // no byte from a receiver since boot (no GPS fitted)
  kNoData = 1,       // a receiver was seen, but no sentence for fix_timeout_us
  kNoFix = 2,        // sentences, but RMC status V / GGA quality 0
  kFix = 3,          // valid fix; the RTC is not disciplined (no recent PPS edge used)
  kDisciplined = 4,  // valid fix, and a PPS edge within pps_timeout_us corrected the RTC
};
const char* to_string(GpsState s);

class GpsDiscipline {
 public:
  static constexpr std::int64_t kCoarseUs = 500'000;
  static constexpr std::int64_t kPpmWindowUs = 60'000'000;
  static constexpr std::int32_t kPpmUnknown = INT32_MIN;
  static constexpr std::int64_t kMaxPhaseUs = 1000;  // + 2000 ppm of the span: else an outlier edge

  explicit GpsDiscipline(const GpsConfig& cfg = {}) : cfg_(cfg) {}

  // Receiver bytes, read at board time now_us.
  void on_bytes(const std::uint8_t* p, std::size_t n, std::int64_t now_us);

  // A PPS edge at board micros edge_us; rtc_at_edge: what the RTC read at that moment (the
  // caller subtracts the micros elapsed since the edge from rtc_now()). Returns whether to set
  // the RTC and to what UTC at the edge (the caller adds the micros elapsed since the edge).
  struct Correction {
    bool set = false;
    bool coarse = false;  // a step of >= kCoarseUs (or the first set): refuse while moving
    Instant utc_at_edge{};
  };
  // ambiguous: receiver bytes were read in the same poll as this edge (they may have come
  // before or after it), so no sentence is associated with it.
  Correction on_pps(std::int64_t edge_us, Instant rtc_at_edge, bool rtc_valid, bool ambiguous);
  // The caller applied (true) or refused (false, e.g. a coarse step while the mount moves) it.
  void applied(const Correction& c, bool done, std::int64_t now_us);
  // Someone else set the RTC (TIME_SET, the labosat-v1 clock): the drift reference is lost.
  void rtc_changed();
  // The main loop stalled (edges and bytes may be out of order): forget the pending sentence.
  void timing_lost();

  // The current fix (valid within fix_timeout_us of now_us) and its position.
  [[nodiscard]] bool fix(std::int64_t now_us) const;
  [[nodiscard]] bool position(std::int64_t now_us, Geodetic* out) const;
  [[nodiscard]] GpsState state(std::int64_t now_us) const;

  // Status
  [[nodiscard]] std::uint8_t quality() const { return gga_.quality; }
  [[nodiscard]] std::uint8_t satellites() const { return gga_.satellites; }
  [[nodiscard]] std::uint32_t pps_edges() const { return edges_; }
  [[nodiscard]] bool pps_seen() const { return edges_ > 0; }
  [[nodiscard]] std::int64_t last_pps_us() const { return last_edge_us_; }
  [[nodiscard]] std::int32_t ppm_milli() const;  // RTC rate error, 1e-3 ppm; kPpmUnknown
  [[nodiscard]] std::int64_t last_error_us() const {
    return last_error_us_;
  }  // before its correction
  [[nodiscard]] bool rtc_set_by_gps() const { return rtc_set_; }
  [[nodiscard]] std::uint32_t sentences() const { return sentences_; }
  [[nodiscard]] std::uint32_t bad_sentences() const { return bad_; }
  [[nodiscard]] std::uint32_t outlier_edges() const { return outliers_; }
  [[nodiscard]] const nmea::Gga& last_gga() const { return gga_; }
  [[nodiscard]] const nmea::Rmc& last_rmc() const { return rmc_; }

 private:
  void on_sentence(std::int64_t now_us);

  GpsConfig cfg_;
  nmea::SentenceAssembler asm_{};
  bool any_bytes_ = false;
  std::uint32_t sentences_ = 0;
  std::uint32_t bad_ = 0;
  std::int64_t last_sentence_us_ = 0;
  nmea::Rmc rmc_{};
  std::int64_t rmc_us_ = -1;  // when the last RMC arrived (-1: never)
  nmea::Gga gga_{};
  std::int64_t gga_us_ = -1;
  // PPS
  std::uint32_t edges_ = 0;
  std::uint32_t outliers_ = 0;
  std::int64_t last_edge_us_ = -1;
  bool prev_assigned_ = false;  // the previous edge got a GPS time
  Instant prev_edge_utc_{};
  std::int64_t last_error_us_ = 0;
  bool residual_known_ = false;  // the RTC error right after the reference edge is known
  std::int64_t residual_us_ = 0;
  std::int64_t ref_utc_us_ = 0;  // GPS time of that reference edge
  bool pending_ = false;         // on_pps returned a correction not yet applied()
  std::int64_t pending_error_us_ = 0;
  std::int64_t last_corrected_us_ = -1;  // board time of the last applied correction
  bool rtc_set_ = false;
  // rate error windows
  std::int64_t win_drift_us_ = 0;
  std::int64_t win_span_us_ = 0;
  std::int32_t ppm_published_ = kPpmUnknown;
};

}  // namespace lazo::fw
