// NMEA 0183 assembler, RMC / GGA parsers and writers (nmea.hpp). Freestanding.
#include "lazo/link/nmea.hpp"

#include "lazo/base/text.hpp"

namespace lazo::nmea {
namespace {

constexpr bool is_digit(char c) { return c >= '0' && c <= '9'; }
constexpr int hex_value(std::uint8_t c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}
constexpr char kHex[] = "0123456789ABCDEF";

constexpr std::int64_t pow10_i(int k) {
  std::int64_t p = 1;
  for (int i = 0; i < k; ++i) p *= 10;
  return p;
}

NmeaError err(NmeaErrorCode c, NmeaField f) { return NmeaError{c, f}; }

// One field of a sentence (between commas).
struct Field {
  const char* s = nullptr;
  std::size_t n = 0;
  [[nodiscard]] bool empty() const { return n == 0; }
  [[nodiscard]] bool is(char c) const { return n == 1 && s[0] == c; }
};

inline constexpr std::size_t kMaxFields = 24;
struct Fields {
  Field f[kMaxFields];
  std::size_t count = 0;  // including the address
  bool overflow = false;
};

Fields split(const char* body, std::size_t n) {
  Fields out;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= n; ++i) {
    if (i == n || body[i] == ',') {
      if (out.count == kMaxFields) {
        out.overflow = true;
        return out;
      }
      out.f[out.count++] = Field{body + start, i - start};
      start = i + 1;
    }
  }
  return out;
}

// digits[.digits] with at most max_dec decimals and 1..max_int integer digits, as value x
// 10^max_dec. Any other text is kBadField (the caller names the field).
Result<std::int64_t, NmeaErrorCode> parse_fixed(Field fd, int max_int, int max_dec) {
  constexpr auto bad = NmeaErrorCode::kBadField;
  std::size_t i = 0;
  std::int64_t v = 0;
  int nint = 0;
  while (i < fd.n && is_digit(fd.s[i])) {
    if (++nint > max_int) return fail(bad);
    v = v * 10 + (fd.s[i] - '0');
    ++i;
  }
  if (nint == 0) return fail(bad);
  int ndec = 0;
  if (i < fd.n && fd.s[i] == '.') {
    ++i;
    while (i < fd.n && is_digit(fd.s[i])) {
      if (++ndec > max_dec) return fail(bad);
      v = v * 10 + (fd.s[i] - '0');
      ++i;
    }
    if (ndec == 0) return fail(bad);
  }
  if (i != fd.n) return fail(bad);
  return v * pow10_i(max_dec - ndec);
}
// An optional leading '-' (altitude, geoid separation).
Result<std::int64_t, NmeaErrorCode> parse_signed_fixed(Field fd, int max_int, int max_dec) {
  const bool neg = fd.n > 0 && fd.s[0] == '-';
  if (neg) {
    ++fd.s;
    --fd.n;
  }
  const auto v = parse_fixed(fd, max_int, max_dec);
  if (!v) return v;
  return neg ? -*v : *v;
}
// Digits only (parse_fixed refuses an empty field).
Result<std::int64_t, NmeaErrorCode> parse_uint(Field fd, int max_digits) {
  return parse_fixed(fd, max_digits, 0);
}

constexpr int kFixedDecimals = 4;  // speed, course, variation, altitude, separation, HDOP, age
constexpr int kFixedIntDigits = 9;
constexpr int kAngleDecimals = 7;  // of arc minutes
constexpr int kTimeDecimals = 6;

// hhmmss[.f]
Result<std::int64_t, NmeaError> parse_time(Field fd) {
  const NmeaError bad = err(NmeaErrorCode::kBadField, NmeaField::kTime);
  if (fd.n < 6) return fail(bad);
  for (int i = 0; i < 6; ++i)
    if (!is_digit(fd.s[i])) return fail(bad);
  std::int64_t frac = 0;
  if (fd.n > 6) {
    const auto f = parse_fixed(Field{fd.s + 5, fd.n - 5}, 1, kTimeDecimals);
    if (!f) return fail(bad);
    frac = *f;
  }
  frac %= 1'000'000;  // parse_fixed read the last seconds digit with the fraction
  const int h = (fd.s[0] - '0') * 10 + (fd.s[1] - '0');
  const int m = (fd.s[2] - '0') * 10 + (fd.s[3] - '0');
  const int s = (fd.s[4] - '0') * 10 + (fd.s[5] - '0');
  if (h > 23 || m > 59 || s > 60) return fail(err(NmeaErrorCode::kFieldRange, NmeaField::kTime));
  if (s == 60) return fail(err(NmeaErrorCode::kLeapSecond, NmeaField::kTime));
  return ((static_cast<std::int64_t>(h) * 60 + m) * 60 + s) * kMicrosPerSecond + frac;
}

// ddmm.m (lat, int_deg 2) / dddmm.m (lon, 3) and the hemisphere field.
Result<std::int64_t, NmeaError> parse_angle(Field fd, Field hemi, bool lat) {
  const NmeaField fv = lat ? NmeaField::kLatitude : NmeaField::kLongitude;
  const NmeaField fh = lat ? NmeaField::kLatHemisphere : NmeaField::kLonHemisphere;
  const int deg_digits = lat ? 2 : 3;
  std::size_t ndig = 0;
  while (ndig < fd.n && is_digit(fd.s[ndig])) ++ndig;
  if (ndig != static_cast<std::size_t>(deg_digits + 2))
    return fail(err(NmeaErrorCode::kBadField, fv));
  std::int64_t deg = 0;
  for (int i = 0; i < deg_digits; ++i) deg = deg * 10 + (fd.s[i] - '0');
  const auto minutes = parse_fixed(
      Field{fd.s + deg_digits, fd.n - static_cast<std::size_t>(deg_digits)}, 2, kAngleDecimals);
  if (!minutes) return fail(err(minutes.error(), fv));
  const std::int64_t min_e7 = *minutes;
  if (min_e7 >= 60 * pow10_i(kAngleDecimals)) return fail(err(NmeaErrorCode::kFieldRange, fv));
  const std::int64_t v = deg * 60 * pow10_i(kAngleDecimals) + min_e7;
  if (v > (lat ? 90 : 180) * 60 * pow10_i(kAngleDecimals))
    return fail(err(NmeaErrorCode::kFieldRange, fv));
  if (hemi.empty()) return fail(err(NmeaErrorCode::kMissingField, fh));
  const char pos = lat ? 'N' : 'E', neg = lat ? 'S' : 'W';
  if (hemi.is(pos)) return v;
  if (hemi.is(neg)) return -v;
  return fail(err(NmeaErrorCode::kBadField, fh));
}

// A position that may be absent (both fields empty).
struct OptionalPosition {
  bool has = false;
  std::int64_t lat = 0;
  std::int64_t lon = 0;
};

// Both fields empty: absent; one without the other: the missing one.
Result<OptionalPosition, NmeaError> parse_position(const Fields& f, std::size_t i) {
  const bool any = !f.f[i].empty() || !f.f[i + 1].empty() || !f.f[i + 2].empty() ||
                   !f.f[i + 3].empty();
  if (!any) return OptionalPosition{};
  if (f.f[i].empty()) return fail(err(NmeaErrorCode::kMissingField, NmeaField::kLatitude));
  if (f.f[i + 2].empty()) return fail(err(NmeaErrorCode::kMissingField, NmeaField::kLongitude));
  const auto a = parse_angle(f.f[i], f.f[i + 1], true);
  if (!a) return fail(a.error());
  const auto o = parse_angle(f.f[i + 2], f.f[i + 3], false);
  if (!o) return fail(o.error());
  return OptionalPosition{true, *a, *o};
}

// A fixed-point value that may be absent (an empty field).
struct OptionalFixed {
  bool has = false;
  std::int64_t value = 0;
};

// An optional fixed-point field: 0 when empty (the caller tells absence by the field, so the
// value alone goes back). Out of line: inlined in its six callers it costs the M3 flash.
[[gnu::noinline]] Result<std::int64_t, NmeaErrorCode> opt_fixed(Field fd, bool is_signed) {
  if (fd.empty()) return std::int64_t{0};
  return is_signed ? parse_signed_fixed(fd, kFixedIntDigits, kFixedDecimals)
                   : parse_fixed(fd, kFixedIntDigits, kFixedDecimals);
}

// Value + unit 'M' (GGA altitude, separation).
Result<OptionalFixed, NmeaError> parse_metres(Field v, Field unit, NmeaField fv, NmeaField fu) {
  const auto m = opt_fixed(v, true);
  if (!m) return fail(err(m.error(), fv));
  if (!unit.empty() && !unit.is('M')) return fail(err(NmeaErrorCode::kBadField, fu));
  if (!v.empty() && unit.empty()) return fail(err(NmeaErrorCode::kMissingField, fu));
  return OptionalFixed{!v.empty(), *m};
}

bool one_of(Field fd, const char* set) {
  if (fd.n != 1) return false;
  for (const char* p = set; *p != '\0'; ++p)
    if (fd.s[0] == *p) return true;
  return false;
}

// ---- writing ----
void put_fixed(TextWriter& w, std::int64_t v, int decimals, int min_int_digits) {
  if (v < 0) {
    w.put('-');
    v = -v;
  }
  const std::int64_t scale = pow10_i(decimals);
  std::int64_t ip = v / scale, fp = v % scale;
  char digits[24];
  int nd = 0;
  do {
    digits[nd++] = static_cast<char>('0' + ip % 10);
    ip /= 10;
  } while (ip > 0);
  while (nd < min_int_digits) digits[nd++] = '0';
  while (nd > 0) w.put(digits[--nd]);
  if (fp == 0) return;
  int k = decimals;
  while (fp % 10 == 0) {
    fp /= 10;
    --k;
  }
  char dec[24];
  for (int i = k - 1; i >= 0; --i) {
    dec[i] = static_cast<char>('0' + fp % 10);
    fp /= 10;
  }
  w.put('.');
  w.put(dec, static_cast<std::size_t>(k));
}
void put2(TextWriter& w, std::int64_t v) {
  w.put(static_cast<char>('0' + v / 10 % 10));
  w.put(static_cast<char>('0' + v % 10));
}
void put_time(TextWriter& w, std::int64_t tod_us) {
  const std::int64_t s = tod_us / kMicrosPerSecond;
  put2(w, s / 3600);
  put2(w, s / 60 % 60);
  // seconds with the fraction: the fixed writer on (ss x 1e6 + frac), two integer digits
  put_fixed(w, (s % 60) * kMicrosPerSecond + tod_us % kMicrosPerSecond, kTimeDecimals, 2);
}
void put_angle(TextWriter& w, std::int64_t v, bool lat) {
  const std::int64_t a = v < 0 ? -v : v;
  const std::int64_t per_deg = 60 * pow10_i(kAngleDecimals);
  const std::int64_t deg = a / per_deg;
  if (!lat) w.put(static_cast<char>('0' + deg / 100));
  put2(w, deg % 100);
  put_fixed(w, a % per_deg, kAngleDecimals, 2);
  w.put(',');
  w.put(lat ? (v < 0 ? 'S' : 'N') : (v < 0 ? 'W' : 'E'));
}
void put_opt(TextWriter& w, bool has, std::int64_t v) {
  w.put(',');
  if (has) put_fixed(w, v, kFixedDecimals, 1);
}
void put_char(TextWriter& w, char c) {
  w.put(',');
  if (c != '\0') w.put(c);
}
std::size_t finish(TextWriter& w, char* body, char* out, std::size_t cap) {
  if (w.truncated()) return 0;
  return format_sentence(body, w.size(), out, cap);
}

}  // namespace

