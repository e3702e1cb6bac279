// labosat-v1: the plan of the reference design (docs/formats.md section 1), byte-compatible
// with its board (STM32F103 + 4 x AT24C256). A plan is a list of 32-bit words plus a few
// header values:
//
//   word = time_ms << 8 | az_steps << 4 | el_steps
//          bits 31..8  time, integer milliseconds after the reference time (<= 2^24 - 1)
//          bits  7..4  azimuth steps issued at that time (0..15, magnitude)
//          bits  3..0  elevation steps issued at that time (0..15, magnitude)
//   header: reference time (integer unix seconds of the first sample), number of words,
//           start elevation (steps), culmination instant (ms after the reference time),
//           azimuth direction (+1 clockwise, -1 counter-clockwise), start azimuth (steps,
//           the first azimuth mapped to -180..180 deg).
//
// Step directions are implied: every azimuth step goes in the azimuth direction; elevation
// steps of words whose time is before the culmination instant go up, the others go down.
//
// What lazo does differently from the reference's generator (and why the words are still
// exactly what its board replays): the reference accumulated |delta angle| per axis and
// emitted floor(acc / step), carrying the remainder across the elevation reversal, which
// makes the replayed elevation drift by up to two steps after culmination. lazo quantises the
// SIGNED axis position instead: the commanded position after the word of sample k is
// round(track_k / step) on both axes, so at every sample the replayed angle is within half a
// step of the track. (The literal reference algorithm lives in tests/core/wire/test_labosat.cpp as
// an oracle only.) Everything the format cannot express is refused with an error naming the
// sample: more than 15 steps on an axis between two samples, a time beyond 2^24 - 1 ms, the
// azimuth direction reversing, a second elevation reversal, an elevation below the home
// switch, more words than the board stores (4 x 32 KiB = 32768 words).
//
// Upload (reference design "Upload"): the pure functions at the end produce the byte payload
// of each stage; the protocol state machine that waits for the board's 0x01 bytes is not
// here.
//
// Freestanding: no heap, no exceptions, no I/O; errors are values.
#pragma once

#include <cstddef>
#include <cstdint>

#include "lazo/base/result.hpp"

