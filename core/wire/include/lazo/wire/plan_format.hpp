// lazo native plan, format version 2 (specified byte by byte in docs/formats.md section 2),
// and the cubic Hermite interpolation of keyframes shared by the executor, the simulator and
// the tests.
//
// Layout (all integers little-endian, doubles IEEE-754 binary64 bit patterns, little-endian):
//
//   preamble  16 bytes: magic 89 4C 5A 50 0D 0A 1A 0A ("\x89LZP\r\n\x1A\n"), version u16 = 2
//             (3: the mount has a pointing model: a term or a model flag), flags u16 = 0, total
//             length u32 (bytes of the whole plan, trailer included)
//   blocks    each: type u16, payload length u32, payload, CRC-32 u32 of type+length+payload
//             1 HEAD (248 bytes: start instant, element set, station, mount, refraction, ...;
//               version 3: then the mount's pointing model, 4 + 4 per term)
//             2 KEYS (keyframes: predicted and delta-coded varints, ~4..10 bytes each)
//             3 WIND (emission windows)
//             in this order; blocks of type >= 0x8000 are optional (skipped by readers)
//   trailer   CRC-32 u32 of every byte before it
//
// Keyframe coding (exact integer arithmetic, same result on every machine): times are
// microseconds, positions are integers P in units of 1/256 microstep and rates integers R in
// units of 1/256 microstep/s (the encoder rounds Keyframe::pos_usteps and rate_usteps_s to
// those grids: <= 1/512 microstep at a keyframe; < 0.002 usteps/s of rate, i.e. below 0.003
// microstep of interpolation error over a 10 s segment). Version 1 stored whole microsteps
// (up to 0.5 microstep off the planned trajectory); this reader rejects it
// (kUnsupportedVersion) -- re-plan. Each keyframe after the first
// stores the time step, then per axis the rate's deviation from a linear extrapolation of the
// two previous rates and the position's deviation from the trapezoid rule with those rates:
// for a smooth pass both are a few units and take one or two bytes.
//
// Freestanding: no heap, no exceptions, no I/O; errors are values with the byte offset, the
// block, the item and the field.
#pragma once

#include <cstddef>
#include <cstdint>

#include "lazo/base/result.hpp"
#include "lazo/plan/plan.hpp"  // the plan model and its grids