const char* to_string(Talker t) {
  switch (t) {
    case Talker::kGP: return "GP";
    case Talker::kGN: return "GN";
    case Talker::kGL: return "GL";
    case Talker::kGA: return "GA";
    case Talker::kBD: return "BD";
  }
  return "??";
}

const char* to_string(NmeaErrorCode c) {
  switch (c) {
    case NmeaErrorCode::kNone: return "none";
    case NmeaErrorCode::kTooLong: return "too-long";
    case NmeaErrorCode::kBadCharacter: return "bad-character";
    case NmeaErrorCode::kInterrupted: return "interrupted";
    case NmeaErrorCode::kNoChecksum: return "no-checksum";
    case NmeaErrorCode::kBadChecksum: return "bad-checksum";
    case NmeaErrorCode::kChecksumMismatch: return "checksum-mismatch";
    case NmeaErrorCode::kBadAddress: return "bad-address";
    case NmeaErrorCode::kUnknownTalker: return "unknown-talker";
    case NmeaErrorCode::kWrongSentence: return "wrong-sentence";
    case NmeaErrorCode::kFieldCount: return "field-count";
    case NmeaErrorCode::kMissingField: return "missing-field";
    case NmeaErrorCode::kBadField: return "bad-field";
    case NmeaErrorCode::kFieldRange: return "field-range";
    case NmeaErrorCode::kLeapSecond: return "leap-second";
  }
  return "unknown";
}