namespace lazo {

// ---- Limits of the format and of the board --------------------------------------------------
inline constexpr std::uint32_t kLabosatMaxTimeMs = (1u << 24) - 1u;  // ~279.6 min
inline constexpr std::uint32_t kLabosatMaxStepsPerWord = 15;
inline constexpr std::size_t kLabosatStorageBytes = 4u * 32768u;            // 4 x AT24C256
inline constexpr std::size_t kLabosatMaxWords = kLabosatStorageBytes / 4u;  // 32768
inline constexpr std::size_t kLabosatWordsPerBlock = 1000;           // RAM buffer of the board
inline constexpr std::uint32_t kLabosatNoCulmination = 0xFFFFFFFFu;  // elevation never falls
inline constexpr double kLabosatDefaultDegPerStep = 0.05625;         // 0.9 deg / 16
// |start position| (steps) a plan may have: the replay of 32768 words of 15 steps from it
// stays inside int32 (labosat_validate refuses more: kStartRange).
inline constexpr std::int32_t kLabosatMaxStartSteps =
    2147483647 - static_cast<std::int32_t>(kLabosatMaxStepsPerWord * kLabosatMaxWords);

// Protocol bytes.
inline constexpr std::uint8_t kLabosatAck = 0x01;          // "ready" / "go on"
inline constexpr std::uint8_t kLabosatStoredOk = 0x01;     // final byte: EEPROM written
inline constexpr std::uint8_t kLabosatStoreFailed = 0x02;  // final byte: EEPROM failure

// ---- Data -----------------------------------------------------------------------------------
// A sampled az/el track: sample k is at unix_ms[k] (strictly increasing), azimuth az_deg[k]
// (any value; the 359 -> 0 wrap is unwrapped by taking the shorter way), elevation el_deg[k].
// It should run from the first sample above the start elevation to the set.
struct LabosatTrack {
  const std::int64_t* unix_ms = nullptr;
  const double* az_deg = nullptr;
  const double* el_deg = nullptr;
  std::size_t count = 0;
};

struct LabosatSettings {
  double az_deg_per_step = kLabosatDefaultDegPerStep;  // theta_mec of the azimuth axis
  double el_deg_per_step = kLabosatDefaultDegPerStep;  // theta_mec of the elevation axis
};

// The values the board receives besides the words.
struct LabosatHeader {
  std::uint32_t reference_time_s = 0;  // unix seconds (floor of the first sample's time)
  std::uint32_t word_count = 0;        // "number of points"
  std::int32_t start_el_steps = 0;     // elevation at the first sample, steps above home (>= 0)
  std::uint32_t culmination_ms = kLabosatNoCulmination;  // ms after reference_time_s
  std::int8_t az_direction = 1;     // +1 clockwise (azimuth increasing), -1 counter-clockwise
  std::int32_t start_az_steps = 0;  // azimuth at the first sample mapped to -180..180, steps
};

struct LabosatWord {
  std::uint32_t time_ms;  // after the reference time
  std::uint8_t az_steps;  // 0..15
  std::uint8_t el_steps;  // 0..15
};
constexpr std::uint32_t labosat_pack(std::uint32_t time_ms, std::uint32_t az_steps,
                                     std::uint32_t el_steps) {
  return (time_ms << 8) | ((az_steps & 0xFu) << 4) | (el_steps & 0xFu);
}
constexpr LabosatWord labosat_unpack(std::uint32_t w) {
  return LabosatWord{w >> 8, static_cast<std::uint8_t>((w >> 4) & 0xFu),
                     static_cast<std::uint8_t>(w & 0xFu)};
}

// ---- Errors ---------------------------------------------------------------------------------
enum class LabosatErrorCode : std::uint8_t {
  kEmptyTrack,          // no samples (or a null array)
  kBadStepSize,         // deg_per_step not finite, or outside 1e-6 .. 90 deg
  kNonFinite,           // a NaN/infinite angle at `index`
  kAngleRange,          // elevation outside -90..90 or |azimuth| > 3600 deg at `index`
  kTimeNotIncreasing,   // unix_ms[index] <= unix_ms[index - 1]
  kReferenceTimeRange,  // the first sample is outside unix seconds 0 .. 2^32 - 1
  kTimeOverflow,        // sample `index` is more than 2^24 - 1 ms after the reference time
  kTooManySteps,        // sample `index` needs `value` (> 15) steps on `axis`
  kAzimuthReversal,     // the azimuth steps change direction at sample `index`
  kElevationReversal,   // the elevation rises again after culmination, at sample `index`
  kElevationBelowHome,  // the elevation at sample `index` is below 0 steps (the home switch)
  kStorageExceeded,     // `value` words: more than the board's 32768
  kBufferTooSmall,      // the caller buffer holds fewer than `value` words / bytes
  kFieldTooLong,        // an ASCII upload field does not fit with its NUL (value = length)
  kBadText,             // an ASCII upload field does not parse (byte `index`)
  kBadDirection,        // az_direction is not +1 or -1
  kWordTimeOrder,       // decoder: word `index` is earlier than word `index - 1`
  kWordCountMismatch,   // decoder: header.word_count != number of words given
  kStartRange,          // decoder: |start_az_steps| or start_el_steps beyond kLabosatMaxStartSteps
};
const char* to_string(LabosatErrorCode c);

struct LabosatError {
  LabosatErrorCode code;
  std::size_t index = 0;     // sample index (encoder), word index (decoder), byte (text)
  std::int64_t time_ms = 0;  // unix ms of that sample (encoder) / ms after reference (decoder)
  std::uint8_t axis = 0;     // 0 azimuth, 1 elevation (kTooManySteps)
  std::int64_t value = 0;    // steps needed, words needed, field length
};
// "sample 123 (unix ms 1661...): needs 17 azimuth steps (max 15)" into out (NUL-terminated);
// returns the length.
std::size_t describe(const LabosatError& e, char* out, std::size_t cap);

// ---- Encoder --------------------------------------------------------------------------------
// Writes the words into words[0 .. capacity) and returns the header (word_count included).
// On error nothing useful is in `words`.
//
//   step position of sample k:  Az_k = floor(A_k / az_step + 1/2),  El_k = floor(e_k / el_step +
//   1/2) A_0 = az_deg[0] mapped to (-180, 180], A_k = A_{k-1} + (az_k - az_{k-1} wrapped to
//   (-180, 180]); e_k = el_deg[k]. Sample k >= 1 yields the word
//   (unix_ms[k] - 1000 * reference_time_s, |Az_k - Az_{k-1}|, |El_k - El_{k-1}|), dropped when
//   both are 0. culmination_ms = time of the first sample whose elevation is lower than its
//   predecessor's (kLabosatNoCulmination if none). az_direction = sign of the first non-zero
//   azimuth step (of the track's first non-zero change if no step, +1 if none).
Result<LabosatHeader, LabosatError> labosat_encode(const LabosatTrack& track,
                                                   const LabosatSettings& settings,
                                                   std::uint32_t* words, std::size_t capacity);

// ---- Decoder / replay -----------------------------------------------------------------------
// Checks a header + words the way a careful board would: count, order of times, direction.
Result<void, LabosatError> labosat_validate(const LabosatHeader& h, const std::uint32_t* words,
                                            std::size_t n);

// Commanded position in steps (absolute: start + signed steps issued so far).
struct LabosatPosition {
  std::int32_t az_steps;
  std::int32_t el_steps;
};

// The direction (+1 / -1) of the elevation steps of a word at time_ms.
constexpr int labosat_el_direction(const LabosatHeader& h, std::uint32_t time_ms) {
  return time_ms < h.culmination_ms ? 1 : -1;
}

// The signed steps of one word: the step events the board issues at time_ms.
struct LabosatSteps {
  std::uint32_t time_ms;  // after the reference time
  std::int8_t az;         // -15..15, the sign from the azimuth direction
  std::int8_t el;         // -15..15, up before the culmination instant, down from it on
};
constexpr LabosatSteps labosat_steps(const LabosatHeader& h, std::uint32_t word) {
  const LabosatWord w = labosat_unpack(word);
  return LabosatSteps{w.time_ms, static_cast<std::int8_t>(h.az_direction * w.az_steps),
                      static_cast<std::int8_t>(labosat_el_direction(h, w.time_ms) * w.el_steps)};
}

// Sequential replay, as the board does it: advance(t) issues every word with time <= t (in
// order); the position is then the commanded one at t. O(1) amortised per word.
class LabosatReplay {
 public:
  LabosatReplay(const LabosatHeader& h, const std::uint32_t* words, std::size_t n)
      : h_(h), words_(words), n_(n), pos_{h.start_az_steps, h.start_el_steps} {}
  // Issues the words due by t_ms (ms after the reference time). If `delta` is not null, the
  // signed steps issued by this call are added to out->az_steps / el_steps.
  void advance(std::uint32_t t_ms, LabosatPosition* delta = nullptr);
  [[nodiscard]] LabosatPosition position() const { return pos_; }
  [[nodiscard]] std::size_t next_word() const { return next_; }
  [[nodiscard]] bool finished() const { return next_ >= n_; }
  // Time of the next word to be issued (kLabosatNoCulmination when finished).
  [[nodiscard]] std::uint32_t next_time_ms() const;

