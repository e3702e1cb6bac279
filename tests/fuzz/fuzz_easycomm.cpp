// Easycomm II (core easycomm.hpp): the line parser and the reply formatter.
// Input: byte 0 and 1 pick the position the replies report (az, el: a value, -0, huge, NaN),
// the rest is the byte stream from the client. Properties:
//   - feeding the stream in one piece, byte by byte and in pieces of 7 gives the same requests;
//   - they are exactly the requests of the documented line model: the stream cut at every CR or
//     LF, empty lines and lines of blanks dropped, a line longer than kMaxLineBytes one
//     too_long request, every other line parse_line(line);
//   - a set value is finite, and written with one decimal and read back it is the same within
//     0.05 deg; a set and a query of the same axis never both;
//   - every reply is at most kMaxReplyBytes, ends with LF and holds no other line end; a query's
//     number reads back within 0.05 of the position (and no reply when it cannot be written).
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "fuzz.hpp"
#include "lazo/base/text.hpp"
#include "lazo/link/easycomm.hpp"

using namespace lazo;
using easycomm::Request;

namespace {

bool same(const Request& a, const Request& b) {
  return a.set_az == b.set_az && a.set_el == b.set_el && fuzz::same_bits(a.az_deg, b.az_deg) &&
         fuzz::same_bits(a.el_deg, b.el_deg) && a.query_az == b.query_az &&
         a.query_el == b.query_el && a.stop_az == b.stop_az && a.stop_el == b.stop_el &&
         a.park == b.park && a.move_up == b.move_up && a.move_down == b.move_down &&
         a.move_left == b.move_left && a.move_right == b.move_right && a.reset == b.reset &&
         a.version == b.version && a.ignored_tokens == b.ignored_tokens &&
         a.bad_values == b.bad_values && a.too_long == b.too_long;
}

std::vector<Request> feed_in_pieces(const char* s, std::size_t n, std::size_t piece) {
  easycomm::Parser p;
  std::vector<Request> out;
  for (std::size_t at = 0; at < n; at += piece) {
    const std::size_t len = std::min(piece, n - at);
    std::size_t used = 0;
    while (used < len) {
      Request r;
      bool ready = false;
      const std::size_t k = p.feed(s + at + used, len - used, &r, &ready);
      FUZZ_CHECK(k > 0 && k <= len - used);
      used += k;
      if (ready) out.push_back(r);
    }
  }
  return out;
}

std::vector<Request> line_model(const char* s, std::size_t n) {
  std::vector<Request> out;
  std::string line;
  for (std::size_t i = 0; i < n; ++i) {
    if (s[i] != '\n' && s[i] != '\r') {
      line.push_back(s[i]);
      continue;
    }
    if (line.size() > easycomm::kMaxLineBytes) {
      Request r;
      r.too_long = true;
      out.push_back(r);
    } else if (!line.empty()) {
      const Request r = easycomm::parse_line(line.data(), line.size());
      if (r.any_action() || r.ignored_tokens != 0 || r.bad_values != 0) out.push_back(r);
    }
    line.clear();
  }
  return out;
}

double pick(std::uint8_t b) {
  switch (b % 8) {
    case 0: return 0.0;
    case 1: return -0.0;
    case 2: return -0.04;
    case 3: return 359.95;
    case 4: return 1e9;
    case 5: return std::numeric_limits<double>::quiet_NaN();
    case 6: return -123456.75;
    default: return static_cast<double>(static_cast<std::int8_t>(b)) * 1.37;
  }
}

// The number after "AZ"/"EL" at `at` in a reply, read with the parser's own reader.
double number_at(const char* s, std::size_t n, std::size_t at, std::size_t* end) {
  std::size_t e = at;
  while (e < n && s[e] != ' ' && s[e] != '\n') ++e;
  const auto v = parse_decimal(s + at, e - at, 0);
  FUZZ_CHECK(v.has_value());
  *end = e;
  return *v;
}

void check_reply(const Request& r, easycomm::Position p) {
  char out[easycomm::kMaxReplyBytes + 8];
  std::memset(out, 'x', sizeof out);
  const std::size_t n = easycomm::format_reply(r, p, "lazo-0.1.0", out, easycomm::kMaxReplyBytes);
  FUZZ_CHECK(n <= easycomm::kMaxReplyBytes);
  const bool query = r.query_az || r.query_el;
  const bool az_ok = std::isfinite(p.az_deg) && std::fabs(p.az_deg) < 1e9;
  const bool el_ok = std::isfinite(p.el_deg) && std::fabs(p.el_deg) < 1e9;
  if (query && ((r.query_az && !az_ok) || (r.query_el && !el_ok))) {
    FUZZ_CHECK(n == 0);
    return;
  }
  if (!query && !r.version) {
    FUZZ_CHECK(n == 0);
    return;
  }
  FUZZ_CHECK(n >= 2 && out[n - 1] == '\n');
  for (std::size_t i = 0; i + 1 < n; ++i) FUZZ_CHECK(out[i] != '\n' && out[i] != '\r');
  if (!query) {
    FUZZ_CHECK(std::string(out, n) == "VElazo-0.1.0\n");
    return;
  }
  std::size_t at = 0;
  if (r.query_az) {
    FUZZ_CHECK(out[0] == 'A' && out[1] == 'Z');
    std::size_t e = 0;
    FUZZ_CHECK(std::fabs(number_at(out, n, 2, &e) - p.az_deg) <= 0.05 + 1e-9 * std::fabs(p.az_deg));
    at = e + (r.query_el ? 1 : 0);
  }
  if (r.query_el) {
    FUZZ_CHECK(out[at] == 'E' && out[at + 1] == 'L');
    std::size_t e = 0;
    FUZZ_CHECK(std::fabs(number_at(out, n, at + 2, &e) - p.el_deg) <=
               0.05 + 1e-9 * std::fabs(p.el_deg));
  }
}

void check_set(double v, bool el) {
  FUZZ_CHECK(std::isfinite(v));
  char num[32];
  const std::size_t k = easycomm::format_tenths(v, num, sizeof num);
  if (std::fabs(v) >= 1e9) {
    FUZZ_CHECK(k == 0);
    return;
  }
  FUZZ_CHECK(k > 0);
  const std::string line = std::string(el ? "EL" : "AZ") + std::string(num, k);
  const Request r = easycomm::parse_line(line.data(), line.size());
  FUZZ_CHECK(el ? r.set_el : r.set_az);
  FUZZ_CHECK(std::fabs((el ? r.el_deg : r.az_deg) - v) <= 0.05 + 1e-9 * std::fabs(v));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 2) return 0;
  const easycomm::Position pos{pick(data[0]), pick(data[1])};
  const char* s = reinterpret_cast<const char*>(data + 2);
  const std::size_t n = size - 2;
  const std::vector<Request> whole = feed_in_pieces(s, n, n == 0 ? 1 : n);
  const std::vector<Request> bytes = feed_in_pieces(s, n, 1);
  const std::vector<Request> sevens = feed_in_pieces(s, n, 7);
  const std::vector<Request> model = line_model(s, n);
  FUZZ_CHECK(whole.size() == bytes.size() && whole.size() == sevens.size() &&
             whole.size() == model.size());
  for (std::size_t i = 0; i < whole.size(); ++i) {
    FUZZ_CHECK(same(whole[i], bytes[i]) && same(whole[i], sevens[i]) && same(whole[i], model[i]));
    const Request& r = whole[i];
    FUZZ_CHECK(!(r.set_az && r.query_az) && !(r.set_el && r.query_el));
    if (r.too_long) FUZZ_CHECK(!r.any_action());
    if (r.set_az) check_set(r.az_deg, false);
    if (r.set_el) check_set(r.el_deg, true);
    check_reply(r, pos);
  }
  return 0;
}