namespace lazo {

// ---- Constants of format version 2 ----------------------------------------------------------
inline constexpr std::uint8_t kPlanMagic[8] = {0x89, 'L', 'Z', 'P', 0x0D, 0x0A, 0x1A, 0x0A};
inline constexpr std::uint16_t kPlanFormatVersion = 2;
// A plan whose mount has a pointing model (docs/formats.md 2.3): version 3, the same layout with
// the model after the 248 HEAD bytes. A mount without one is written as version 2, byte for
// byte as before the model existed; readers take both.
inline constexpr std::uint16_t kPlanFormatVersionModel = 3;
inline constexpr std::size_t kPlanPreambleBytes = 16;
inline constexpr std::size_t kPlanBlockFrameBytes = 10;  // type + length + CRC
inline constexpr std::size_t kPlanTrailerBytes = 4;
inline constexpr std::size_t kPlanHeadPayloadBytes = 248;  // version 2
// The pointing model's bytes: present u16, flags u16 (pointing.hpp kModelFlag*: bit 0 the
// primary axis has a home switch; other bits 0), then the float32 of every present term in term
// order (pointing.hpp), IEEE-754 bit patterns, little-endian. Written when the model has a term
// or a flag (a mount with a home switch and no term yet: 4 bytes). Shared by the HEAD of
// version 3 and the mount record of version 2 (element_record.hpp).
inline constexpr std::size_t kPointingModelFixedBytes = 4;
inline constexpr std::size_t kPointingModelMaxBytes =
    kPointingModelFixedBytes + 4 * static_cast<std::size_t>(kPointingTermCount);  // 56
inline constexpr std::size_t kPlanHeadPayloadMaxBytes = kPlanHeadPayloadBytes +
                                                        kPointingModelMaxBytes;  // 304
// The range of a term value (the model's own, mount.hpp): |angle| <= kMaxModelAngleDeg,
// |scale| <= kMaxModelScale.
bool pointing_term_in_range(PointingTerm t, double value);
inline constexpr std::uint16_t kPlanBlockHead = 1;
inline constexpr std::uint16_t kPlanBlockKeyframes = 2;
inline constexpr std::uint16_t kPlanBlockWindows = 3;
inline constexpr std::uint16_t kPlanBlockOptionalFirst = 0x8000;
// The rate and position grids (kPlanRateUnitsPerUstepS, kPlanPosUnitsPerUstep) are the plan's
// own (lazo/plan/plan.hpp): the planner quantises to them, the format stores them.
// Time step between consecutive keyframes: 1 .. 2^31 - 1 us (~35.8 min).
inline constexpr std::int64_t kPlanMaxKeyframeStepUs = (std::int64_t{1} << 31) - 1;
// |time| of any keyframe or window edge: <= 2^53 us (~285 years).
inline constexpr std::int64_t kPlanMaxAbsTimeUs = std::int64_t{1} << 53;
// The smallest possible plan (one keyframe, no window) and a bound for any plan.
inline constexpr std::size_t kPlanFixedBytes = kPlanPreambleBytes + 3 * kPlanBlockFrameBytes +
                                               kPlanHeadPayloadBytes + kPlanTrailerBytes;  // 298

// ---- Errors ---------------------------------------------------------------------------------
enum class PlanFormatErrorCode : std::uint8_t {
  kBufferTooSmall,      // encoder: the output needs `value` bytes
  kTruncated,           // decoder: the data ends before byte `offset` + `value`
  kBadMagic,            // the first 8 bytes are not the magic
  kUnsupportedVersion,  // version `value` (this reader knows 2 and 3)
  kReservedNotZero,     // a reserved field at `offset` is not 0
  kLengthMismatch,      // the total length (`value`) disagrees with the blocks or is too small
  kBlockCrc,            // CRC mismatch in block number `block_index` (type `block_type`)
  kFileCrc,             // CRC mismatch of the whole plan (the trailer)
  kUnknownBlock,        // a mandatory block type this reader does not know
  kBlockOrder,          // HEAD, KEYS, WIND missing, repeated or out of order
  kBlockLength,         // a payload length wrong for its block, or bytes left over in it
  kBadVarint,           // an overlong or non-minimal varint at `offset`
  kNonMonotonicTime,    // keyframe `item` is not later than its predecessor
  kValueRange,          // `field` of `item` (axis `axis`) outside the format's range
  kInvalidField,        // header `field` (axis `axis`) is not valid (NaN, unknown enum, ...)
  kCapacity,            // decoder: the caller arrays hold fewer than `value` entries
  kNoKeyframes,         // a plan needs at least one keyframe
  kWindowOrder,         // window `item` is empty, or starts before the previous one ends
  kReadFailed,          // streaming decoder: the byte source could not read at `offset`
  kNonCanonical,        // `field` of `item` (axis `axis`) at `offset` is not encoded as the encoder
                        // writes it (a value with a second encoding, docs/formats.md 2.4)
};
const char* to_string(PlanFormatErrorCode c);

enum class PlanField : std::uint8_t {
  kNone,
  kStart,
  kElementsEpoch,
  kMountType,
  kAlignment,
  kRefraction,
  kStation,
  kDut1,
  kTimeBias,
  kFullStepsPerRev,
  kMicrosteps,
  kGearRatio,
  kDirection,
  kSoftLimits,
  kMaxRate,
  kMaxAccel,
  kBacklash,
  kHome,
  kKeyframeTime,
  kKeyframePosition,
  kKeyframeRate,
  kWindowTime,
  kCount,
  kModel,  // the mount's pointing model (version 3): a term out of range, or none present
};
const char* to_string(PlanField f);

struct PlanFormatError {
  PlanFormatErrorCode code;
  PlanField field = PlanField::kNone;
  std::uint8_t axis = 0;
  std::uint16_t block_type = 0;
  std::uint32_t block_index = 0;  // 0-based order of the block in the file
  std::size_t offset = 0;         // byte offset in the encoded plan
  std::size_t item = 0;           // keyframe or window index
  std::uint64_t value = 0;        // bytes / entries needed, version found, ...
};
// One line of text ("CRC mismatch in block 1 (type 2, KEYS) at offset 274") into out
// (NUL-terminated); returns its length.
std::size_t describe(const PlanFormatError& e, char* out, std::size_t cap);

// ---- Encoder --------------------------------------------------------------------------------
// Checks the plan (the same rules the decoder applies) and writes it into out[0 .. cap).
// Returns the number of bytes; kBufferTooSmall carries the size needed. out may be null when
// cap == 0 (size query).
Result<std::size_t, PlanFormatError> encode_plan(const PlanView& plan, std::uint8_t* out,
                                                 std::size_t cap);
// The encoded size alone.
Result<std::size_t, PlanFormatError> encoded_plan_size(const PlanView& plan);

// ---- Decoder --------------------------------------------------------------------------------
struct PlanInfo {
  std::uint16_t version;
  std::size_t total_bytes;  // the plan's length (the data may continue after it)
  std::size_t keyframe_count;
  std::size_t window_count;
};
// Verifies the frame (magic, version, lengths, every CRC) and reads the counts, so that the
// caller can size the arrays for decode_plan().
Result<PlanInfo, PlanFormatError> inspect_plan(const std::uint8_t* data, std::size_t size);

// Decodes into caller arrays; the returned view points into them. Never reads outside
// data[0 .. size) and never writes beyond the capacities.
Result<PlanView, PlanFormatError> decode_plan(const std::uint8_t* data, std::size_t size,
                                              Keyframe* keyframes, std::size_t keyframe_cap,
                                              EmissionWindow* windows, std::size_t window_cap);
// The same into the caller's view (no PlanView copied through a Result: the header is ~300
// bytes, a lot of stack on the board). *out is unspecified on error.
Result<void, PlanFormatError> decode_plan(const std::uint8_t* data, std::size_t size,
                                          Keyframe* keyframes, std::size_t keyframe_cap,
                                          EmissionWindow* windows, std::size_t window_cap,
                                          PlanView* out);

// The header rules shared by encoder and decoder (finite numbers, known enums, positive
// limits, min < max, direction +-1, the model's terms in range, ...).
Result<void, PlanFormatError> validate_plan_header(const PlanHeader& h);
// The mount's part of those rules alone (a mount record: no header to build around it).
Result<void, PlanFormatError> validate_plan_mount(const MountConfig& m);

// The format version a plan of this header is written in: 2, or 3 when the mount's model is on
// the wire (pointing_model_on_wire).
std::uint16_t plan_format_version(const PlanHeader& h);
// The model has bytes on the wire: a term, or a flag. Neither: the plan and the mount record are
// written as before the model existed (version 2 / 1), byte for byte.
bool pointing_model_on_wire(const PointingModel& m);
// The model's encoded size: 0 when it is not on the wire, else kPointingModelFixedBytes + 4 per
// term.
std::size_t pointing_model_bytes(const PointingModel& m);
// Writes pointing_model_bytes(m) bytes (nothing for a model not on the wire).
void encode_pointing_model(const PointingModel& m, std::uint8_t* out);
// Reads a model of exactly n bytes: the present mask with no bit >= kPointingTermCount, no flag
// bit outside kModelFlagsKnown, a term or a flag, n matching the mask, every value finite and in
// range (pointing_term_in_range). The error's offset is the offending byte's in [0, n) (the
// caller adds where the model starts): kReservedNotZero at 2 for an unknown flag bit, else
// kInvalidField of PlanField::kModel (at 0 for the size or the mask, at the term's value for a
// value out of range). Shared by the plan's HEAD and the mount record, which names it its way.
Result<PointingModel, PlanFormatError> decode_pointing_model(const std::uint8_t* in, std::size_t n);

// ---- Streaming decoder ------------------------------------------------------------------------
// The same decoder as decode_plan() (decode_plan is this code over a memory source), for plans
// whose keyframes do not fit RAM: the bytes stay where they are (a buffer, the board's EEPROM)
// and are read through `read` in small chunks; keyframes are decoded one at a time, in order.
// RAM: one PlanStream (header, the first and last keyframe, a KeyframeReader) regardless of
// the plan's length.
struct PlanSource {
  // Reads n bytes at offset (offset + n <= size); false: the bytes cannot be read now.
  bool (*read)(const void* ctx, std::size_t offset, std::uint8_t* out, std::size_t n) = nullptr;
  const void* ctx = nullptr;
  std::size_t size = 0;
};
// A source over data[0 .. size) in memory.
PlanSource plan_source_memory(const std::uint8_t* data, std::size_t size);

inline constexpr std::size_t kPlanReaderCacheBytes = 32;

// Bounded sequential reader of [pos, end) of a source, through a kPlanReaderCacheBytes cache.
class PlanByteReader {
 public:
  PlanByteReader() = default;
  PlanByteReader(const PlanSource& src, std::size_t from, std::size_t to)
      : src_(src), pos(from), end(to) {}
  // LEB128, at most 10 bytes, minimal; or kBadVarint (malformed, or past end) or kReadFailed
  // (the source could not read; io_failed is set).
  Result<std::uint64_t, PlanFormatErrorCode> varint();
  void seek(std::size_t p) { pos = p; }

