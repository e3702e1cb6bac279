// lazo native plan format v2 (docs/formats.md section 2) and cubic Hermite interpolation.
#include "lazo/wire/plan_format.hpp"

#include <bit>
#include <cmath>

#include "lazo/base/crc32.hpp"
#include "lazo/base/range.hpp"
#include "lazo/base/text.hpp"

namespace lazo {

namespace {

// ---- Exact integer helpers ------------------------------------------------------------------

// round(n / d) with halves away from zero, exact; d > 0, |n| < 2^63 - 2^32.
std::int64_t round_div(std::int64_t n, std::int64_t d) {
  const std::uint64_t ud = static_cast<std::uint64_t>(d);
  if (n >= 0) {
    const std::uint64_t un = static_cast<std::uint64_t>(n);
    return static_cast<std::int64_t>((2u * un + ud) / (2u * ud));
  }
  const std::uint64_t un = static_cast<std::uint64_t>(-(n + 1)) + 1u;
  return -static_cast<std::int64_t>((2u * un + ud) / (2u * ud));
}

std::int64_t clamp_i64(std::int64_t v, std::int64_t lo, std::int64_t hi) {
  return v < lo ? lo : (v > hi ? hi : v);
}

constexpr std::uint64_t zigzag(std::int64_t v) {
  return (static_cast<std::uint64_t>(v) << 1) ^ static_cast<std::uint64_t>(v >> 63);
}
constexpr std::int64_t unzigzag(std::uint64_t u) {
  return static_cast<std::int64_t>(u >> 1) ^ -static_cast<std::int64_t>(u & 1u);
}

// Position prediction divisor, positions and rates both in 1/256 units:
// (R_a + R_b) / 2 [1/256 ustep/s] * h [us] / 1e6 = position step [1/256 ustep].
static_assert(kPlanRateUnitsPerUstepS == kPlanPosUnitsPerUstep);
constexpr std::int64_t kPosDivisor = 2 * 1'000'000;
// Any valid residual is far below this; larger decoded residuals are rejected before adding.
constexpr std::int64_t kMaxResidual = std::int64_t{1} << 42;

using AxisPredictor = PlanAxisPredictor;

// True when R / 256 is exactly a float (at most 24 significant bits: every |R| <= 2^24 and,
// above, multiples of a power of two): the rates the encoder writes (R = round(float * 256)),
// and so the rates the decoder accepts (docs/formats.md 2.4). Integer-only (no FPU on the M3).
bool rate_fits_float(std::int64_t units) {
  const std::uint64_t u = units < 0 ? static_cast<std::uint64_t>(-(units + 1)) + 1u
                                    : static_cast<std::uint64_t>(units);
  return u == 0 || (u >> std::countr_zero(u)) < (std::uint64_t{1} << 24);
}

// ---- Byte sink with running CRCs (counts past the capacity for size queries) -----------------
// Over a PlanSinkState: in memory (encode_plan) or staged and drained into a PlanSink
// (PlanEncoder).
struct Sink {
  Sink(std::uint8_t* o, std::size_t c) : st(own) {
    own.out = o;
    own.cap = c;
  }
  explicit Sink(PlanSinkState& state) : st(state) {}
  Sink(const Sink&) = delete;
  Sink& operator=(const Sink&) = delete;
  PlanSinkState own{};
  PlanSinkState& st;

