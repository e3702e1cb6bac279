// Easycomm II parser and responder (easycomm.hpp). Freestanding.
#include "lazo/link/easycomm.hpp"

#include "lazo/base/text.hpp"

namespace lazo::easycomm {
namespace {

constexpr bool is_blank(char c) { return c == ' ' || c == '\t'; }
constexpr bool is_line_end(char c) { return c == '\n' || c == '\r'; }
constexpr char upper(char c) {
  return (c >= 'a' && c <= 'z') ? static_cast<char>(c - 'a' + 'A') : c;
}

bool token_is(const char* t, std::size_t n, const char* word) {
  std::size_t i = 0;
  for (; word[i] != '\0'; ++i)
    if (i >= n || upper(t[i]) != word[i]) return false;
  return i == n;
}

// A value: "[+-]digits[.,digits]" (a comma is a decimal separator from a localised printf);
// a token too long for the buffer is kTooManyDigits, a second separator kSyntax.
Result<double, DecimalError> parse_value(const char* s, std::size_t n) {
  char buf[24];
  if (n == 0) return fail(DecimalError::kEmpty);
  if (n >= sizeof buf) return fail(DecimalError::kTooManyDigits);
  std::size_t seps = 0;
  for (std::size_t i = 0; i < n; ++i) {
    buf[i] = s[i] == ',' ? '.' : s[i];
    seps += buf[i] == '.';
  }
  if (seps > 1) return fail(DecimalError::kSyntax);
  if (buf[n - 1] == '.') buf[n++] = '0';  // "AZ12." reads as 12
  return parse_decimal(buf, n, 0);
}

// Any other token (radio fields UP/DN/UM/DM/UR/DR, AO/LO, IO commands, the "XXX" of Hamlib's
// Easycomm I lines) shares the line with positions and is ignored, only counted.
void apply_token(const char* t, std::size_t n, Request* r) {
  if (n >= 2 && (upper(t[0]) == 'A' && upper(t[1]) == 'Z')) {
    if (n == 2) {
      r->query_az = true;
    } else if (const auto v = parse_value(t + 2, n - 2)) {
      r->az_deg = *v;
      r->set_az = true;
    } else {
      ++r->bad_values;
    }
    return;
  }
  if (n >= 2 && (upper(t[0]) == 'E' && upper(t[1]) == 'L')) {
    if (n == 2) {
      r->query_el = true;
    } else if (const auto v = parse_value(t + 2, n - 2)) {
      r->el_deg = *v;
      r->set_el = true;
    } else {
      ++r->bad_values;
    }
    return;
  }
  if (token_is(t, n, "SA")) r->stop_az = true;
  else if (token_is(t, n, "SE")) r->stop_el = true;
  else if (token_is(t, n, "PARK")) r->park = true;
  else if (token_is(t, n, "MU")) r->move_up = true;
  else if (token_is(t, n, "MD")) r->move_down = true;
  else if (token_is(t, n, "ML")) r->move_left = true;
  else if (token_is(t, n, "MR")) r->move_right = true;
  else if (token_is(t, n, "RESET")) r->reset = true;
  else if (token_is(t, n, "VE")) r->version = true;
  else if (r->ignored_tokens < 255) ++r->ignored_tokens;
}

std::size_t append(char* out, std::size_t at, std::size_t cap, const char* s, std::size_t n) {
  if (at + n > cap) return cap + 1;  // marks overflow
  for (std::size_t i = 0; i < n; ++i) out[at + i] = s[i];
  return at + n;
}

}  // namespace

Request parse_line(const char* line, std::size_t n) {
  Request r;
  std::size_t i = 0;
  while (i < n) {
    while (i < n && (is_blank(line[i]) || is_line_end(line[i]))) ++i;
    const std::size_t b = i;
    while (i < n && !is_blank(line[i]) && !is_line_end(line[i])) ++i;
    if (i > b) apply_token(line + b, i - b, &r);
  }
  // A value set and a query of the same axis on one line cannot both be meant; the set wins.
  if (r.set_az) r.query_az = false;
  if (r.set_el) r.query_el = false;
  return r;
}

std::size_t Parser::feed(const char* data, std::size_t n, Request* out, bool* ready) {
  *ready = false;
  for (std::size_t i = 0; i < n; ++i) {
    const char c = data[i];
    if (is_line_end(c)) {
      if (overflow_) {
        overflow_ = false;
        len_ = 0;
        *out = Request{};
        out->too_long = true;
        *ready = true;
        return i + 1;
      }
      if (len_ == 0) continue;  // CR LF, blank lines
      *out = parse_line(line_, len_);
      len_ = 0;
      // A line of blanks only is no request.
      if (!out->any_action() && out->ignored_tokens == 0 && out->bad_values == 0) continue;
      *ready = true;
      return i + 1;
    }
    if (overflow_) continue;
    if (len_ == kMaxLineBytes) {
      overflow_ = true;
      continue;
    }
    line_[len_++] = c;
  }
  return n;
}

std::size_t format_tenths(double v, char* out, std::size_t cap) {
  if (!(v == v) || v >= 1e9 || v <= -1e9) return 0;
  const bool neg = v < 0;
  const double a = neg ? -v : v;
  auto tenths = static_cast<std::uint64_t>(a * 10.0 + 0.5);
  char digits[24];
  std::size_t nd = 0;
  const std::uint64_t frac = tenths % 10;
  tenths /= 10;
  do {
    digits[nd++] = static_cast<char>('0' + tenths % 10);
    tenths /= 10;
  } while (tenths != 0);
  const bool minus = neg && !(nd == 1 && digits[0] == '0' && frac == 0);
  const std::size_t len = (minus ? 1 : 0) + nd + 2;
  if (len > cap) return 0;
  std::size_t k = 0;
  if (minus) out[k++] = '-';
  while (nd > 0) out[k++] = digits[--nd];
  out[k++] = '.';
  out[k++] = static_cast<char>('0' + frac);
  return k;
}

std::size_t format_reply(const Request& r, Position p, const char* version, char* out,
                         std::size_t cap) {
  std::size_t n = 0;
  char num[24];
  if (r.query_az || r.query_el) {
    if (r.query_az) {
      const std::size_t k = format_tenths(p.az_deg, num, sizeof num);
      if (k == 0) return 0;
      n = append(out, n, cap, "AZ", 2);
      n = append(out, n, cap, num, k);
    }
    if (r.query_el) {
      const std::size_t k = format_tenths(p.el_deg, num, sizeof num);
      if (k == 0) return 0;
      if (r.query_az) n = append(out, n, cap, " ", 1);
      n = append(out, n, cap, "EL", 2);
      n = append(out, n, cap, num, k);
    }
  } else if (r.version) {
    n = append(out, n, cap, "VE", 2);
    std::size_t vl = 0;
    while (version != nullptr && version[vl] != '\0' && vl < kMaxReplyBytes - 4) ++vl;
    n = append(out, n, cap, version, vl);
  } else {
    return 0;
  }
  n = append(out, n, cap, "\n", 1);
  if (n > cap) return 0;
  if (n < cap) out[n] = '\0';
  return n;
}

FirstByte classify_first_byte(std::uint8_t b) {
  if (b == 0x01) return FirstByte::kLegacyUpload;
  if (b >= 0x80) return FirstByte::kNativeBinary;
  if ((b >= 'A' && b <= 'Z') || (b >= 'a' && b <= 'z') || b == ' ' || b == '\t' || b == '\r' ||
      b == '\n')
    return FirstByte::kEasycomm;
  return FirstByte::kOther;
}

}  // namespace lazo::easycomm