const char* to_string(NmeaField f) {
  switch (f) {
    case NmeaField::kNone: return "none";
    case NmeaField::kSentence: return "sentence";
    case NmeaField::kChecksum: return "checksum";
    case NmeaField::kAddress: return "address";
    case NmeaField::kTime: return "time";
    case NmeaField::kStatus: return "status";
    case NmeaField::kLatitude: return "latitude";
    case NmeaField::kLatHemisphere: return "latitude-hemisphere";
    case NmeaField::kLongitude: return "longitude";
    case NmeaField::kLonHemisphere: return "longitude-hemisphere";
    case NmeaField::kSpeed: return "speed";
    case NmeaField::kCourse: return "course";
    case NmeaField::kDate: return "date";
    case NmeaField::kMagVariation: return "magnetic-variation";
    case NmeaField::kMagHemisphere: return "magnetic-variation-direction";
    case NmeaField::kMode: return "mode";
    case NmeaField::kNavStatus: return "navigational-status";
    case NmeaField::kFixQuality: return "fix-quality";
    case NmeaField::kSatellites: return "satellites";
    case NmeaField::kHdop: return "hdop";
    case NmeaField::kAltitude: return "altitude";
    case NmeaField::kAltitudeUnit: return "altitude-unit";
    case NmeaField::kGeoidSeparation: return "geoid-separation";
    case NmeaField::kGeoidUnit: return "geoid-separation-unit";
    case NmeaField::kDgpsAge: return "dgps-age";
    case NmeaField::kDgpsStation: return "dgps-station";
  }
  return "unknown";
}