 private:
  LabosatHeader h_;
  const std::uint32_t* words_;
  std::size_t n_;
  std::size_t next_ = 0;
  LabosatPosition pos_;
};

// Position at t_ms from scratch (binary search of the last word due + a pass over the words
// before it: O(n)). For random access; use LabosatReplay for sequential times.
LabosatPosition labosat_position_at(const LabosatHeader& h, const std::uint32_t* words,
                                    std::size_t n, std::uint32_t t_ms);

// Angles of a position (degrees; azimuth not wrapped, i.e. may leave -180..180 during a pass).
struct LabosatAngles {
  double az_deg;
  double el_deg;
};
constexpr LabosatAngles labosat_angles(const LabosatPosition& p, const LabosatSettings& s) {
  return {static_cast<double>(p.az_steps) * s.az_deg_per_step,
          static_cast<double>(p.el_steps) * s.el_deg_per_step};
}

// ---- Upload payloads (reference design "Upload") ---------------------------------------------
// Every function writes into out[0 .. cap) and returns the number of bytes written, or
// kBufferTooSmall (value = bytes needed). Multi-byte integers are big-endian.
inline constexpr std::size_t kLabosatU32Bytes = 4;             // stages 2 (clock) and 3 (alarm)
inline constexpr std::size_t kLabosatParamsBytes = 12;         // stage 4
inline constexpr std::size_t kLabosatDirectionFieldBytes = 4;  // stage 5, first field
inline constexpr std::size_t kLabosatStartAzFieldBytes = 7;    // stage 5, second field
inline constexpr std::size_t kLabosatTextBytes = kLabosatDirectionFieldBytes +
                                                 kLabosatStartAzFieldBytes;  // stage 5: 11 bytes

constexpr void put_u32_be(std::uint32_t v, std::uint8_t* out) {
  out[0] = static_cast<std::uint8_t>(v >> 24);
  out[1] = static_cast<std::uint8_t>(v >> 16);
  out[2] = static_cast<std::uint8_t>(v >> 8);
  out[3] = static_cast<std::uint8_t>(v);
}
constexpr std::uint32_t get_u32_be(const std::uint8_t* in) {
  return (static_cast<std::uint32_t>(in[0]) << 24) | (static_cast<std::uint32_t>(in[1]) << 16) |
         (static_cast<std::uint32_t>(in[2]) << 8) | static_cast<std::uint32_t>(in[3]);
}

// Stage 2 (the current unix time, sent at the whole second) and stage 3 (the alarm = the
// reference time): one u32.
Result<std::size_t, LabosatError> labosat_u32_payload(std::uint32_t v, std::uint8_t* out,
                                                      std::size_t cap);
// Stage 4: word count, start elevation (steps), culmination (ms): three u32.
Result<std::size_t, LabosatError> labosat_params_payload(const LabosatHeader& h, std::uint8_t* out,
                                                         std::size_t cap);
// Stage 5: the azimuth direction as ASCII decimal ("1" or "-1") NUL-padded to 4 bytes, then
// the start azimuth as ASCII decimal ("-3199", "0", "150") NUL-padded to 7 bytes. At least one
// NUL ends each field (so the board's C string functions stop inside it): the start azimuth
// has at most 6 characters, -99999..999999 steps; beyond that kFieldTooLong.
Result<std::size_t, LabosatError> labosat_text_payload(const LabosatHeader& h, std::uint8_t* out,
                                                       std::size_t cap);
// Stage 6: words[first .. first + count) as big-endian u32 (4 * count bytes).
Result<std::size_t, LabosatError> labosat_words_payload(const std::uint32_t* words,
                                                        std::size_t first, std::size_t count,
                                                        std::uint8_t* out, std::size_t cap);
// Stage 6 pauses, counted as the reference host counts (docs/protocol.md, labosat-v1 stage 6):
// a counter starts at 0 and is incremented before each point is sent; when it is a multiple of
// 1000 the host first waits for 0x01. So it waits before the word of 0-based index 999, 1999,
// 2999, ... (after 999 words, then after every 1000 further words): the first block on the
// wire is 999 words, every later one 1000 (the last one may be shorter).
constexpr bool labosat_host_waits_before(std::size_t word_index) {
  return (word_index + 1) % kLabosatWordsPerBlock == 0;
}
// Blocks between those pauses: block 0 = words [0, 999), block b >= 1 = [1000 b - 1, 1000 b + 999).
constexpr std::size_t labosat_block_first(std::size_t block) {
  return block == 0 ? 0 : block * kLabosatWordsPerBlock - 1;
}
constexpr std::size_t labosat_block_count(std::size_t word_count) {
  return word_count == 0 ? 0 : (word_count + 1 + kLabosatWordsPerBlock - 1) / kLabosatWordsPerBlock;
}
constexpr std::size_t labosat_block_size(std::size_t word_count, std::size_t block) {
  const std::size_t first = labosat_block_first(block);
  const std::size_t end = labosat_block_first(block + 1);
  if (first >= word_count) return 0;
  return (end < word_count ? end : word_count) - first;
}

// The board side of stages 4 and 5 (for the simulator and for round-trip tests).
Result<LabosatHeader, LabosatError> labosat_parse_params(const std::uint8_t* in, std::size_t n,
                                                         LabosatHeader base);
Result<LabosatHeader, LabosatError> labosat_parse_text(const std::uint8_t* in, std::size_t n,
                                                       LabosatHeader base);

}  // namespace lazo