 private:
  Result<std::uint8_t, PlanFormatErrorCode> byte();
  PlanSource src_{};
  std::uint8_t cache_[kPlanReaderCacheBytes] = {};
  std::size_t cache_off_ = 0;
  std::size_t cache_n_ = 0;

 public:
  std::size_t pos = 0;
  std::size_t end = 0;
  bool io_failed = false;
};

// The keyframe predictor state of one axis (docs/formats.md 2.4), shared by encoder and decoders.
struct PlanAxisPredictor {
  std::int64_t p = 0;       // P_{k-1}
  std::int64_t r = 0;       // R_{k-1}
  std::int64_t r_prev = 0;  // R_{k-2}
  std::int64_t h_prev = 0;  // t_{k-1} - t_{k-2} (0: none yet)
  [[nodiscard]] std::int64_t rate(std::int64_t h) const;
  [[nodiscard]] std::int64_t position(std::int64_t h, std::int64_t r_now) const;
  void push(std::int64_t h, std::int64_t p_now, std::int64_t r_now);
};

// Why KeyframeReader::next() has no keyframe: the end of the block, or a decoding error (a
// read failure of a streamed source), which the reader's error() gives with its context. A
// one-byte code, not the error struct: next() runs per keyframe on the board, and the struct
// would be copied through every Result of the loop.
enum class NoKeyframe : std::uint8_t { kEnd, kError };
const char* to_string(NoKeyframe c);

// Sequential decoder of the KEYS block (made by open_plan, which has checked the whole block).
class KeyframeReader {
 public:
  KeyframeReader() = default;
  [[nodiscard]] std::size_t count() const { return n_; }
  [[nodiscard]] std::size_t index() const { return k_; }  // keyframes returned so far
  // The next keyframe, or why there is none: kEnd (index() == count()), or kError (then
  // failed(), and error() says which; the reader stays failed until rewind()).
  Result<Keyframe, NoKeyframe> next();
  void rewind();
  [[nodiscard]] bool failed() const { return failed_; }
  [[nodiscard]] const PlanFormatError& error() const { return err_; }