std::size_t describe(const NmeaError& e, char* out, std::size_t cap) {
  TextWriter w(out, cap);
  w.put(to_string(e.code)).put(" in ").put(to_string(e.field));
  return w.size();
}

std::uint8_t checksum(const char* body, std::size_t n) {
  std::uint8_t x = 0;
  for (std::size_t i = 0; i < n; ++i)
    x = static_cast<std::uint8_t>(x ^ static_cast<std::uint8_t>(body[i]));
  return x;
}

SentenceAssembler::Event SentenceAssembler::fail(NmeaErrorCode c, NmeaField f, State next) {
  err_ = NmeaError{c, f};
  state_ = next;
  return Event::kError;
}

SentenceAssembler::Event SentenceAssembler::push(std::uint8_t b) {
  const bool line_end = b == '\r' || b == '\n';
  const auto start = [this] {
    body_n_ = 0;
    total_ = 1;
    xor_ = 0;
    sum_ = 0;
    state_ = State::kBody;
  };
  switch (state_) {
    case State::kIdle:
      if (b == '$') start();
      return Event::kNone;
    case State::kSkip:
      if (line_end) state_ = State::kIdle;
      if (b == '$') start();
      return Event::kNone;
    case State::kBody:
      if (b == '$') {
        start();
        err_ = NmeaError{NmeaErrorCode::kInterrupted, NmeaField::kSentence};
        return Event::kError;
      }
      if (line_end) return fail(NmeaErrorCode::kNoChecksum, NmeaField::kChecksum, State::kIdle);
      if (b < 0x20 || b > 0x7E)
        return fail(NmeaErrorCode::kBadCharacter, NmeaField::kSentence, State::kSkip);
      if (b == '*') {
        state_ = State::kSum1;
        return Event::kNone;
      }
      if (body_n_ == kMaxBodyChars)
        return fail(NmeaErrorCode::kTooLong, NmeaField::kSentence, State::kSkip);
      buf_[body_n_++] = static_cast<char>(b);
      buf_[body_n_] = '\0';
      xor_ = static_cast<std::uint8_t>(xor_ ^ b);
      return Event::kNone;
    case State::kSum1:
    case State::kSum2: {
      const int h = hex_value(b);
      if (h < 0) {
        if (b == '$') {
          start();
          err_ = NmeaError{NmeaErrorCode::kBadChecksum, NmeaField::kChecksum};
          return Event::kError;
        }
        return fail(NmeaErrorCode::kBadChecksum, NmeaField::kChecksum,
                    line_end ? State::kIdle : State::kSkip);
      }
      sum_ = static_cast<std::uint8_t>(sum_ << 4 | h);
      state_ = state_ == State::kSum1 ? State::kSum2 : State::kEnd;
      return Event::kNone;
    }
    case State::kEnd:
      if (!line_end) {
        if (b == '$') {
          start();
          err_ = NmeaError{NmeaErrorCode::kBadChecksum, NmeaField::kChecksum};
          return Event::kError;
        }
        return fail(NmeaErrorCode::kBadChecksum, NmeaField::kChecksum, State::kSkip);
      }
      state_ = State::kIdle;
      if (sum_ != xor_)
        return fail(NmeaErrorCode::kChecksumMismatch, NmeaField::kChecksum, State::kIdle);
      return Event::kSentence;
  }
  return Event::kNone;
}