  void emit(std::uint8_t b) {
    if (st.sink != nullptr) {
      st.out[st.pos - st.base] = b;
      ++st.pos;
      if (st.pos - st.base == st.cap) drain();
      return;
    }
    if (st.pos < st.cap) st.out[st.pos] = b;
    ++st.pos;
  }
  void drain() {
    if (st.sink == nullptr || st.pos == st.base) return;
    if (!st.failed && !st.sink->write(st.sink->ctx, st.out, st.pos - st.base)) st.failed = true;
    st.base = st.pos;
  }
  void put(std::uint8_t b) {
    emit(b);
    st.block = crc32_byte(st.block, b);
    st.file = crc32_byte(st.file, b);
    ++st.file_n;
  }
  // A block's own CRC: outside both running CRCs (see docs/formats.md 2.2 on why the plan CRC
  // skips them).
  void put_block_crc(std::uint32_t v) {
    for (int i = 0; i < 4; ++i) emit(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void u16(std::uint16_t v) {
    put(static_cast<std::uint8_t>(v));
    put(static_cast<std::uint8_t>(v >> 8));
  }
  void u32(std::uint32_t v) {
    for (int i = 0; i < 4; ++i) put(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void u64(std::uint64_t v) {
    for (int i = 0; i < 8; ++i) put(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void i64(std::int64_t v) { u64(static_cast<std::uint64_t>(v)); }
  void f64(double v) { u64(std::bit_cast<std::uint64_t>(v)); }
  void varint(std::uint64_t v) {
    while (v >= 0x80u) {
      put(static_cast<std::uint8_t>(v | 0x80u));
      v >>= 7;
    }
    put(static_cast<std::uint8_t>(v));
  }
  void svarint(std::int64_t v) { varint(zigzag(v)); }
};

// CRC-32 is linear over GF(2): update(s, x ^ y) = update(s, x) ^ update(0, y). The register
// change caused by 4 bytes `v` (LE) that were fed as zeros and then followed by `after` bytes.
std::uint32_t crc_patch_delta(std::uint32_t v, std::size_t after) {
  std::uint32_t d = 0;
  for (int i = 0; i < 4; ++i) {
    d = crc32_byte(d, static_cast<std::uint8_t>(v >> (8 * i)));
  }
  for (std::size_t i = 0; i < after; ++i) d = crc32_byte(d, 0);
  return d;
}

// ---- Bounded reader --------------------------------------------------------------------------
struct Reader {
  const std::uint8_t* data;
  std::size_t pos;
  std::size_t end;

  [[nodiscard]] bool has(std::size_t n) const { return n <= end - pos; }
  std::uint8_t u8() { return data[pos++]; }
  std::uint16_t u16() {
    const std::uint16_t v = static_cast<std::uint16_t>(data[pos] | (data[pos + 1] << 8));
    pos += 2;
    return v;
  }
  std::uint32_t u32() {
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i)
      v |= static_cast<std::uint32_t>(data[pos + static_cast<std::size_t>(i)]) << (8 * i);
    pos += 4;
    return v;
  }
  std::uint64_t u64() {
    std::uint64_t v = 0;
    for (int i = 0; i < 8; ++i)
      v |= static_cast<std::uint64_t>(data[pos + static_cast<std::size_t>(i)]) << (8 * i);
    pos += 8;
    return v;
  }
  std::int64_t i64() { return static_cast<std::int64_t>(u64()); }
  double f64() { return std::bit_cast<double>(u64()); }
};

// Every error is built by this one out-of-line function, and every failing Result by
// plan_error<T> (one copy per result type): keeps the decoder small on the Cortex-M3 (no
// PlanFormatError / Result construction inlined at each of the ~40 error sites).
[[gnu::noinline]] PlanFormatError make_error(PlanFormatErrorCode c, std::size_t offset,
                                             PlanField f = PlanField::kNone, std::size_t item = 0,
                                             std::uint8_t axis = 0, std::uint64_t value = 0) {
  PlanFormatError e{c};
  e.offset = offset;
  e.field = f;
  e.item = item;
  e.axis = axis;
  e.value = value;
  return e;
}

template <class T = void>
[[gnu::noinline]] Result<T, PlanFormatError> plan_error(PlanFormatErrorCode c, std::size_t offset,
                                                        PlanField f = PlanField::kNone,
                                                        std::size_t item = 0, std::uint8_t axis = 0,
                                                        std::uint64_t value = 0) {
  return fail(make_error(c, offset, f, item, axis, value));
}

// ---- HEAD payload layout (docs/formats.md 2.3) -----------------------------------------------
constexpr std::size_t kAxisBytes = 68;
constexpr std::size_t kAxisOffset = 112;

std::size_t head_field_offset(PlanField f, std::uint8_t axis) {
  const std::size_t a = kAxisOffset + kAxisBytes * axis;
  switch (f) {
    case PlanField::kStart: return 0;
    case PlanField::kElementsEpoch: return 8;
    case PlanField::kMountType: return 20;
    case PlanField::kRefraction: return 21;
    case PlanField::kStation: return 24;
    case PlanField::kDut1: return 64;
    case PlanField::kTimeBias: return 72;
    case PlanField::kAlignment: return 80;
    case PlanField::kFullStepsPerRev: return a;
    case PlanField::kMicrosteps: return a + 4;
    case PlanField::kGearRatio: return a + 8;
    case PlanField::kSoftLimits: return a + 16;
    case PlanField::kMaxRate: return a + 32;
    case PlanField::kMaxAccel: return a + 40;
    case PlanField::kBacklash: return a + 48;
    case PlanField::kHome: return a + 56;
    case PlanField::kDirection: return a + 64;
    case PlanField::kModel: return kPlanHeadPayloadBytes;
    default: return 0;
  }
}

void write_head(Sink& s, const PlanHeader& h) {
  s.i64(h.start.utc_us);
  s.i64(h.elements_epoch.utc_us);
  s.u32(h.norad_id);
  s.put(static_cast<std::uint8_t>(h.mount.type));
  s.put(static_cast<std::uint8_t>(h.refraction.model));
  s.u16(0);
  s.f64(h.station.lat_deg);
  s.f64(h.station.lon_deg);
  s.f64(h.station.height_m);
  s.f64(h.refraction.pressure_hpa);
  s.f64(h.refraction.temperature_c);
  s.f64(h.dut1_s);
  s.f64(h.time_bias_s);
  s.f64(h.mount.alignment.az_offset_deg);
  s.f64(h.mount.alignment.el_index_deg);
  s.f64(h.mount.alignment.tilt_north_deg);
  s.f64(h.mount.alignment.tilt_east_deg);
  for (const AxisConfig& a : h.mount.axis) {
    s.u32(a.full_steps_per_rev);
    s.u32(a.microsteps);
    s.f64(a.gear_ratio);
    s.f64(a.min_deg);
    s.f64(a.max_deg);
    s.f64(a.max_rate_deg_s);
    s.f64(a.max_accel_deg_s2);
    s.f64(a.backlash_deg);
    s.f64(a.home_deg);
    s.put(static_cast<std::uint8_t>(a.direction));
    s.put(0);
    s.u16(0);
  }
  std::uint8_t model[kPointingModelMaxBytes];
  const std::size_t n = pointing_model_bytes(h.mount.model);
  encode_pointing_model(h.mount.model, model);
  for (std::size_t i = 0; i < n; ++i) s.put(model[i]);
}

// A header field that breaks the rules, and for a per-axis field which axis.
struct BadField {
  PlanField field;
  std::uint8_t axis = 0;
};
// The header rules (the decoder's and the encoders').
Result<void, BadField> check_header(const PlanHeader& h);

// Reads a HEAD payload at r.pos (kPlanHeadPayloadBytes, then for version 3 the model up to
// r.end) into *out; reserved bytes must be 0.
Result<void, PlanFormatError> read_head(Reader& r, PlanHeader* out) {
  const std::size_t base = r.pos;
  PlanHeader& h = *out;
  // every field is read below but the model (absent in version 2): no default-initialised
  // header first (~300 bytes of stores on the Cortex-M3)
  h.mount.model = PointingModel{};
  h.start = Instant{r.i64()};
  h.elements_epoch = Instant{r.i64()};
  h.norad_id = r.u32();
  const std::uint8_t mount_type = r.u8();
  const std::uint8_t refraction_model = r.u8();
  if (r.u16() != 0) return plan_error(PlanFormatErrorCode::kReservedNotZero, base + 22);
  h.station.lat_deg = r.f64();
  h.station.lon_deg = r.f64();
  h.station.height_m = r.f64();
  h.refraction.pressure_hpa = r.f64();
  h.refraction.temperature_c = r.f64();
  h.dut1_s = r.f64();
  h.time_bias_s = r.f64();
  h.mount.alignment.az_offset_deg = r.f64();
  h.mount.alignment.el_index_deg = r.f64();
  h.mount.alignment.tilt_north_deg = r.f64();
  h.mount.alignment.tilt_east_deg = r.f64();
  if (mount_type > static_cast<std::uint8_t>(MountType::kXyEastWest)) {
    return plan_error(PlanFormatErrorCode::kInvalidField, base + 20, PlanField::kMountType);
  }
  if (refraction_model > static_cast<std::uint8_t>(RefractionModel::kCustom)) {
    return plan_error(PlanFormatErrorCode::kInvalidField, base + 21, PlanField::kRefraction);
  }
  h.mount.type = static_cast<MountType>(mount_type);
  h.refraction.model = static_cast<RefractionModel>(refraction_model);
  for (AxisConfig& a : h.mount.axis) {
    a.full_steps_per_rev = r.u32();
    a.microsteps = r.u32();
    a.gear_ratio = r.f64();
    a.min_deg = r.f64();
    a.max_deg = r.f64();
    a.max_rate_deg_s = r.f64();
    a.max_accel_deg_s2 = r.f64();
    a.backlash_deg = r.f64();
    a.home_deg = r.f64();
    a.direction = static_cast<std::int8_t>(r.u8());
    const std::size_t reserved_at = r.pos;
    if (r.u8() != 0 || r.u16() != 0) {
      return plan_error(PlanFormatErrorCode::kReservedNotZero, reserved_at);
    }
  }
  if (r.pos < r.end) {  // version 3: the model
    const auto model = decode_pointing_model(r.data + r.pos, r.end - r.pos);
    if (!model) {
      const PlanFormatError& e = model.error();
      return plan_error(e.code, r.pos + e.offset, e.field);
    }
    h.mount.model = *model;
    r.pos = r.end;
  }
  if (const auto ok = check_header(h); !ok) {
    const BadField bad = ok.error();
    return plan_error(PlanFormatErrorCode::kInvalidField,
                      base + head_field_offset(bad.field, bad.axis), bad.field, 0, bad.axis);
  }
  return {};
}

// ---- Keyframe and window checks shared by the encoder ----------------------------------------
// Keyframe k (prev: keyframe k - 1 when k > 0).
Result<void, PlanFormatError> validate_keyframe(std::size_t k, const Keyframe& kf,
                                                const Keyframe& prev) {
  using C = PlanFormatErrorCode;
  if (kf.t_us > kPlanMaxAbsTimeUs || kf.t_us < -kPlanMaxAbsTimeUs) {
    return plan_error(C::kValueRange, 0, PlanField::kKeyframeTime, k);
  }
  if (k > 0) {
    if (kf.t_us <= prev.t_us)
      return plan_error(C::kNonMonotonicTime, 0, PlanField::kKeyframeTime, k);
    if (kf.t_us - prev.t_us > kPlanMaxKeyframeStepUs) {
      return plan_error(C::kValueRange, 0, PlanField::kKeyframeTime, k);
    }
  }
  for (std::uint8_t a = 0; a < 2; ++a) {
    if (!plan_rate_units(kf.rate_usteps_s[a])) {
      return plan_error(C::kValueRange, 0, PlanField::kKeyframeRate, k, a);
    }
    if (!plan_pos_units(kf.pos_usteps[a])) {
      return plan_error(C::kValueRange, 0, PlanField::kKeyframePosition, k, a);
    }
  }
  return {};
}

Result<void, PlanFormatError> validate_windows(const EmissionWindow* windows, std::size_t count) {
  using C = PlanFormatErrorCode;
  if (count > 0 && windows == nullptr) {
    return plan_error(C::kWindowOrder, 0, PlanField::kWindowTime, 0);
  }
  for (std::size_t j = 0; j < count; ++j) {
    const EmissionWindow& w = windows[j];
    if (w.start_us < -kPlanMaxAbsTimeUs || w.end_us > kPlanMaxAbsTimeUs) {
      return plan_error(C::kValueRange, 0, PlanField::kWindowTime, j);
    }
    if (w.end_us <= w.start_us || (j > 0 && w.start_us < windows[j - 1].end_us)) {
      return plan_error(C::kWindowOrder, 0, PlanField::kWindowTime, j);
    }
  }
  return {};
}

Result<void, PlanFormatError> validate_items(const PlanView& plan) {
  if (plan.keyframe_count == 0 || plan.keyframes == nullptr) {
    return plan_error(PlanFormatErrorCode::kNoKeyframes, 0);
  }
  for (std::size_t k = 0; k < plan.keyframe_count; ++k) {
    auto ok = validate_keyframe(k, plan.keyframes[k], plan.keyframes[k == 0 ? 0 : k - 1]);
    if (!ok) return ok;
  }
  return validate_windows(plan.windows, plan.window_count);
}

// A keyframe's rate and position in grid units (validate_keyframe has checked both ranges
// before anything is written).
std::int64_t rate_units(float rate) { return plan_round_units(plan_rate_scaled(rate)); }
std::int64_t pos_units(double pos) { return plan_round_units(plan_pos_scaled(pos)); }

// Keyframe k of a plan (prev: keyframe k - 1, unused for k = 0).
void write_keyframe(Sink& s, AxisPredictor (&pred)[2], std::size_t k, const Keyframe& kf,
                    const Keyframe& prev) {
  if (k == 0) {
    s.svarint(kf.t_us);
    for (int a = 0; a < 2; ++a) {
      const std::int64_t r = rate_units(kf.rate_usteps_s[a]);
      s.svarint(r);
      const std::int64_t p = pos_units(kf.pos_usteps[a]);
      s.svarint(p);
      pred[a].push(0, p, r);
    }
    return;
  }
  const std::int64_t h = kf.t_us - prev.t_us;
  const std::uint64_t uh = static_cast<std::uint64_t>(h);
  s.varint(h % 1000 == 0 ? (uh / 1000u) << 1 : (uh << 1) | 1u);
  for (int a = 0; a < 2; ++a) {
    const std::int64_t r = rate_units(kf.rate_usteps_s[a]);
    const std::int64_t p = pos_units(kf.pos_usteps[a]);
    s.svarint(r - pred[a].rate(h));
    s.svarint(p - pred[a].position(h, r));
    pred[a].push(h, p, r);
  }
}

void write_keys(Sink& s, const PlanView& plan) {
  const Keyframe* kf = plan.keyframes;
  s.varint(plan.keyframe_count);
  AxisPredictor pred[2];
  for (std::size_t k = 0; k < plan.keyframe_count; ++k)
    write_keyframe(s, pred, k, kf[k], kf[k == 0 ? 0 : k - 1]);
}

void write_windows(Sink& s, const EmissionWindow* windows, std::size_t count) {
  s.varint(count);
  std::int64_t prev_end = 0;
  for (std::size_t j = 0; j < count; ++j) {
    const EmissionWindow& w = windows[j];
    s.svarint(w.start_us - prev_end);
    s.varint(static_cast<std::uint64_t>(w.end_us - w.start_us));
    prev_end = w.end_us;
  }
}

template <class Payload>
void write_block(Sink& s, std::uint16_t type, Payload&& payload) {
  Sink counter{nullptr, 0};
  payload(counter);
  s.st.block = crc32_init();
  s.u16(type);
  s.u32(static_cast<std::uint32_t>(counter.st.pos));
  payload(s);
  s.put_block_crc(crc32_final(s.st.block));
}

// ---- Frame walk shared by inspect_plan, decode_plan and open_plan ----------------------------
struct BlockRef {
  std::size_t payload;  // offset of the payload
  std::size_t length;
  std::uint32_t index;
};
struct Frame {
  std::uint16_t version;
  std::size_t total;
  BlockRef head;
  BlockRef keys;
  BlockRef windows;
};

std::uint32_t read_u32_le(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}

// n bytes at off into out, or kReadFailed (outside the source, or its read callback failed).
Result<void, PlanFormatErrorCode> src_read(const PlanSource& s, std::size_t off, std::uint8_t* out,
                                           std::size_t n) {
  if (s.read != nullptr && off <= s.size && n <= s.size - off && s.read(s.ctx, off, out, n))
    return {};
  return fail(PlanFormatErrorCode::kReadFailed);
}

// The plan's and the block's CRC states, running.
struct CrcPair {
  std::uint32_t plan;
  std::uint32_t block;
};

// Both CRC states continued over [off, off + n) of the source, in chunks.
Result<CrcPair, PlanFormatErrorCode> src_crc(const PlanSource& s, std::size_t off, std::size_t n,
                                             CrcPair crc) {
  std::uint8_t buf[kPlanReaderCacheBytes];
  while (n > 0) {
    const std::size_t k = n < sizeof buf ? n : sizeof buf;
    if (auto r = src_read(s, off, buf, k); !r) return fail(r.error());
    crc.plan = crc32_update(crc.plan, buf, k);
    crc.block = crc32_update(crc.block, buf, k);
    off += k;
    n -= k;
  }
  return crc;
}

// Preamble, block frames and every CRC; on success the three mandatory blocks located.
Result<Frame, PlanFormatError> walk_frame(const PlanSource& src) {
  using C = PlanFormatErrorCode;
  const std::size_t size = src.read == nullptr ? 0 : src.size;
  if (size < kPlanPreambleBytes) {
    return plan_error<Frame>(C::kTruncated, size, PlanField::kNone, 0, 0,
                             kPlanPreambleBytes - size);
  }
  std::uint8_t pre[kPlanPreambleBytes];
  if (!src_read(src, 0, pre, sizeof pre)) return plan_error<Frame>(C::kReadFailed, 0);
  for (std::size_t i = 0; i < 8; ++i) {
    if (pre[i] != kPlanMagic[i]) return plan_error<Frame>(C::kBadMagic, i);
  }
  const std::uint16_t version = static_cast<std::uint16_t>(pre[8] | (pre[9] << 8));
  if (version != kPlanFormatVersion && version != kPlanFormatVersionModel) {
    return plan_error<Frame>(C::kUnsupportedVersion, 8, PlanField::kNone, 0, 0, version);
  }
  if (pre[10] != 0 || pre[11] != 0)
    return plan_error<Frame>(C::kReservedNotZero, pre[10] != 0 ? 10 : 11);
  const std::size_t total = read_u32_le(pre + 12);
  if (total < kPlanPreambleBytes + kPlanTrailerBytes) {
    return plan_error<Frame>(C::kLengthMismatch, 12, PlanField::kNone, 0, 0, total);
  }
  if (total > size)
    return plan_error<Frame>(C::kTruncated, size, PlanField::kNone, 0, 0, total - size);
  const std::size_t blocks_end = total - kPlanTrailerBytes;
  Frame f{};
  f.version = version;
  f.total = total;
  int next_mandatory = kPlanBlockHead;  // 1, 2, 3, then 4 = all seen
  std::size_t off = kPlanPreambleBytes;
  std::uint32_t index = 0;
  std::uint16_t type = 0;
  // The plan CRC: the preamble and every block without its CRC field.
  std::uint32_t plan_crc = crc32_update(crc32_init(), pre, kPlanPreambleBytes);
  PlanFormatError err{};  // of the block at `index` (type `type`) when !ok
  bool ok = true;
  while (ok && off < blocks_end) {
    type = 0;
    if (blocks_end - off < kPlanBlockFrameBytes) {
      ok = false;
      err = make_error(C::kLengthMismatch, off, PlanField::kNone, 0, 0, total);
      break;
    }
    std::uint8_t fr[6];
    if (!src_read(src, off, fr, sizeof fr)) {
      ok = false;
      err = make_error(C::kReadFailed, off);
      break;
    }
    type = static_cast<std::uint16_t>(fr[0] | (fr[1] << 8));
    const std::size_t len = read_u32_le(fr + 2);
    if (len > blocks_end - off - kPlanBlockFrameBytes) {
      ok = false;
      err = make_error(C::kLengthMismatch, off + 2, PlanField::kNone, 0, 0, total);
      break;
    }
    const auto crc = src_crc(src, off, 6 + len, CrcPair{plan_crc, crc32_init()});
    std::uint8_t stored[4];
    if (!crc || !src_read(src, off + 6 + len, stored, 4)) {
      ok = false;
      err = make_error(C::kReadFailed, off);
      break;
    }
    plan_crc = crc->plan;
    if (crc32_final(crc->block) != read_u32_le(stored)) {
      ok = false;
      err = make_error(C::kBlockCrc, off);
      break;
    }
    const BlockRef ref{off + 6, len, index};
    if (type < kPlanBlockOptionalFirst) {  // optional blocks are skipped
      if (type < kPlanBlockHead || type > kPlanBlockWindows) {
        ok = false;
        err = make_error(C::kUnknownBlock, off);
      } else if (type != next_mandatory) {
        ok = false;
        err = make_error(C::kBlockOrder, off);
      } else if (type == kPlanBlockHead &&
                 (version == kPlanFormatVersion
                      ? len != kPlanHeadPayloadBytes
                      : len < kPlanHeadPayloadBytes + kPointingModelFixedBytes ||
                            len > kPlanHeadPayloadMaxBytes)) {
        ok = false;
        err = make_error(C::kBlockLength, off + 2, PlanField::kNone, 0, 0, len);
      } else {
        (type == kPlanBlockHead ? f.head : type == kPlanBlockKeyframes ? f.keys : f.windows) = ref;
        ++next_mandatory;
      }
    }
    if (ok) {
      off += kPlanBlockFrameBytes + len;
      ++index;
    }
  }
  if (ok && next_mandatory != kPlanBlockWindows + 1) {
    type = static_cast<std::uint16_t>(next_mandatory);  // the missing one
    ok = false;
    err = make_error(C::kBlockOrder, off);
  }
  if (!ok) {
    err.block_index = index;
    err.block_type = type;
    return fail(err);
  }
  std::uint8_t trailer[4];
  if (!src_read(src, blocks_end, trailer, 4)) return plan_error<Frame>(C::kReadFailed, blocks_end);
  if (crc32_final(plan_crc) != read_u32_le(trailer)) {
    return plan_error<Frame>(C::kFileCrc, blocks_end);
  }
  return f;
}

// Reads a count varint at the start of a block; it must fit the payload at min_item_bytes
// per item.
Result<std::size_t, PlanFormatError> read_count(PlanByteReader& r, std::size_t min_item_bytes) {
  const std::size_t at = r.pos;
  const auto got = r.varint();
  if (!got) return plan_error<std::size_t>(got.error(), at);
  const std::uint64_t v = *got;
  if (v > (r.end - r.pos) / min_item_bytes) {
    return plan_error<std::size_t>(PlanFormatErrorCode::kBlockLength, at, PlanField::kCount, 0, 0,
                                   v);
  }
  return static_cast<std::size_t>(v);
}

// Keyframe k (k = 0 first) at r.pos; the one keyframe step of every decoder.
Result<Keyframe, PlanFormatError> decode_keyframe(PlanByteReader& r, std::size_t k,
                                                  AxisPredictor (&pred)[2], std::int64_t* t_prev) {
  using C = PlanFormatErrorCode;
  Keyframe kf{};
  std::size_t at = r.pos;
  std::int64_t h = 0;
  const auto first = r.varint();
  if (!first) return plan_error<Keyframe>(first.error(), at);
  const std::uint64_t u = *first;
  if (k == 0) {
    kf.t_us = unzigzag(u);
  } else {
    const bool in_us = (u & 1u) != 0;
    const std::uint64_t units = u >> 1;
    if (units == 0)
      return plan_error<Keyframe>(C::kNonMonotonicTime, at, PlanField::kKeyframeTime, k);
    if (units > static_cast<std::uint64_t>(in_us ? kPlanMaxKeyframeStepUs
                                                 : kPlanMaxKeyframeStepUs / 1000)) {
      return plan_error<Keyframe>(C::kValueRange, at, PlanField::kKeyframeTime, k);
    }
    // A whole number of milliseconds has one encoding, the even (millisecond) code.
    if (in_us && units % 1000u == 0)
      return plan_error<Keyframe>(C::kNonCanonical, at, PlanField::kKeyframeTime, k);
    h = static_cast<std::int64_t>(in_us ? units : units * 1000u);
    kf.t_us = *t_prev + h;
  }
  if (kf.t_us > kPlanMaxAbsTimeUs || kf.t_us < -kPlanMaxAbsTimeUs) {
    return plan_error<Keyframe>(C::kValueRange, at, PlanField::kKeyframeTime, k);
  }
  for (std::uint8_t a = 0; a < 2; ++a) {
    std::int64_t v[2];  // rate, position residuals
    for (int q = 0; q < 2; ++q) {
      at = r.pos;
      const auto got = r.varint();
      if (!got) return plan_error<Keyframe>(got.error(), at);
      v[q] = unzigzag(*got);
      // The residual's range first: only then is the sum with the prediction (|rate| <= 2^30)
      // inside int64 (a decoded residual can be any int64).
      if (v[q] > kMaxResidual || v[q] < -kMaxResidual) {
        return plan_error<Keyframe>(
            C::kValueRange, at, q == 0 ? PlanField::kKeyframeRate : PlanField::kKeyframePosition, k,
            a);
      }
      const std::int64_t value = q == 0 ? (k == 0 ? v[0] : pred[a].rate(h) + v[0]) : 0;
      if (q == 0 && (value > kPlanMaxRateUnits || value < -kPlanMaxRateUnits)) {
        return plan_error<Keyframe>(C::kValueRange, at, PlanField::kKeyframeRate, k, a);
      }
      // A rate the float Keyframe::rate_usteps_s cannot hold would decode to the rate of
      // another R, which is the one the encoder writes for it.
      if (q == 0 && !rate_fits_float(value)) {
        return plan_error<Keyframe>(C::kNonCanonical, at, PlanField::kKeyframeRate, k, a);
      }
      if (q == 0) v[0] = value;
    }
    const std::int64_t pos = k == 0 ? v[1] : pred[a].position(h, v[0]) + v[1];
    if (pos > kPlanMaxPosUnits || pos < -kPlanMaxPosUnits) {
      return plan_error<Keyframe>(C::kValueRange, at, PlanField::kKeyframePosition, k, a);
    }
    kf.pos_usteps[a] = plan_pos_from_units(pos);
    kf.rate_usteps_s[a] = plan_rate_from_units(v[0]);
    pred[a].push(h, pos, v[0]);
  }
  *t_prev = kf.t_us;
  return kf;
}

// What decode_keys finds besides the keyframes it stores.
struct KeysBlock {
  std::size_t count = 0;
  std::size_t first_at = 0;  // the source offset of keyframe 0
  Keyframe first{};
  Keyframe last{};
};

// The whole KEYS block: every keyframe checked; out[0 .. cap) receives them when out is not
// null (else, with `ends`, only the first and last are kept, for open_plan).
Result<KeysBlock, PlanFormatError> decode_keys(const PlanSource& src, const BlockRef& b,
                                               Keyframe* out, std::size_t cap, bool ends) {
  using C = PlanFormatErrorCode;
  PlanByteReader r{src, b.payload, b.payload + b.length};
  const auto n = read_count(r, 5);  // every keyframe takes >= 5 bytes
  if (!n) return fail(n.error());
  if (*n == 0) return plan_error<KeysBlock>(C::kNoKeyframes, b.payload);
  if (!ends && (*n > cap || out == nullptr)) {
    return plan_error<KeysBlock>(C::kCapacity, b.payload, PlanField::kKeyframeTime, 0, 0, *n);
  }
  KeysBlock keys;
  keys.first_at = r.pos;
  AxisPredictor pred[2];
  std::int64_t t_prev = 0;
  for (std::size_t k = 0; k < *n; ++k) {
    const auto kf = decode_keyframe(r, k, pred, &t_prev);
    if (!kf) return fail(kf.error());
    if (out != nullptr) out[k] = *kf;
    if (k == 0) keys.first = *kf;
    keys.last = *kf;
  }
  if (r.pos != r.end)
    return plan_error<KeysBlock>(C::kBlockLength, r.pos, PlanField::kNone, 0, 0, r.end - r.pos);
  keys.count = *n;
  return keys;
}

// The WINDOWS block into out[0 .. cap); returns the window count.
Result<std::size_t, PlanFormatError> decode_windows(const PlanSource& src, const BlockRef& b,
                                                    EmissionWindow* out, std::size_t cap) {
  using C = PlanFormatErrorCode;
  PlanByteReader r{src, b.payload, b.payload + b.length};
  const auto count = read_count(r, 2);  // every window takes >= 2 bytes
  if (!count) return count;
  const std::size_t n = *count;
  if (n > cap || (n > 0 && out == nullptr)) {
    return plan_error<std::size_t>(C::kCapacity, b.payload, PlanField::kWindowTime, 0, 0, n);
  }
  std::int64_t prev_end = 0;
  constexpr std::uint64_t kLim = static_cast<std::uint64_t>(kPlanMaxAbsTimeUs) * 2u;
  for (std::size_t j = 0; j < n; ++j) {
    const std::size_t at = r.pos;
    const auto gap_r = r.varint();
    if (!gap_r) return plan_error<std::size_t>(gap_r.error(), at);
    const auto len_r = r.varint();
    if (!len_r) return plan_error<std::size_t>(len_r.error(), at);
    const std::uint64_t gap_u = *gap_r;
    const std::uint64_t len_u = *len_r;
    const std::int64_t gap = unzigzag(gap_u);
    if (gap > static_cast<std::int64_t>(kLim) || gap < -static_cast<std::int64_t>(kLim) ||
        len_u > kLim) {
      return plan_error<std::size_t>(C::kValueRange, at, PlanField::kWindowTime, j);
    }
    const EmissionWindow w{prev_end + gap, prev_end + gap + static_cast<std::int64_t>(len_u)};
    if (w.start_us < -kPlanMaxAbsTimeUs || w.end_us > kPlanMaxAbsTimeUs) {
      return plan_error<std::size_t>(C::kValueRange, at, PlanField::kWindowTime, j);
    }
    if (len_u == 0 || (j > 0 && gap < 0))
      return plan_error<std::size_t>(C::kWindowOrder, at, PlanField::kWindowTime, j);
    out[j] = w;
    prev_end = w.end_us;
  }
  if (r.pos != r.end)
    return plan_error<std::size_t>(C::kBlockLength, r.pos, PlanField::kNone, 0, 0, r.end - r.pos);
  return n;
}

// An error inside block b (of `type`): the block named in it.
PlanFormatError in_block(PlanFormatError e, const BlockRef& b, std::uint16_t type) {
  e.block_index = b.index;
  e.block_type = type;
  return e;
}

bool memory_read(const void* ctx, std::size_t offset, std::uint8_t* out, std::size_t n) {
  const auto* d = static_cast<const std::uint8_t*>(ctx);
  for (std::size_t i = 0; i < n; ++i) out[i] = d[offset + i];
  return true;
}

// HEAD: the payload (248 bytes, version 3 with its model: walk_frame bounded the length) read
// into a buffer, decoded by read_head into *out. The model's length must be its mask's.
Result<void, PlanFormatError> decode_head(const PlanSource& src, const BlockRef& b,
                                          PlanHeader* out) {
  std::uint8_t buf[kPlanHeadPayloadMaxBytes];
  if (!src_read(src, b.payload, buf, b.length)) {
    return fail(
        in_block(make_error(PlanFormatErrorCode::kReadFailed, b.payload), b, kPlanBlockHead));
  }
  if (b.length > kPlanHeadPayloadBytes) {
    const auto mask = static_cast<unsigned>(buf[kPlanHeadPayloadBytes] |
                                            (buf[kPlanHeadPayloadBytes + 1] << 8));
    if (b.length != kPlanHeadPayloadBytes + kPointingModelFixedBytes +
                        4 * static_cast<std::size_t>(std::popcount(mask))) {
      return fail(in_block(make_error(PlanFormatErrorCode::kBlockLength, b.payload - 4,
                                      PlanField::kModel, 0, 0, b.length),
                           b, kPlanBlockHead));
    }
  }
  Reader r{buf, 0, b.length};
  const auto h = read_head(r, out);
  if (h) return h;
  PlanFormatError e = h.error();
  e.offset += b.payload;
  return fail(in_block(e, b, kPlanBlockHead));
}

}  // namespace

// ---- Names ---------------------------------------------------------------------------------

const char* to_string(PlanFormatErrorCode c) {
  switch (c) {
    case PlanFormatErrorCode::kBufferTooSmall: return "output buffer too small";
    case PlanFormatErrorCode::kTruncated: return "truncated";
    case PlanFormatErrorCode::kBadMagic: return "not a lazo plan (bad magic)";
    case PlanFormatErrorCode::kUnsupportedVersion: return "unsupported format version";
    case PlanFormatErrorCode::kReservedNotZero: return "reserved field not zero";
    case PlanFormatErrorCode::kLengthMismatch: return "length fields inconsistent";
    case PlanFormatErrorCode::kBlockCrc: return "CRC mismatch in block";  // + " K (type T, NAME)"
    case PlanFormatErrorCode::kFileCrc: return "CRC mismatch of the whole plan";
    case PlanFormatErrorCode::kUnknownBlock: return "unknown mandatory block type";
    case PlanFormatErrorCode::kBlockOrder: return "blocks missing, repeated or out of order";
    case PlanFormatErrorCode::kBlockLength: return "block length wrong for its content";
    case PlanFormatErrorCode::kBadVarint: return "malformed varint";
    case PlanFormatErrorCode::kNonMonotonicTime: return "keyframe times not strictly increasing";
    case PlanFormatErrorCode::kValueRange: return "value outside the format's range";
    case PlanFormatErrorCode::kInvalidField: return "invalid header field";
    case PlanFormatErrorCode::kCapacity: return "caller arrays too small";
    case PlanFormatErrorCode::kNoKeyframes: return "plan has no keyframe";
    case PlanFormatErrorCode::kWindowOrder:
      return "emission windows empty, unsorted or overlapping";
    case PlanFormatErrorCode::kReadFailed: return "plan bytes could not be read";
    case PlanFormatErrorCode::kNonCanonical: return "non-canonical encoding";
  }
  return "unknown plan format error";
}

const char* to_string(PlanField f) {
  switch (f) {
    case PlanField::kNone: return "-";
    case PlanField::kStart: return "start";
    case PlanField::kElementsEpoch: return "elements epoch";
    case PlanField::kMountType: return "mount type";
    case PlanField::kAlignment: return "alignment";
    case PlanField::kRefraction: return "refraction";
    case PlanField::kStation: return "station";
    case PlanField::kDut1: return "dUT1";
    case PlanField::kTimeBias: return "time bias";
    case PlanField::kFullStepsPerRev: return "full steps per revolution";
    case PlanField::kMicrosteps: return "microsteps";
    case PlanField::kGearRatio: return "gear ratio";
    case PlanField::kDirection: return "direction";
    case PlanField::kSoftLimits: return "soft limits";
    case PlanField::kMaxRate: return "max rate";
    case PlanField::kMaxAccel: return "max acceleration";
    case PlanField::kBacklash: return "backlash";
    case PlanField::kHome: return "home";
    case PlanField::kKeyframeTime: return "keyframe time";
    case PlanField::kKeyframePosition: return "keyframe position";
    case PlanField::kKeyframeRate: return "keyframe rate";
    case PlanField::kWindowTime: return "window time";
    case PlanField::kCount: return "count";
    case PlanField::kModel: return "pointing model";
  }
  return "?";
}

namespace {
const char* block_name(std::uint16_t type) {
  switch (type) {
    case kPlanBlockHead: return "HEAD";
    case kPlanBlockKeyframes: return "KEYS";
    case kPlanBlockWindows: return "WIND";
    default: return type >= kPlanBlockOptionalFirst ? "optional" : "unknown";
  }
}
}  // namespace

std::size_t describe(const PlanFormatError& e, char* out, std::size_t cap) {
  TextWriter w(out, cap);
  w.put(to_string(e.code));
  switch (e.code) {
    case PlanFormatErrorCode::kBlockCrc:
    case PlanFormatErrorCode::kUnknownBlock:
    case PlanFormatErrorCode::kBlockOrder:
    case PlanFormatErrorCode::kBlockLength:
      w.put(e.code == PlanFormatErrorCode::kBlockCrc ? " " : ": block ").put_uint(e.block_index);
      w.put(" (type ").put_uint(e.block_type).put(", ").put(block_name(e.block_type)).put(')');
      break;
    case PlanFormatErrorCode::kUnsupportedVersion:
      w.put(' ')
          .put_uint(e.value)
          .put(" (this reader knows ")
          .put_uint(kPlanFormatVersion)
          .put(" and ")
          .put_uint(kPlanFormatVersionModel)
          .put(')');
      break;
    case PlanFormatErrorCode::kBufferTooSmall:
    case PlanFormatErrorCode::kCapacity: w.put(": ").put_uint(e.value).put(" needed"); break;
    case PlanFormatErrorCode::kNonMonotonicTime:
    case PlanFormatErrorCode::kValueRange:
    case PlanFormatErrorCode::kWindowOrder:
    case PlanFormatErrorCode::kNonCanonical:
      w.put(": ").put(to_string(e.field));
      if (e.field == PlanField::kWindowTime) {
        w.put(" of window ").put_uint(e.item);
      } else if (e.field >= PlanField::kKeyframeTime && e.field <= PlanField::kKeyframeRate) {
        w.put(" of keyframe ").put_uint(e.item);
        if (e.field != PlanField::kKeyframeTime) w.put(", axis ").put_uint(e.axis);
      }
      break;
    case PlanFormatErrorCode::kInvalidField:
      w.put(": ").put(to_string(e.field));
      if (e.field >= PlanField::kFullStepsPerRev && e.field <= PlanField::kHome) {
        w.put(" of axis ").put_uint(e.axis);
      }
      break;
    case PlanFormatErrorCode::kTruncated:
      w.put(" at offset ")
          .put_uint(e.offset)
          .put(" (")
          .put_uint(e.value)
          .put(" more bytes needed)");
      return w.size();
    default: break;
  }
  if (e.code != PlanFormatErrorCode::kBufferTooSmall &&
      e.code != PlanFormatErrorCode::kNoKeyframes) {
    w.put(" at offset ").put_uint(e.offset);
  }
  return w.size();
}

// ---- Header validation ----------------------------------------------------------------------

namespace {
// The mount's type and alignment (checked first, as before the mount had a check of its own).
Result<void, BadField> check_mount_head(const MountConfig& m) {
  if (static_cast<std::uint8_t>(m.type) > static_cast<std::uint8_t>(MountType::kXyEastWest)) {
    return fail(BadField{PlanField::kMountType});
  }
  const Alignment& al = m.alignment;
  if (!finite(al.az_offset_deg) || !finite(al.el_index_deg) || !finite(al.tilt_north_deg) ||
      !finite(al.tilt_east_deg)) {
    return fail(BadField{PlanField::kAlignment});
  }
  return {};
}

// The first field of one axis that breaks the header's rules, or kNone.
PlanField bad_axis_field(const AxisConfig& a) {
  if (a.full_steps_per_rev == 0) return PlanField::kFullStepsPerRev;
  if (a.microsteps == 0) return PlanField::kMicrosteps;
  if (!positive(a.gear_ratio)) return PlanField::kGearRatio;
  if (a.direction != 1 && a.direction != -1) return PlanField::kDirection;
  if (!finite(a.min_deg) || !finite(a.max_deg) || !(a.min_deg < a.max_deg))
    return PlanField::kSoftLimits;
  if (!positive(a.max_rate_deg_s)) return PlanField::kMaxRate;
  if (!positive(a.max_accel_deg_s2)) return PlanField::kMaxAccel;
  if (!within(a.backlash_deg, 0.0, DBL_MAX)) return PlanField::kBacklash;
  if (!finite(a.home_deg)) return PlanField::kHome;
  return PlanField::kNone;
}

// The mount's axes and model.
Result<void, BadField> check_mount_axes(const MountConfig& m) {
  for (std::uint8_t i = 0; i < 2; ++i) {
    const PlanField f = bad_axis_field(m.axis[i]);
    if (f != PlanField::kNone) return fail(BadField{f, i});
  }
  const PointingModel& pm = m.model;
  bool model_ok = pm.present >> kPointingTermCount == 0 && (pm.flags & ~kModelFlagsKnown) == 0;
  for (int i = 0; i < kPointingTermCount && model_ok; ++i) {
    model_ok = (pm.present >> i & 1U) == 0 ||
               pointing_term_in_range(static_cast<PointingTerm>(i),
                                      static_cast<double>(pm.value[i]));
  }
  if (!model_ok) return fail(BadField{PlanField::kModel});
  return {};
}

// The mount's rules alone (validate_plan_mount), in the header's order.
Result<void, BadField> check_mount_fields(const MountConfig& m) {
  if (const auto head = check_mount_head(m); !head) return head;
  return check_mount_axes(m);
}

Result<void, BadField> check_header(const PlanHeader& h) {
  if (const auto head = check_mount_head(h.mount); !head) return head;
  const RefractionSettings& rf = h.refraction;
  if (static_cast<std::uint8_t>(rf.model) > static_cast<std::uint8_t>(RefractionModel::kCustom) ||
      !refraction_pressure_ok(rf) || !refraction_temperature_ok(rf)) {
    return fail(BadField{PlanField::kRefraction});
  }
  const Geodetic& g = h.station;
  if (!within(g.lat_deg, -90.0, 90.0) || !within(g.lon_deg, -360.0, 360.0) ||
      !within(g.height_m, kMinStationHeightM, kMaxStationHeightM)) {
    return fail(BadField{PlanField::kStation});
  }
  if (!within(h.dut1_s, -1.0, 1.0)) return fail(BadField{PlanField::kDut1});
  if (!within(h.time_bias_s, -86400.0, 86400.0)) return fail(BadField{PlanField::kTimeBias});
  return check_mount_axes(h.mount);
}
}  // namespace

bool pointing_term_in_range(PointingTerm t, double value) {
  const bool scale = t == PointingTerm::kScale0 || t == PointingTerm::kScale1;
  return std::fabs(value) <= (scale ? kMaxModelScale : kMaxModelAngleDeg);
}

std::uint16_t plan_format_version(const PlanHeader& h) {
  return pointing_model_on_wire(h.mount.model) ? kPlanFormatVersionModel : kPlanFormatVersion;
}

bool pointing_model_on_wire(const PointingModel& m) { return !m.empty() || m.flags != 0; }

std::size_t pointing_model_bytes(const PointingModel& m) {
  if (!pointing_model_on_wire(m)) return 0;
  return kPointingModelFixedBytes + 4 * static_cast<std::size_t>(std::popcount(m.present));
}

void encode_pointing_model(const PointingModel& m, std::uint8_t* out) {
  if (!pointing_model_on_wire(m)) return;
  std::size_t k = 0;
  const auto put = [out, &k](std::uint32_t v, int bytes) {
    for (int i = 0; i < bytes; ++i) out[k++] = static_cast<std::uint8_t>(v >> (8 * i));
  };
  put(m.present, 2);
  put(m.flags, 2);
  for (int i = 0; i < kPointingTermCount; ++i) {
    if ((m.present >> i & 1U) != 0) put(std::bit_cast<std::uint32_t>(m.value[i]), 4);
  }
}

Result<PointingModel, PlanFormatError> decode_pointing_model(const std::uint8_t* in,
                                                             std::size_t n) {
  constexpr std::size_t kGood = ~std::size_t{0};
  const auto u32 = [in](std::size_t at) {
    std::uint32_t v = 0;
    for (std::size_t i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(in[at + i]) << (8 * i);
    return v;
  };
  PointingModel m{};
  // The offending byte, or kGood; one error exit below (at -Os GCC copies the error into its
  // Result at every exit: one keeps the decoder small on the Cortex-M3). Only the flags give
  // offset 2: the mask and the size fail at 0, the values from 4 on.
  const std::size_t bad = [&]() -> std::size_t {
    if (n < kPointingModelFixedBytes) return 0;
    m.present = static_cast<std::uint16_t>(in[0] | (in[1] << 8));
    m.flags = static_cast<std::uint16_t>(in[2] | (in[3] << 8));
    if ((m.flags & ~kModelFlagsKnown) != 0) return 2;
    if (!pointing_model_on_wire(m) || m.present >> kPointingTermCount != 0 ||
        pointing_model_bytes(m) != n)
      return 0;
    std::size_t at = kPointingModelFixedBytes;
    for (int i = 0; i < kPointingTermCount; ++i) {
      if ((m.present >> i & 1U) == 0) continue;
      m.value[i] = std::bit_cast<float>(u32(at));
      if (!pointing_term_in_range(static_cast<PointingTerm>(i), static_cast<double>(m.value[i])))
        return at;
      at += 4;
    }
    return kGood;
  }();
  if (bad == kGood) return m;
  const bool flags = bad == 2;
  return fail(
      make_error(flags ? PlanFormatErrorCode::kReservedNotZero : PlanFormatErrorCode::kInvalidField,
                 bad, flags ? PlanField::kNone : PlanField::kModel));
}

namespace {
Result<void, PlanFormatError> invalid_field(const Result<void, BadField>& check) {
  if (check) return {};
  PlanFormatError e{PlanFormatErrorCode::kInvalidField};
  e.field = check.error().field;
  e.axis = check.error().axis;
  return fail(e);
}
}  // namespace

Result<void, PlanFormatError> validate_plan_header(const PlanHeader& h) {
  return invalid_field(check_header(h));
}

Result<void, PlanFormatError> validate_plan_mount(const MountConfig& m) {
  return invalid_field(check_mount_fields(m));
}

// ---- Encoder --------------------------------------------------------------------------------

Result<std::size_t, PlanFormatError> encode_plan(const PlanView& plan, std::uint8_t* out,
                                                 std::size_t cap) {
  if (auto ok = invalid_field(check_header(plan.header)); !ok) return fail(ok.error());
  if (auto items = validate_items(plan); !items) return fail(items.error());

  // Size first (so that the preamble can carry it), then the real pass.
  Sink s{out, out == nullptr ? 0 : cap};
  auto body = [&plan](Sink& k) {
    write_block(k, kPlanBlockHead, [&plan](Sink& p) { write_head(p, plan.header); });
    write_block(k, kPlanBlockKeyframes, [&plan](Sink& p) { write_keys(p, plan); });
    write_block(k, kPlanBlockWindows,
                [&plan](Sink& p) { write_windows(p, plan.windows, plan.window_count); });
  };
  Sink counter{nullptr, 0};
  counter.st.pos = kPlanPreambleBytes;
  body(counter);
  const std::size_t total = counter.st.pos + kPlanTrailerBytes;
  if (total > 0xFFFFFFFFu) {
    return plan_error<std::size_t>(PlanFormatErrorCode::kValueRange, 0, PlanField::kCount, 0, 0,
                                   total);
  }
  if (total > s.st.cap) {
    return plan_error<std::size_t>(PlanFormatErrorCode::kBufferTooSmall, 0, PlanField::kNone, 0, 0,
                                   total);
  }
  for (std::uint8_t b : kPlanMagic) s.put(b);
  s.u16(plan_format_version(plan.header));
  s.u16(0);
  s.u32(static_cast<std::uint32_t>(total));
  body(s);
  const std::uint32_t file_crc = crc32_final(s.st.file);
  s.u32(file_crc);
  return s.st.pos;
}

Result<std::size_t, PlanFormatError> encoded_plan_size(const PlanView& plan) {
  auto r = encode_plan(plan, nullptr, 0);
  if (r) return *r;
  if (r.error().code == PlanFormatErrorCode::kBufferTooSmall) {
    return static_cast<std::size_t>(r.error().value);
  }
  return fail(r.error());
}

// ---- Incremental encoder ----------------------------------------------------------------------

Result<void, PlanFormatError> PlanEncoder::begin(const PlanHeader& header,
                                                 std::size_t keyframe_count, const PlanSink& sink) {
  *this = PlanEncoder{};
  if (auto ok = invalid_field(check_header(header)); !ok) return ok;
  if (keyframe_count == 0) {
    return plan_error(PlanFormatErrorCode::kNoKeyframes, 0);
  }
  if (sink.write == nullptr) {
    return plan_error(PlanFormatErrorCode::kBufferTooSmall, 0);
  }
  sink_ = sink;
  st_.out = stage_;
  st_.cap = sizeof stage_;
  st_.sink = &sink_;
  n_ = keyframe_count;
  Sink s{st_};
  for (std::uint8_t b : kPlanMagic) s.put(b);
  s.u16(plan_format_version(header));
  s.u16(0);
  s.u32(0);  // total length: patches[0]
  write_block(s, kPlanBlockHead, [&header](Sink& p) { write_head(p, header); });
  st_.block = crc32_init();
  s.u16(kPlanBlockKeyframes);
  keys_len_at_ = st_.pos;
  keys_len_crc_n_ = st_.file_n;
  s.u32(0);  // KEYS length: patches[1]
  keys_payload_at_ = st_.pos;
  s.varint(n_);
  open_ = true;
  if (st_.failed) {
    return plan_error(PlanFormatErrorCode::kBufferTooSmall, st_.pos);
  }
  return {};
}

Result<void, PlanFormatError> PlanEncoder::add(const Keyframe& k) {
  if (!open_ || k_ >= n_) {
    return plan_error(PlanFormatErrorCode::kCapacity, st_.pos, PlanField::kKeyframeTime, k_, 0, n_);
  }
  if (auto ok = validate_keyframe(k_, k, prev_); !ok) return ok;
  Sink s{st_};
  write_keyframe(s, pred_, k_, k, prev_);
  prev_ = k;
  ++k_;
  if (st_.failed) {
    return plan_error(PlanFormatErrorCode::kBufferTooSmall, st_.pos);
  }
  return {};
}

Result<std::size_t, PlanFormatError> PlanEncoder::finish(const EmissionWindow* windows,
                                                         std::size_t window_count,
                                                         PlanPatch (&patches)[2]) {
  if (!open_ || k_ != n_) {
    return plan_error<std::size_t>(PlanFormatErrorCode::kCapacity, st_.pos,
                                   PlanField::kKeyframeTime, k_, 0, n_);
  }
  if (auto ok = validate_windows(windows, window_count); !ok) return fail(ok.error());
  Sink s{st_};
  const std::size_t keys_len = st_.pos - keys_payload_at_;
  if (keys_len > 0xFFFFFFF0u) {
    return plan_error<std::size_t>(PlanFormatErrorCode::kValueRange, 0, PlanField::kCount, 0, 0,
                                   keys_len);
  }
  const auto klen = static_cast<std::uint32_t>(keys_len);
  st_.block ^= crc_patch_delta(klen, keys_len);  // the KEYS length, fed as zeros
  s.put_block_crc(crc32_final(st_.block));
  write_block(s, kPlanBlockWindows,
              [windows, window_count](Sink& p) { write_windows(p, windows, window_count); });
  const std::size_t total = st_.pos + kPlanTrailerBytes;
  if (total > 0xFFFFFFFFu) {
    return plan_error<std::size_t>(PlanFormatErrorCode::kValueRange, 0, PlanField::kCount, 0, 0,
                                   total);
  }
  const auto tlen = static_cast<std::uint32_t>(total);
  st_.file ^= crc_patch_delta(tlen, st_.file_n - 16) ^
              crc_patch_delta(klen, st_.file_n - keys_len_crc_n_ - 4);
  s.u32(crc32_final(st_.file));
  s.drain();
  open_ = false;
  if (st_.failed) {
    return plan_error<std::size_t>(PlanFormatErrorCode::kBufferTooSmall, st_.pos);
  }
  patches[0].offset = 12;
  patches[1].offset = keys_len_at_;
  for (int i = 0; i < 4; ++i) {
    patches[0].bytes[i] = static_cast<std::uint8_t>(tlen >> (8 * i));
    patches[1].bytes[i] = static_cast<std::uint8_t>(klen >> (8 * i));
  }
  return total;
}

// ---- Decoder --------------------------------------------------------------------------------

Result<PlanInfo, PlanFormatError> inspect_plan(const std::uint8_t* data, std::size_t size) {
  const PlanSource src = plan_source_memory(data, size);
  const auto frame = walk_frame(src);
  if (!frame) return fail(frame.error());
  const Frame& f = *frame;
  PlanByteReader rk{src, f.keys.payload, f.keys.payload + f.keys.length};
  const auto keyframes = read_count(rk, 5);
  if (!keyframes) return fail(in_block(keyframes.error(), f.keys, kPlanBlockKeyframes));
  PlanByteReader rw{src, f.windows.payload, f.windows.payload + f.windows.length};
  const auto windows = read_count(rw, 2);
  if (!windows) return fail(in_block(windows.error(), f.windows, kPlanBlockWindows));
  return PlanInfo{f.version, f.total, *keyframes, *windows};
}

Result<void, PlanFormatError> decode_plan(const std::uint8_t* data, std::size_t size,
                                          Keyframe* keyframes, std::size_t keyframe_cap,
                                          EmissionWindow* windows, std::size_t window_cap,
                                          PlanView* out) {
  const PlanSource src = plan_source_memory(data, size);
  const auto frame = walk_frame(src);
  if (!frame) return fail(frame.error());
  const Frame& f = *frame;
  if (auto header = decode_head(src, f.head, &out->header); !header) return header;
  const auto keys = decode_keys(src, f.keys, keyframes, keyframe_cap, false);
  if (!keys) return fail(in_block(keys.error(), f.keys, kPlanBlockKeyframes));
  const auto window_count = decode_windows(src, f.windows, windows, window_cap);
  if (!window_count) return fail(in_block(window_count.error(), f.windows, kPlanBlockWindows));
  out->keyframe_count = keys->count;
  out->window_count = *window_count;
  out->keyframes = keyframes;
  out->windows = out->window_count > 0 ? windows : nullptr;
  return {};
}

Result<PlanView, PlanFormatError> decode_plan(const std::uint8_t* data, std::size_t size,
                                              Keyframe* keyframes, std::size_t keyframe_cap,
                                              EmissionWindow* windows, std::size_t window_cap) {
  PlanView view{};
  if (auto r = decode_plan(data, size, keyframes, keyframe_cap, windows, window_cap, &view); !r)
    return fail(r.error());
  return view;
}

// ---- Streaming decoder ----------------------------------------------------------------------

PlanSource plan_source_memory(const std::uint8_t* data, std::size_t size) {
  PlanSource s;
  s.read = data == nullptr ? nullptr : &memory_read;
  s.ctx = data;
  s.size = data == nullptr ? 0 : size;
  return s;
}

Result<std::uint8_t, PlanFormatErrorCode> PlanByteReader::byte() {
  if (pos >= end) return fail(PlanFormatErrorCode::kBadVarint);
  if (pos < cache_off_ || pos >= cache_off_ + cache_n_) {
    const std::size_t n = end - pos < kPlanReaderCacheBytes ? end - pos : kPlanReaderCacheBytes;
    if (!src_read(src_, pos, cache_, n)) {
      io_failed = true;
      cache_n_ = 0;
      return fail(PlanFormatErrorCode::kReadFailed);
    }
    cache_off_ = pos;
    cache_n_ = n;
  }
  return cache_[pos++ - cache_off_];
}

Result<std::uint64_t, PlanFormatErrorCode> PlanByteReader::varint() {
  constexpr auto kBad = PlanFormatErrorCode::kBadVarint;
  std::uint64_t v = 0;
  for (int i = 0; i < 10; ++i) {
    const auto got = byte();
    if (!got) return fail(got.error());
    const std::uint8_t b = *got;
    if (i == 9 && b > 0x01u) return fail(kBad);
    v |= static_cast<std::uint64_t>(b & 0x7Fu) << (7 * i);
    if ((b & 0x80u) == 0) {
      if (b == 0 && i > 0) return fail(kBad);  // non-minimal
      return v;
    }
  }
  return fail(kBad);
}

std::int64_t PlanAxisPredictor::rate(std::int64_t h) const {
  if (h_prev == 0) return r;
  return clamp_i64(r + round_div((r - r_prev) * h, h_prev), -kPlanMaxRateUnits, kPlanMaxRateUnits);
}
std::int64_t PlanAxisPredictor::position(std::int64_t h, std::int64_t r_now) const {
  return p + round_div((r + r_now) * h, kPosDivisor);
}
void PlanAxisPredictor::push(std::int64_t h, std::int64_t p_now, std::int64_t r_now) {
  r_prev = r;
  r = r_now;
  p = p_now;
  h_prev = h;
}

struct KeyframeReaderAccess {
  static void init(KeyframeReader* k, const PlanSource& src, std::size_t first_at, std::size_t end,
                   std::size_t n) {
    k->r_ = PlanByteReader{src, first_at, end};
    k->first_ = first_at;
    k->n_ = n;
    k->rewind();
  }
};

void KeyframeReader::rewind() {
  r_.seek(first_);
  r_.io_failed = false;
  k_ = 0;
  pred_[0] = pred_[1] = PlanAxisPredictor{};
  t_prev_ = 0;
  failed_ = false;
}

const char* to_string(NoKeyframe c) {
  switch (c) {
    case NoKeyframe::kEnd: return "end of the keyframes";
    case NoKeyframe::kError: return "keyframe decoding failed";
  }
  return "unknown keyframe reader state";
}

Result<Keyframe, NoKeyframe> KeyframeReader::next() {
  if (!failed_ && k_ < n_) {
    const auto kf = decode_keyframe(r_, k_, pred_, &t_prev_);
    if (kf) {
      ++k_;
      return *kf;
    }
    err_ = kf.error();
    failed_ = true;
  }
  return fail(failed_ ? NoKeyframe::kError : NoKeyframe::kEnd);
}

Result<void, PlanFormatError> open_plan(const PlanSource& src, EmissionWindow* windows,
                                        std::size_t window_cap, PlanStream* out) {
  const auto frame = walk_frame(src);
  if (!frame) return fail(frame.error());
  const Frame& f = *frame;
  PlanStream& ps = *out;
  if (auto header = decode_head(src, f.head, &ps.header); !header) return header;
  const auto keys = decode_keys(src, f.keys, nullptr, 0, true);
  if (!keys) return fail(in_block(keys.error(), f.keys, kPlanBlockKeyframes));
  const auto window_count = decode_windows(src, f.windows, windows, window_cap);
  if (!window_count) return fail(in_block(window_count.error(), f.windows, kPlanBlockWindows));
  ps.keyframe_count = keys->count;
  ps.first = keys->first;
  ps.last = keys->last;
  ps.window_count = *window_count;
  ps.total_bytes = f.total;
  KeyframeReaderAccess::init(&ps.keys, src, keys->first_at, f.keys.payload + f.keys.length,
                             ps.keyframe_count);
  ps.windows = ps.window_count > 0 ? windows : nullptr;
  return {};
}

Result<PlanStream, PlanFormatError> open_plan(const PlanSource& src, EmissionWindow* windows,
                                              std::size_t window_cap) {
  PlanStream ps{};
  if (auto r = open_plan(src, windows, window_cap, &ps); !r) return fail(r.error());
  return ps;
}

// ---- Cubic Hermite ----------------------------------------------------------------------------

HermiteSegment hermite_segment(const Keyframe& a, const Keyframe& b, int axis) {
  HermiteSegment s{};
  s.t0_us = a.t_us;
  s.t1_us = b.t_us;
  const std::int64_t h_us = b.t_us - a.t_us;
  s.inv_h_us = 1.0 / static_cast<double>(h_us);
  s.inv_h_s = 1e6 * s.inv_h_us;
  const double h_s = static_cast<double>(h_us) * 1e-6;
  const double dp = b.pos_usteps[axis] - a.pos_usteps[axis];
  const double ha = h_s * static_cast<double>(a.rate_usteps_s[axis]);
  const double hb = h_s * static_cast<double>(b.rate_usteps_s[axis]);
  s.p0 = a.pos_usteps[axis];
  s.c1 = ha;
  s.c2 = 3.0 * dp - 2.0 * ha - hb;
  s.c3 = -2.0 * dp + ha + hb;
  s.r1 = static_cast<double>(a.rate_usteps_s[axis]);
  s.r2 = 2.0 * s.c2 * s.inv_h_s;
  s.r3 = 3.0 * s.c3 * s.inv_h_s;
  return s;
}

HermiteSegment hermite_hold(double pos_usteps) {
  HermiteSegment s{};
  s.t0_us = INT64_MIN;
  s.t1_us = INT64_MAX;
  s.p0 = pos_usteps;
  return s;
}

// ~15 multiply/adds and no division (the Cortex-M3 cost is in docs/formats.md section 3).
AxisSample hermite_eval(const HermiteSegment& seg, std::int64_t t_us) {
  if (seg.inv_h_us == 0.0) return AxisSample{seg.p0, 0.0, 0.0};
  const double s = static_cast<double>(t_us - seg.t0_us) * seg.inv_h_us;
  AxisSample out{};
  out.pos_usteps = seg.p0 + s * (seg.c1 + s * (seg.c2 + s * seg.c3));
  out.rate_usteps_s = seg.r1 + s * (seg.r2 + s * seg.r3);
  out.accel_usteps_s2 = (seg.r2 + 2.0 * s * seg.r3) * seg.inv_h_s;
  return out;
}

namespace {
// Why end_sample has no value: t is inside, where the segments interpolate.
enum class NotAnEnd : std::uint8_t { kInside };

// t outside (t_first, t_last): the held or exact end values.
Result<AxisSample, NotAnEnd> end_sample(const Keyframe* kf, std::size_t n, int axis,
                                        std::int64_t t_us) {
  const Keyframe& first = kf[0];
  const Keyframe& last = kf[n - 1];
  if (t_us < first.t_us) return AxisSample{first.pos_usteps[axis], 0.0, 0.0};
  if (t_us > last.t_us) return AxisSample{last.pos_usteps[axis], 0.0, 0.0};
  if (t_us == last.t_us) {
    double accel = 0.0;
    if (n >= 2) accel = hermite_eval(hermite_segment(kf[n - 2], last, axis), t_us).accel_usteps_s2;
    return AxisSample{last.pos_usteps[axis], static_cast<double>(last.rate_usteps_s[axis]), accel};
  }
  return fail(NotAnEnd::kInside);  // first.t_us <= t < last.t_us: n >= 2
}
}  // namespace

AxisSample interpolate_axis(const Keyframe* kf, std::size_t n, int axis, std::int64_t t_us) {
  if (n == 0 || kf == nullptr) return AxisSample{0.0, 0.0, 0.0};
  if (const auto end = end_sample(kf, n, axis, t_us)) return *end;
  const std::size_t k = find_keyframe_segment(kf, n, t_us);
  return hermite_eval(hermite_segment(kf[k], kf[k + 1], axis), t_us);
}

HermiteCursor::HermiteCursor(const Keyframe* kf, std::size_t n, int axis)
    : kf_(kf), n_(n), axis_(axis) {
  if (n_ >= 2) load(0);
}

void HermiteCursor::load(std::size_t k) {
  k_ = k;
  seg_ = hermite_segment(kf_[k], kf_[k + 1], axis_);
}

HermiteCursor::HermiteCursor(const PlanStream& plan, int axis)
    : n_(plan.keyframe_count),
      axis_(axis),
      stream_(true),
      keys_(plan.keys),
      first_(plan.first),
      last_(plan.last) {
  if (n_ >= 2) static_cast<void>(restart());  // a failure is kept in failed_
}

// Streaming: back to the first segment (keyframes 0 and 1); on failure failed_ is set.
Result<void, NoKeyframe> HermiteCursor::restart() {
  keys_.rewind();
  for (Keyframe* k : {&a_, &b_}) {
    const auto got = keys_.next();
    if (!got) {
      failed_ = true;
      return fail(got.error());
    }
    *k = *got;
  }
  k_ = 0;
  seg_ = hermite_segment(a_, b_, axis_);
  return {};
}

AxisSample HermiteCursor::at(std::int64_t t_us) {
  if (stream_) {
    // The same segment choice and arithmetic as the array path below.
    if (n_ == 0) return AxisSample{0.0, 0.0, 0.0};
    if (t_us < first_.t_us) return AxisSample{first_.pos_usteps[axis_], 0.0, 0.0};
    if (t_us > last_.t_us) return AxisSample{last_.pos_usteps[axis_], 0.0, 0.0};
    if (n_ < 2)
      return AxisSample{last_.pos_usteps[axis_], static_cast<double>(last_.rate_usteps_s[axis_]),
                        0.0};
    if (failed_) return hermite_eval(seg_, t_us);
    if (t_us < seg_.t0_us && !restart()) return hermite_eval(seg_, t_us);
    const std::size_t k0 = k_;
    while (b_.t_us <= t_us && b_.t_us < last_.t_us) {
      a_ = b_;
      const auto b = keys_.next();
      if (!b) {
        failed_ = true;
        break;
      }
      b_ = *b;
      ++k_;
    }
    if (k_ != k0 && !failed_) seg_ = hermite_segment(a_, b_, axis_);
    if (t_us == last_.t_us) {
      return AxisSample{last_.pos_usteps[axis_], static_cast<double>(last_.rate_usteps_s[axis_]),
                        hermite_eval(seg_, t_us).accel_usteps_s2};
    }
    return hermite_eval(seg_, t_us);
  }
  if (n_ == 0 || kf_ == nullptr) return AxisSample{0.0, 0.0, 0.0};
  if (const auto end = end_sample(kf_, n_, axis_, t_us)) return *end;
  if (t_us < seg_.t0_us) {
    load(find_keyframe_segment(kf_, n_, t_us));
  } else {
    std::size_t k = k_;
    while (kf_[k + 1].t_us <= t_us) ++k;  // t < t_last: stops with k + 1 <= n - 1
    if (k != k_) load(k);
  }
  return hermite_eval(seg_, t_us);
}

}  // namespace lazo