 private:
  friend struct KeyframeReaderAccess;
  PlanByteReader r_{};
  std::size_t first_ = 0;  // offset of keyframe 0 (after the count)
  std::size_t n_ = 0;
  std::size_t k_ = 0;
  PlanAxisPredictor pred_[2]{};
  std::int64_t t_prev_ = 0;
  bool failed_ = false;
  PlanFormatError err_{PlanFormatErrorCode::kTruncated};
};

struct PlanStream {
  PlanHeader header;
  std::size_t total_bytes;
  std::size_t keyframe_count;
  Keyframe first;
  Keyframe last;
  KeyframeReader keys;            // positioned at keyframe 0
  const EmissionWindow* windows;  // decoded into the caller's array (null when none)
  std::size_t window_count;
};
// Checks the plan exactly as decode_plan() does (frame, CRCs, header, every keyframe, windows)
// and returns a stream over its keyframes; the windows are decoded into windows[0 .. cap).
Result<PlanStream, PlanFormatError> open_plan(const PlanSource& src, EmissionWindow* windows,
                                              std::size_t window_cap);
// The same into the caller's stream (the board opens into its own PlanStream: no copy of the
// header through a Result). *out is unspecified on error.
Result<void, PlanFormatError> open_plan(const PlanSource& src, EmissionWindow* windows,
                                        std::size_t window_cap, PlanStream* out);

// ---- Incremental encoder ----------------------------------------------------------------------
// Writes exactly the bytes of encode_plan(), one keyframe at a time, to a sink that appends
// (a board generating its own plan: no keyframe array; the bytes go out page by page). RAM: one
// PlanEncoder (a 64-byte staging buffer and the predictor state) whatever the plan's length.
// The keyframe count is given to begin() (it is the first varint of KEYS); the total length
// and the KEYS payload length are only known at finish(): they are sent as zeros and finish()
// returns them as two patches (offset + 4 bytes) the caller writes over those zeros. The CRCs
// need no second pass: CRC-32 is linear, so finish() adds the contribution of the patched bytes
// to the running CRCs.
struct PlanSink {
  // Appends n bytes; false: the bytes could not be stored (the encoder stops).
  bool (*write)(void* ctx, const std::uint8_t* data, std::size_t n) = nullptr;
  void* ctx = nullptr;
};
struct PlanPatch {
  std::size_t offset;     // in the plan
  std::uint8_t bytes[4];  // u32 little-endian
};
inline constexpr std::size_t kPlanEncoderStageBytes = 64;

// The byte sink state shared by encode_plan() and PlanEncoder (raw CRC registers).
struct PlanSinkState {
  std::uint8_t* out = nullptr;
  std::size_t cap = 0;
  std::size_t pos = 0;  // bytes produced so far
  std::uint32_t block = 0xFFFFFFFFu;
  std::uint32_t file = 0xFFFFFFFFu;
  std::size_t file_n = 0;          // bytes fed to the plan CRC
  const PlanSink* sink = nullptr;  // set: out[0 .. cap) is a staging buffer drained into it
  std::size_t base = 0;            // pos of out[0] when staging
  bool failed = false;
};

class PlanEncoder {
 public:
  // Checks the header; writes the preamble, HEAD and the start of KEYS.
  Result<void, PlanFormatError> begin(const PlanHeader& header, std::size_t keyframe_count,
                                      const PlanSink& sink);
  // The next keyframe (the same checks as encode_plan: range, strictly increasing, step).
  Result<void, PlanFormatError> add(const Keyframe& k);
  // After keyframe_count add()s: the windows, the CRCs, the trailer. Returns the plan's length;
  // patches[0] (the total length) and patches[1] (the KEYS length) must then be written.
  Result<std::size_t, PlanFormatError> finish(const EmissionWindow* windows,
                                              std::size_t window_count, PlanPatch (&patches)[2]);
  [[nodiscard]] std::size_t bytes_written() const { return st_.pos; }
  [[nodiscard]] std::size_t keyframes_added() const { return k_; }