Result<Address, NmeaError> parse_address(const char* body, std::size_t n) {
  std::size_t len = 0;
  while (len < n && body[len] != ',') ++len;
  if (len != 5) return fail(err(NmeaErrorCode::kBadAddress, NmeaField::kAddress));
  for (std::size_t i = 0; i < 5; ++i) {
    const char c = body[i];
    if (!((c >= 'A' && c <= 'Z') || is_digit(c)))
      return fail(err(NmeaErrorCode::kBadAddress, NmeaField::kAddress));
  }
  Address a;
  const char t0 = body[0], t1 = body[1];
  if (t0 == 'G' && t1 == 'P') a.talker = Talker::kGP;
  else if (t0 == 'G' && t1 == 'N') a.talker = Talker::kGN;
  else if (t0 == 'G' && t1 == 'L') a.talker = Talker::kGL;
  else if (t0 == 'G' && t1 == 'A') a.talker = Talker::kGA;
  else if (t0 == 'B' && t1 == 'D') a.talker = Talker::kBD;
  else return fail(err(NmeaErrorCode::kUnknownTalker, NmeaField::kAddress));
  if (body[2] == 'R' && body[3] == 'M' && body[4] == 'C') a.type = SentenceType::kRmc;
  else if (body[2] == 'G' && body[3] == 'G' && body[4] == 'A') a.type = SentenceType::kGga;
  return a;
}

