// labosat-v1 plan encoder, replay and upload payloads. See labosat.hpp and docs/formats.md.
#include "lazo/wire/labosat.hpp"

#include <cmath>

#include "lazo/base/range.hpp"
#include "lazo/base/text.hpp"

namespace lazo {

namespace {

constexpr double kMinDegPerStep = 1e-6;
constexpr double kMaxDegPerStep = 90.0;
constexpr double kMaxAbsAzimuthDeg = 3600.0;

// x mapped to (-180, 180].
double wrap180(double x) {
  double m = std::fmod(x, 360.0);
  if (m > 180.0) m -= 360.0;
  if (m <= -180.0) m += 360.0;
  return m;
}

// Nearest step, halves upwards: monotone non-decreasing in x, so a monotone track gives
// monotone step positions. Integer-valued double (exact below 2^53).
double quantise(double angle_deg, double deg_per_step) {
  return std::floor(angle_deg / deg_per_step + 0.5);
}

// floor(v / 1000) for every int64 (no negation: -INT64_MIN overflows).
std::int64_t floor_div_1000(std::int64_t v) {
  const std::int64_t q = v / 1000;
  return v % 1000 < 0 ? q - 1 : q;
}

bool good_step(double s) { return within(s, kMinDegPerStep, kMaxDegPerStep); }

LabosatError error_at(LabosatErrorCode c, std::size_t index, std::int64_t t_ms,
                      std::int64_t value = 0, std::uint8_t axis = 0) {
  LabosatError e{c};
  e.index = index;
  e.time_ms = t_ms;
  e.value = value;
  e.axis = axis;
  return e;
}

// Decimal text of v into out (no NUL); returns the length (at most 20).
std::size_t decimal(std::int64_t v, char* out) {
  char tmp[20];
  std::size_t k = 0;
  const bool negative = v < 0;
  std::uint64_t u = negative ? static_cast<std::uint64_t>(-(v + 1)) + 1u
                             : static_cast<std::uint64_t>(v);
  do {
    tmp[k++] = static_cast<char>('0' + static_cast<int>(u % 10u));
    u /= 10u;
  } while (u != 0);
  std::size_t n = 0;
  if (negative) out[n++] = '-';
  while (k > 0) out[n++] = tmp[--k];
  return n;
}

// The kBadText error at byte `at` of a field.
LabosatError bad_text(std::size_t at) {
  LabosatError e{LabosatErrorCode::kBadText};
  e.index = at;
  return e;
}

// A NUL-padded decimal field: [-]digits then only NULs (at least one); a bad one is kBadText
// at the first byte that does not fit (index relative to the field).
Result<std::int64_t, LabosatError> parse_field(const std::uint8_t* in, std::size_t width,
                                               std::size_t max_digits) {
  std::size_t i = 0;
  bool negative = false;
  if (i < width && (in[i] == '-' || in[i] == '+')) {
    negative = in[i] == '-';
    ++i;
  }
  const std::size_t first_digit = i;
  std::int64_t v = 0;
  while (i < width && in[i] >= '0' && in[i] <= '9') {
    if (i - first_digit >= max_digits) {
      return fail(bad_text(i));
    }
    v = v * 10 + (in[i] - '0');
    ++i;
  }
  if (i == first_digit || i >= width) {  // no digit, or no terminating NUL
    return fail(bad_text(i < width ? i : width - 1));
  }
  for (; i < width; ++i) {
    if (in[i] != 0) {
      return fail(bad_text(i));
    }
  }
  return negative ? -v : v;
}

}  // namespace

const char* to_string(LabosatErrorCode c) {
  switch (c) {
    case LabosatErrorCode::kEmptyTrack: return "empty track";
    case LabosatErrorCode::kBadStepSize: return "step size must be finite, 1e-6..90 deg";
    case LabosatErrorCode::kNonFinite: return "angle is not a finite number";
    case LabosatErrorCode::kAngleRange: return "angle out of range";
    case LabosatErrorCode::kTimeNotIncreasing: return "sample times are not strictly increasing";
    case LabosatErrorCode::kReferenceTimeRange:
      return "reference time outside unsigned 32-bit unix seconds";
    case LabosatErrorCode::kTimeOverflow: return "time exceeds 2^24-1 ms after the reference time";
    case LabosatErrorCode::kTooManySteps: return "more than 15 steps between two samples";
    case LabosatErrorCode::kAzimuthReversal: return "azimuth direction reverses during the pass";
    case LabosatErrorCode::kElevationReversal: return "elevation rises again after culmination";
    case LabosatErrorCode::kElevationBelowHome: return "elevation below the home switch (0 steps)";
    case LabosatErrorCode::kStorageExceeded: return "more words than the board stores (32768)";
    case LabosatErrorCode::kBufferTooSmall: return "output buffer too small";
    case LabosatErrorCode::kFieldTooLong: return "upload text field too long";
    case LabosatErrorCode::kBadText: return "upload text field does not parse";
    case LabosatErrorCode::kBadDirection: return "azimuth direction must be +1 or -1";
    case LabosatErrorCode::kStartRange: return "start position beyond +-2146992127 steps";
    case LabosatErrorCode::kWordTimeOrder: return "word times decrease";
    case LabosatErrorCode::kWordCountMismatch:
      return "header word count differs from the words given";
  }
  return "unknown labosat error";
}

std::size_t describe(const LabosatError& e, char* out, std::size_t cap) {
  TextWriter w(out, cap);
  switch (e.code) {
    case LabosatErrorCode::kEmptyTrack:
    case LabosatErrorCode::kBadStepSize:
    case LabosatErrorCode::kBadDirection:
    case LabosatErrorCode::kStartRange: w.put(to_string(e.code)); break;
    case LabosatErrorCode::kStorageExceeded:
    case LabosatErrorCode::kBufferTooSmall:
      w.put(to_string(e.code)).put(": ").put_int(e.value).put(" needed");
      break;
    case LabosatErrorCode::kFieldTooLong:
      w.put(to_string(e.code)).put(": ").put_int(e.value).put(" characters");
      break;
    case LabosatErrorCode::kBadText:
      w.put(to_string(e.code)).put(" at byte ").put_uint(e.index);
      break;
    case LabosatErrorCode::kWordTimeOrder:
    case LabosatErrorCode::kWordCountMismatch:
      w.put("word ").put_uint(e.index).put(" (t = ").put_int(e.time_ms).put(" ms): ");
      w.put(to_string(e.code));
      break;
    case LabosatErrorCode::kTooManySteps:
      w.put("sample ").put_uint(e.index).put(" (unix ms ").put_int(e.time_ms).put("): needs ");
      w.put_int(e.value).put(e.axis == 0 ? " azimuth" : " elevation").put(" steps (max 15)");
      break;
    default:
      w.put("sample ").put_uint(e.index).put(" (unix ms ").put_int(e.time_ms).put("): ");
      w.put(to_string(e.code));
      break;
  }
  return w.size();
}

Result<LabosatHeader, LabosatError> labosat_encode(const LabosatTrack& track,
                                                   const LabosatSettings& settings,
                                                   std::uint32_t* words, std::size_t capacity) {
  if (track.count == 0 || track.unix_ms == nullptr || track.az_deg == nullptr ||
      track.el_deg == nullptr) {
    return fail(LabosatError{LabosatErrorCode::kEmptyTrack});
  }
  const double az_step = settings.az_deg_per_step;
  const double el_step = settings.el_deg_per_step;
  if (!good_step(az_step) || !good_step(el_step)) {
    return fail(LabosatError{LabosatErrorCode::kBadStepSize});
  }
  const std::int64_t* t = track.unix_ms;
  const double* az = track.az_deg;
  const double* el = track.el_deg;

  // Every sample: finite, in range, strictly later than its predecessor.
  for (std::size_t k = 0; k < track.count; ++k) {
    if (!std::isfinite(az[k]) || !std::isfinite(el[k])) {
      return fail(error_at(LabosatErrorCode::kNonFinite, k, t[k]));
    }
    if (el[k] < -90.0 || el[k] > 90.0 || std::fabs(az[k]) > kMaxAbsAzimuthDeg) {
      return fail(error_at(LabosatErrorCode::kAngleRange, k, t[k]));
    }
    if (k > 0 && t[k] <= t[k - 1]) {
      return fail(error_at(LabosatErrorCode::kTimeNotIncreasing, k, t[k]));
    }
  }

  const std::int64_t ref_s = floor_div_1000(t[0]);
  if (ref_s < 0 || ref_s > static_cast<std::int64_t>(0xFFFFFFFFu)) {
    return fail(error_at(LabosatErrorCode::kReferenceTimeRange, 0, t[0]));
  }
  const std::int64_t ref_ms = ref_s * 1000;

  LabosatHeader h;
  h.reference_time_s = static_cast<std::uint32_t>(ref_s);
  double track_az = wrap180(az[0]);  // unwrapped azimuth of the current sample
  double az_pos = quantise(track_az, az_step);
  double el_pos = quantise(el[0], el_step);
  if (el_pos < 0.0) return fail(error_at(LabosatErrorCode::kElevationBelowHome, 0, t[0]));
  h.start_az_steps = static_cast<std::int32_t>(az_pos);  // |.| <= 180 / 1e-6: fits
  h.start_el_steps = static_cast<std::int32_t>(el_pos);

  int az_dir = 0;        // from the first azimuth step
  int az_track_dir = 0;  // from the first azimuth change of the track (fallback)
  bool culminated = false;
  std::size_t n_words = 0;
  const std::size_t writable = capacity < kLabosatMaxWords ? capacity : kLabosatMaxWords;

  for (std::size_t k = 1; k < track.count; ++k) {
    const std::int64_t t_rel = t[k] - ref_ms;
    if (t_rel > static_cast<std::int64_t>(kLabosatMaxTimeMs)) {
      return fail(error_at(LabosatErrorCode::kTimeOverflow, k, t[k], t_rel));
    }
    const double d_az = wrap180(az[k] - az[k - 1]);
    track_az += d_az;
    if (az_track_dir == 0 && d_az != 0.0) az_track_dir = d_az > 0.0 ? 1 : -1;

    const double az_next = quantise(track_az, az_step);
    const double az_delta = az_next - az_pos;
    if (az_delta != 0.0) {
      const int s = az_delta > 0.0 ? 1 : -1;
      if (az_dir == 0) {
        az_dir = s;
      } else if (s != az_dir) {
        return fail(error_at(LabosatErrorCode::kAzimuthReversal, k, t[k]));
      }
    }
    const double az_mag = std::fabs(az_delta);
    if (az_mag > kLabosatMaxStepsPerWord) {
      return fail(
          error_at(LabosatErrorCode::kTooManySteps, k, t[k], static_cast<std::int64_t>(az_mag), 0));
    }

    if (!culminated && el[k] < el[k - 1]) {
      culminated = true;
      h.culmination_ms = static_cast<std::uint32_t>(t_rel);
    }
    const double el_next = quantise(el[k], el_step);
    if (el_next < 0.0) return fail(error_at(LabosatErrorCode::kElevationBelowHome, k, t[k]));
    const double el_delta = el_next - el_pos;
    // Before culmination the elevation does not decrease, so neither does its quantised value.
    if (culminated && el_delta > 0.0) {
      return fail(error_at(LabosatErrorCode::kElevationReversal, k, t[k]));
    }
    const double el_mag = std::fabs(el_delta);
    if (el_mag > kLabosatMaxStepsPerWord) {
      return fail(
          error_at(LabosatErrorCode::kTooManySteps, k, t[k], static_cast<std::int64_t>(el_mag), 1));
    }

    az_pos = az_next;
    el_pos = el_next;
    if (az_mag == 0.0 && el_mag == 0.0) continue;  // no step on either axis: dropped
    if (n_words < writable) {
      words[n_words] = labosat_pack(static_cast<std::uint32_t>(t_rel),
                                    static_cast<std::uint32_t>(az_mag),
                                    static_cast<std::uint32_t>(el_mag));
    }
    ++n_words;
  }

  if (n_words > kLabosatMaxWords) {
    return fail(
        error_at(LabosatErrorCode::kStorageExceeded, 0, t[0], static_cast<std::int64_t>(n_words)));
  }
  if (n_words > capacity) {
    return fail(
        error_at(LabosatErrorCode::kBufferTooSmall, 0, t[0], static_cast<std::int64_t>(n_words)));
  }
  h.word_count = static_cast<std::uint32_t>(n_words);
  h.az_direction = static_cast<std::int8_t>(az_dir != 0 ? az_dir
                                                        : (az_track_dir != 0 ? az_track_dir : 1));
  return h;
}

Result<void, LabosatError> labosat_validate(const LabosatHeader& h, const std::uint32_t* words,
                                            std::size_t n) {
  if (h.az_direction != 1 && h.az_direction != -1) {
    return fail(LabosatError{LabosatErrorCode::kBadDirection});
  }
  if (h.start_el_steps < 0) return fail(LabosatError{LabosatErrorCode::kElevationBelowHome});
  if (h.start_el_steps > kLabosatMaxStartSteps || h.start_az_steps > kLabosatMaxStartSteps ||
      h.start_az_steps < -kLabosatMaxStartSteps) {
    return fail(LabosatError{LabosatErrorCode::kStartRange});
  }
  if (h.word_count != n) {
    return fail(error_at(LabosatErrorCode::kWordCountMismatch, n, 0,
                         static_cast<std::int64_t>(h.word_count)));
  }
  if (n > kLabosatMaxWords) {
    return fail(error_at(LabosatErrorCode::kStorageExceeded, 0, 0, static_cast<std::int64_t>(n)));
  }
  if (n > 0 && words == nullptr) return fail(LabosatError{LabosatErrorCode::kEmptyTrack});
  for (std::size_t i = 1; i < n; ++i) {
    if ((words[i] >> 8) < (words[i - 1] >> 8)) {
      return fail(error_at(LabosatErrorCode::kWordTimeOrder, i, words[i] >> 8));
    }
  }
  return {};
}

void LabosatReplay::advance(std::uint32_t t_ms, LabosatPosition* delta) {
  while (next_ < n_) {
    const LabosatSteps w = labosat_steps(h_, words_[next_]);
    if (w.time_ms > t_ms) break;
    const std::int32_t daz = w.az;
    const std::int32_t del = w.el;
    pos_.az_steps += daz;
    pos_.el_steps += del;
    if (delta != nullptr) {
      delta->az_steps += daz;
      delta->el_steps += del;
    }
    ++next_;
  }
}

std::uint32_t LabosatReplay::next_time_ms() const {
  return next_ < n_ ? (words_[next_] >> 8) : kLabosatNoCulmination;
}

LabosatPosition labosat_position_at(const LabosatHeader& h, const std::uint32_t* words,
                                    std::size_t n, std::uint32_t t_ms) {
  // Words with time <= t_ms form a prefix (times are non-decreasing): find its end.
  std::size_t lo = 0;
  std::size_t hi = n;
  while (lo < hi) {
    const std::size_t mid = lo + (hi - lo) / 2;
    if ((words[mid] >> 8) <= t_ms) {
      lo = mid + 1;
    } else {
      hi = mid;
    }
  }
  LabosatReplay r(h, words, lo);
  r.advance(t_ms);
  return r.position();
}

Result<std::size_t, LabosatError> labosat_u32_payload(std::uint32_t v, std::uint8_t* out,
                                                      std::size_t cap) {
  if (cap < kLabosatU32Bytes) {
    return fail(error_at(LabosatErrorCode::kBufferTooSmall, 0, 0, kLabosatU32Bytes));
  }
  put_u32_be(v, out);
  return kLabosatU32Bytes;
}

Result<std::size_t, LabosatError> labosat_params_payload(const LabosatHeader& h, std::uint8_t* out,
                                                         std::size_t cap) {
  if (h.start_el_steps < 0) return fail(LabosatError{LabosatErrorCode::kElevationBelowHome});
  if (cap < kLabosatParamsBytes) {
    return fail(error_at(LabosatErrorCode::kBufferTooSmall, 0, 0, kLabosatParamsBytes));
  }
  put_u32_be(h.word_count, out);
  put_u32_be(static_cast<std::uint32_t>(h.start_el_steps), out + 4);
  put_u32_be(h.culmination_ms, out + 8);
  return kLabosatParamsBytes;
}

Result<std::size_t, LabosatError> labosat_text_payload(const LabosatHeader& h, std::uint8_t* out,
                                                       std::size_t cap) {
  if (h.az_direction != 1 && h.az_direction != -1) {
    return fail(LabosatError{LabosatErrorCode::kBadDirection});
  }
  char az_text[20];
  const std::size_t az_len = decimal(h.start_az_steps, az_text);
  if (az_len + 1 > kLabosatStartAzFieldBytes) {
    return fail(error_at(LabosatErrorCode::kFieldTooLong, 1, 0, static_cast<std::int64_t>(az_len)));
  }
  if (cap < kLabosatTextBytes) {
    return fail(error_at(LabosatErrorCode::kBufferTooSmall, 0, 0, kLabosatTextBytes));
  }
  for (std::size_t i = 0; i < kLabosatTextBytes; ++i) out[i] = 0;
  char dir_text[20];
  const std::size_t dir_len = decimal(h.az_direction, dir_text);
  for (std::size_t i = 0; i < dir_len; ++i) out[i] = static_cast<std::uint8_t>(dir_text[i]);
  for (std::size_t i = 0; i < az_len; ++i) {
    out[kLabosatDirectionFieldBytes + i] = static_cast<std::uint8_t>(az_text[i]);
  }
  return kLabosatTextBytes;
}

Result<std::size_t, LabosatError> labosat_words_payload(const std::uint32_t* words,
                                                        std::size_t first, std::size_t count,
                                                        std::uint8_t* out, std::size_t cap) {
  if (count > cap / 4u) {
    return fail(
        error_at(LabosatErrorCode::kBufferTooSmall, 0, 0, static_cast<std::int64_t>(count) * 4));
  }
  for (std::size_t i = 0; i < count; ++i) put_u32_be(words[first + i], out + 4u * i);
  return count * 4u;
}

Result<LabosatHeader, LabosatError> labosat_parse_params(const std::uint8_t* in, std::size_t n,
                                                         LabosatHeader base) {
  if (n < kLabosatParamsBytes) {
    return fail(error_at(LabosatErrorCode::kBufferTooSmall, 0, 0, kLabosatParamsBytes));
  }
  base.word_count = get_u32_be(in);
  const std::uint32_t el = get_u32_be(in + 4);
  if (el > 0x7FFFFFFFu) return fail(LabosatError{LabosatErrorCode::kElevationBelowHome});
  base.start_el_steps = static_cast<std::int32_t>(el);
  base.culmination_ms = get_u32_be(in + 8);
  return base;
}

Result<LabosatHeader, LabosatError> labosat_parse_text(const std::uint8_t* in, std::size_t n,
                                                       LabosatHeader base) {
  if (n < kLabosatTextBytes) {
    return fail(error_at(LabosatErrorCode::kBufferTooSmall, 0, 0, kLabosatTextBytes));
  }
  const auto dir = parse_field(in, kLabosatDirectionFieldBytes, 1);
  if (!dir) return fail(dir.error());
  if (*dir != 1 && *dir != -1) return fail(LabosatError{LabosatErrorCode::kBadDirection});
  const auto az = parse_field(in + kLabosatDirectionFieldBytes, kLabosatStartAzFieldBytes, 6);
  if (!az) return fail(bad_text(kLabosatDirectionFieldBytes + az.error().index));
  base.az_direction = static_cast<std::int8_t>(*dir);
  base.start_az_steps = static_cast<std::int32_t>(*az);
  return base;
}

}  // namespace lazo