 private:
  PlanSink sink_{};
  std::uint8_t stage_[kPlanEncoderStageBytes] = {};
  PlanSinkState st_{};
  PlanAxisPredictor pred_[2]{};
  Keyframe prev_{};
  std::size_t n_ = 0;
  std::size_t k_ = 0;
  std::size_t keys_len_at_ = 0;     // offset of the KEYS length field
  std::size_t keys_len_crc_n_ = 0;  // plan-CRC bytes before it
  std::size_t keys_payload_at_ = 0;
  bool open_ = false;
};

// ---- Cubic Hermite interpolation of the keyframes ---------------------------------------------
// Between keyframes a (at t_a) and b the axis position is the cubic Hermite spline of the two
// positions and rates; with s = (t - t_a) / (t_b - t_a) and h = (t_b - t_a) in seconds:
//   p(s) = p_a + s (c1 + s (c2 + s c3)),  c1 = h r_a,  c2 = 3 dp - 2 h r_a - h r_b,
//   c3 = -2 dp + h r_a + h r_b,  dp = p_b - p_a.
// At t_first and t_last exactly: the keyframe's position and rate. Outside [t_first, t_last]
// the position is held at the end keyframe (rate and acceleration 0).
struct AxisSample {
  double pos_usteps;
  double rate_usteps_s;
  double accel_usteps_s2;
};

struct HermiteSegment {
  std::int64_t t0_us;
  std::int64_t t1_us;
  double inv_h_us;  // 1 / (t1 - t0) in 1/us (0: a held position)
  double inv_h_s;   // 1 / (t1 - t0) in 1/s
  double p0;
  double c1;  // position: p0 + s (c1 + s (c2 + s c3))
  double c2;
  double c3;
  double r1;  // rate: r1 + s (r2 + s r3) = (c1 + 2 c2 s + 3 c3 s^2) / h
  double r2;
  double r3;
};
HermiteSegment hermite_segment(const Keyframe& a, const Keyframe& b, int axis);
// A constant segment (a held position), valid for every t.
HermiteSegment hermite_hold(double pos_usteps);
AxisSample hermite_eval(const HermiteSegment& seg, std::int64_t t_us);

// Position, rate and acceleration of one axis at t_us (O(log n)).
AxisSample interpolate_axis(const Keyframe* kf, std::size_t n, int axis, std::int64_t t_us);
inline AxisSample interpolate_axis(const PlanView& plan, int axis, std::int64_t t_us) {
  return interpolate_axis(plan.keyframes, plan.keyframe_count, axis, t_us);
}

// Sequential evaluation: O(1) amortised for non-decreasing times (falls back to a binary
// search when t jumps backwards). Holds a pointer to the caller's keyframes.
// Over a keyframe array, or over a PlanStream (keyframes pulled from its reader as the segments
// end; a backward jump rewinds the reader). Both give bit-identical samples for the same plan.
class HermiteCursor {
 public:
  HermiteCursor() = default;
  HermiteCursor(const Keyframe* kf, std::size_t n, int axis);
  HermiteCursor(const PlanStream& plan, int axis);
  AxisSample at(std::int64_t t_us);
  // Streaming: the reader failed (a read error); the last segment is held from then on.
  [[nodiscard]] bool failed() const { return failed_; }

 private:
  void load(std::size_t k);
  Result<void, NoKeyframe> restart();
  const Keyframe* kf_ = nullptr;
  std::size_t n_ = 0;
  int axis_ = 0;
  std::size_t k_ = 0;  // current segment index
  HermiteSegment seg_{};
  // streaming
  bool stream_ = false;
  bool failed_ = false;
  KeyframeReader keys_{};
  Keyframe a_{}, b_{}, first_{}, last_{};
};

}  // namespace lazo