Result<Rmc, NmeaError> parse_rmc(const char* body, std::size_t n) {
  const auto a = parse_address(body, n);
  if (!a) return fail(a.error());
  if (a->type != SentenceType::kRmc)
    return fail(err(NmeaErrorCode::kWrongSentence, NmeaField::kAddress));
  const Fields f = split(body, n);
  if (f.overflow || f.count < 12 || f.count > 14)
    return fail(err(NmeaErrorCode::kFieldCount, NmeaField::kSentence));
  Rmc r;
  r.talker = a->talker;
  r.field_count = static_cast<std::uint8_t>(f.count - 1);
  // 1 time
  if (!f.f[1].empty()) {
    const auto t = parse_time(f.f[1]);
    if (!t) return fail(t.error());
    r.has_time_of_day = true;
    r.time_of_day_us = *t;
  }
  // 2 status
  if (f.f[2].is('A')) r.valid = true;
  else if (!f.f[2].is('V'))
    return fail(err(f.f[2].empty() ? NmeaErrorCode::kMissingField : NmeaErrorCode::kBadField,
                    NmeaField::kStatus));
  // 3-6 position
  const auto p = parse_position(f, 3);
  if (!p) return fail(p.error());
  r.has_position = p->has;
  if (p->has) {
    r.lat_e7_min = p->lat;
    r.lon_e7_min = p->lon;
  }
  // 7 speed, 8 course
  const auto speed = opt_fixed(f.f[7], false);
  if (!speed) return fail(err(speed.error(), NmeaField::kSpeed));
  r.has_speed = !f.f[7].empty();
  r.speed_e4_knots = *speed;  // 0 when absent, as the default
  const auto course = opt_fixed(f.f[8], false);
  if (!course) return fail(err(course.error(), NmeaField::kCourse));
  r.has_course = !f.f[8].empty();
  r.course_e4_deg = *course;  // 0 when absent, as the default
  if (r.has_course && r.course_e4_deg >= 360 * pow10_i(kFixedDecimals))
    return fail(err(NmeaErrorCode::kFieldRange, NmeaField::kCourse));
  // 9 date ddmmyy
  if (!f.f[9].empty()) {
    const Field d = f.f[9];
    if (d.n != 6) return fail(err(NmeaErrorCode::kBadField, NmeaField::kDate));
    for (int i = 0; i < 6; ++i)
      if (!is_digit(d.s[i])) return fail(err(NmeaErrorCode::kBadField, NmeaField::kDate));
    r.day = (d.s[0] - '0') * 10 + (d.s[1] - '0');
    r.month = (d.s[2] - '0') * 10 + (d.s[3] - '0');
    const int yy = (d.s[4] - '0') * 10 + (d.s[5] - '0');
    r.year = yy >= 80 ? 1900 + yy : 2000 + yy;
    if (r.month < 1 || r.month > 12 || r.day < 1 || r.day > days_in_month(r.year, r.month))
      return fail(err(NmeaErrorCode::kFieldRange, NmeaField::kDate));
    r.has_date = true;
  }
  // 10, 11 magnetic variation
  const auto mag_variation = opt_fixed(f.f[10], false);
  if (!mag_variation) return fail(err(mag_variation.error(), NmeaField::kMagVariation));
  r.has_mag_variation = !f.f[10].empty();
  r.mag_variation_e4_deg = *mag_variation;  // 0 when absent, as the default
  if (r.has_mag_variation && r.mag_variation_e4_deg > 180 * pow10_i(kFixedDecimals))
    return fail(err(NmeaErrorCode::kFieldRange, NmeaField::kMagVariation));
  if (!f.f[11].empty() && !f.f[11].is('E') && !f.f[11].is('W'))
    return fail(err(NmeaErrorCode::kBadField, NmeaField::kMagHemisphere));
  if (r.has_mag_variation) {
    if (f.f[11].empty()) return fail(err(NmeaErrorCode::kMissingField, NmeaField::kMagHemisphere));
    if (f.f[11].is('W')) r.mag_variation_e4_deg = -r.mag_variation_e4_deg;
  }
  // 12 mode (2.3), 13 navigational status (4.1)
  if (f.count > 12 && !f.f[12].empty()) {
    if (!one_of(f.f[12], "ADEFMNPRS")) return fail(err(NmeaErrorCode::kBadField, NmeaField::kMode));
    r.mode = f.f[12].s[0];
  }
  if (f.count > 13 && !f.f[13].empty()) {
    if (!one_of(f.f[13], "SCUV")) return fail(err(NmeaErrorCode::kBadField, NmeaField::kNavStatus));
    r.nav_status = f.f[13].s[0];
  }
  if (r.valid) {
    if (!r.has_time_of_day) return fail(err(NmeaErrorCode::kMissingField, NmeaField::kTime));
    if (!r.has_date) return fail(err(NmeaErrorCode::kMissingField, NmeaField::kDate));
    if (!r.has_position) return fail(err(NmeaErrorCode::kMissingField, NmeaField::kLatitude));
  }
  if (r.has_time_of_day && r.has_date) {
    r.has_time = true;
    r.utc = Instant{days_from_civil(r.year, r.month, r.day) * kMicrosPerDay + r.time_of_day_us};
  }
  return r;
}

Result<Gga, NmeaError> parse_gga(const char* body, std::size_t n) {
  const auto a = parse_address(body, n);
  if (!a) return fail(a.error());
  if (a->type != SentenceType::kGga)
    return fail(err(NmeaErrorCode::kWrongSentence, NmeaField::kAddress));
  const Fields f = split(body, n);
  if (f.overflow || f.count != 15)
    return fail(err(NmeaErrorCode::kFieldCount, NmeaField::kSentence));
  Gga g;
  g.talker = a->talker;
  if (!f.f[1].empty()) {
    const auto t = parse_time(f.f[1]);
    if (!t) return fail(t.error());
    g.has_time_of_day = true;
    g.time_of_day_us = *t;
  }
  const auto p = parse_position(f, 2);
  if (!p) return fail(p.error());
  g.has_position = p->has;
  if (p->has) {
    g.lat_e7_min = p->lat;
    g.lon_e7_min = p->lon;
  }
  if (f.f[6].empty()) return fail(err(NmeaErrorCode::kMissingField, NmeaField::kFixQuality));
  const auto quality = parse_uint(f.f[6], 1);
  if (f.f[6].n != 1 || !quality) return fail(err(NmeaErrorCode::kBadField, NmeaField::kFixQuality));
  if (*quality > 8) return fail(err(NmeaErrorCode::kFieldRange, NmeaField::kFixQuality));
  g.quality = static_cast<std::uint8_t>(*quality);
  g.has_satellites = !f.f[7].empty();
  if (g.has_satellites) {
    const auto satellites = parse_uint(f.f[7], 2);
    if (!satellites) return fail(err(satellites.error(), NmeaField::kSatellites));
    g.satellites = static_cast<std::uint8_t>(*satellites);
  }
  const auto hdop = opt_fixed(f.f[8], false);
  if (!hdop) return fail(err(hdop.error(), NmeaField::kHdop));
  g.has_hdop = !f.f[8].empty();
  g.hdop_e4 = *hdop;  // 0 when absent, as the default
  const auto alt = parse_metres(f.f[9], f.f[10], NmeaField::kAltitude, NmeaField::kAltitudeUnit);
  if (!alt) return fail(alt.error());
  g.has_altitude = alt->has;
  g.altitude_e4_m = alt->value;  // 0 when absent, as the default
  const auto sep = parse_metres(f.f[11], f.f[12], NmeaField::kGeoidSeparation,
                                NmeaField::kGeoidUnit);
  if (!sep) return fail(sep.error());
  g.has_geoid = sep->has;
  g.geoid_separation_e4_m = sep->value;  // 0 when absent, as the default
  const auto dgps_age = opt_fixed(f.f[13], false);
  if (!dgps_age) return fail(err(dgps_age.error(), NmeaField::kDgpsAge));
  g.has_dgps_age = !f.f[13].empty();
  g.dgps_age_e4_s = *dgps_age;  // 0 when absent, as the default
  g.has_dgps_station = !f.f[14].empty();
  if (g.has_dgps_station) {
    const auto station = parse_uint(f.f[14], 4);
    if (!station) return fail(err(station.error(), NmeaField::kDgpsStation));
    if (*station > 1023) return fail(err(NmeaErrorCode::kFieldRange, NmeaField::kDgpsStation));
    g.dgps_station = static_cast<std::uint16_t>(*station);
  }
  if (g.quality >= 1) {
    if (!g.has_time_of_day) return fail(err(NmeaErrorCode::kMissingField, NmeaField::kTime));
    if (!g.has_position) return fail(err(NmeaErrorCode::kMissingField, NmeaField::kLatitude));
  }
  return g;
}

std::size_t format_sentence(const char* body, std::size_t n, char* out, std::size_t cap) {
  if (cap < n + 7) return 0;
  out[0] = '$';
  for (std::size_t i = 0; i < n; ++i) out[1 + i] = body[i];
  const std::uint8_t x = checksum(body, n);
  out[n + 1] = '*';
  out[n + 2] = kHex[x >> 4];
  out[n + 3] = kHex[x & 15];
  out[n + 4] = '\r';
  out[n + 5] = '\n';
  out[n + 6] = '\0';
  return n + 6;
}

std::size_t format_rmc(const Rmc& r, char* out, std::size_t cap) {
  char body[160];
  TextWriter w(body, sizeof body);
  w.put(to_string(r.talker)).put("RMC,");
  if (r.has_time_of_day) put_time(w, r.time_of_day_us);
  w.put(',').put(r.valid ? 'A' : 'V').put(',');
  if (r.has_position) {
    put_angle(w, r.lat_e7_min, true);
    w.put(',');
    put_angle(w, r.lon_e7_min, false);
  } else {
    w.put(",,,");
  }
  put_opt(w, r.has_speed, r.speed_e4_knots);
  put_opt(w, r.has_course, r.course_e4_deg);
  w.put(',');
  if (r.has_date) {
    put2(w, r.day);
    put2(w, r.month);
    put2(w, r.year % 100);
  }
  const std::int64_t mv = r.mag_variation_e4_deg;
  put_opt(w, r.has_mag_variation, mv < 0 ? -mv : mv);
  put_char(w, r.has_mag_variation ? (mv < 0 ? 'W' : 'E') : '\0');
  if (r.field_count >= 12) put_char(w, r.mode);
  if (r.field_count >= 13) put_char(w, r.nav_status);
  return finish(w, body, out, cap);
}

std::size_t format_gga(const Gga& g, char* out, std::size_t cap) {
  char body[160];
  TextWriter w(body, sizeof body);
  w.put(to_string(g.talker)).put("GGA,");
  if (g.has_time_of_day) put_time(w, g.time_of_day_us);
  w.put(',');
  if (g.has_position) {
    put_angle(w, g.lat_e7_min, true);
    w.put(',');
    put_angle(w, g.lon_e7_min, false);
  } else {
    w.put(",,,");
  }
  w.put(',').put_uint(g.quality).put(',');
  if (g.has_satellites) w.put_uint(g.satellites);
  put_opt(w, g.has_hdop, g.hdop_e4);
  put_opt(w, g.has_altitude, g.altitude_e4_m);
  put_char(w, g.has_altitude ? 'M' : '\0');
  put_opt(w, g.has_geoid, g.geoid_separation_e4_m);
  put_char(w, g.has_geoid ? 'M' : '\0');
  put_opt(w, g.has_dgps_age, g.dgps_age_e4_s);
  w.put(',');
  if (g.has_dgps_station) w.put_uint(g.dgps_station);
  return finish(w, body, out, cap);
}

}  // namespace lazo::nmea
