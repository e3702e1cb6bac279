// Truth-ephemeris readers (host ephemeris.hpp): CCSDS OEM in KVN and in NDM/XML, SpaceX MEME,
// and the interpolator on what they accept.
// Input: byte 0 picks the reader (bits 0-1: 0 detection by content, 1 KVN, 2 XML, 3 MEME) and
// the interpolation (bits 2-5: 0 = the format's default, else Hermite / Lagrange with 2..16
// nodes); the rest is the file. Properties of an accepted ephemeris:
//   - every segment has >= 2 states, strictly increasing epochs, finite states; segments do
//     not overlap;
//   - source lines: in KVN and MEME (one state a line) strictly increasing; in XML, where
//     several stateVectors may share a line (whitespace between elements is free), not
//     decreasing, and each is the line (XML line ends: LF, CR LF, CR) holding "<stateVector";
//   - at each state's own epoch the interpolator returns the record exactly, bit for bit;
//     between two epochs it returns a finite state; outside the segments and in the gaps
//     between them it returns nothing;
//   - written as OEM KVN (lazo's writer) and read again: the same epochs to the microsecond and
//     the same states to the printed digits (1e-6 km, 1e-9 km/s).
#include <cmath>
#include <string_view>
#include <vector>

#include "fuzz.hpp"
#include "lazo/host/io/ephemeris.hpp"

using namespace lazo;
using namespace lazo::host;

namespace {

bool finite(const StateVector& s) {
  return std::isfinite(s.r_km.x) && std::isfinite(s.r_km.y) && std::isfinite(s.r_km.z) &&
         std::isfinite(s.v_km_s.x) && std::isfinite(s.v_km_s.y) && std::isfinite(s.v_km_s.z);
}
bool same(const StateVector& a, const StateVector& b) {
  return fuzz::same_bits(a.r_km.x, b.r_km.x) && fuzz::same_bits(a.r_km.y, b.r_km.y) &&
         fuzz::same_bits(a.r_km.z, b.r_km.z) && fuzz::same_bits(a.v_km_s.x, b.v_km_s.x) &&
         fuzz::same_bits(a.v_km_s.y, b.v_km_s.y) && fuzz::same_bits(a.v_km_s.z, b.v_km_s.z);
}
bool near(double a, double b, double tol) { return std::fabs(a - b) <= tol + 1e-15 * std::fabs(a); }

// The lines of an XML text (XML 1.0 section 2.11: LF, CR LF and a lone CR end a line).
std::vector<std::string_view> xml_lines(std::string_view text) {
  std::vector<std::string_view> out;
  std::size_t b = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] != '\n' && text[i] != '\r') continue;
    out.push_back(text.substr(b, i - b));
    if (text[i] == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
    b = i + 1;
  }
  out.push_back(text.substr(b));
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string_view text = fuzz::as_text(data + 1, size - 1);
  Ephemeris e;
  const bool ok = fuzz::accepts([&] {
    switch (data[0] & 3u) {
      case 0: e = parse_ephemeris_text(text, "fuzz"); break;
      case 1: e = parse_oem_kvn(text, "fuzz"); break;
      case 2: e = parse_oem_xml(text, "fuzz"); break;
      default: e = parse_meme(text, "fuzz"); break;
    }
  });
  if (!ok) return 0;
  FUZZ_CHECK(!e.segments.empty());
  const bool xml = e.format == "OEM XML";
  const std::vector<std::string_view> lines = xml_lines(text);
  std::size_t previous_line = 0;
  for (std::size_t k = 0; k < e.segments.size(); ++k) {
    const EphemerisSegment& s = e.segments[k];
    FUZZ_CHECK(s.t.size() >= 2 && s.state.size() == s.t.size() && s.line.size() == s.t.size());
    for (std::size_t i = 0; i < s.t.size(); ++i) {
      FUZZ_CHECK(finite(s.state[i]));
      if (i > 0) FUZZ_CHECK(s.t[i - 1] < s.t[i]);
      FUZZ_CHECK(s.line[i] >= 1 && (xml ? previous_line <= s.line[i] : previous_line < s.line[i]));
      if (xml)
        FUZZ_CHECK(s.line[i] <= lines.size() &&
                   lines[s.line[i] - 1].find("<stateVector") != std::string_view::npos);
      previous_line = s.line[i];
    }
    if (k > 0) FUZZ_CHECK(e.segments[k - 1].t.back() <= s.t.front());
  }
  const unsigned sel = (data[0] >> 2) & 15u;
  std::unique_ptr<EphemerisInterpolator> ip;
  if (sel == 0) {
    ip = std::make_unique<EphemerisInterpolator>(e);
  } else {
    const InterpolationMethod m = (sel & 1u) != 0 ? InterpolationMethod::kHermite
                                                  : InterpolationMethod::kLagrange;
    ip = std::make_unique<EphemerisInterpolator>(e, m, 2 + static_cast<int>(sel % 15u));  // 2..16
  }
  std::size_t probes = 0;
  for (std::size_t k = 0; k < e.segments.size(); ++k) {
    const EphemerisSegment& s = e.segments[k];
    StateVector v{};
    FUZZ_CHECK(!ip->state(e.segments.front().t.front() - 1, &v));
    FUZZ_CHECK(!ip->state(e.segments.back().t.back() + 1, &v));
    if (k > 0 && e.segments[k - 1].t.back() + 1 < s.t.front())
      FUZZ_CHECK(!ip->state(e.segments[k - 1].t.back() + 1, &v));
    for (std::size_t i = 0; i < s.t.size() && probes < 4000; ++i, ++probes) {
      // An epoch shared by two segments (a segment starting where the previous one ends) is
      // answered by the first one.
      const bool shared = i == 0 && k > 0 && e.segments[k - 1].t.back() == s.t.front();
      FUZZ_CHECK(ip->state(s.t[i], &v));
      if (!shared) FUZZ_CHECK(same(v, s.state[i]));
      if (i + 1 < s.t.size() && s.t[i + 1] - s.t[i] > 1) {
        const Instant mid = s.t[i] + (s.t[i + 1] - s.t[i]) / 2;
        FUZZ_CHECK(ip->state(mid, &v));
        if (!finite(v)) {
          std::fprintf(
              stderr,
              "lazo fuzz: interpolation at %lld (segment %zu, after state %zu) is not finite\n",
              static_cast<long long>(mid.utc_us), k, i);
          FUZZ_CHECK(finite(v));
        }
      }
    }
  }
  // lazo's KVN writer, read back.
  Ephemeris w = e;
  for (EphemerisSegment& s : w.segments) {
    s.object_name = "FUZZ";
    s.object_id = "2000-001A";
  }
  Ephemeris back;
  const std::string kvn = format_oem_kvn(w);
  const bool back_ok = fuzz::accepts([&] { back = parse_oem_kvn(kvn, "written"); });
  if (!back_ok)
    std::fprintf(stderr, "lazo fuzz: lazo's KVN of an accepted ephemeris is refused:\n%s\n",
                 kvn.c_str());
  FUZZ_CHECK(back_ok);
  FUZZ_CHECK(back.segments.size() == e.segments.size());
  for (std::size_t k = 0; k < e.segments.size(); ++k) {
    const EphemerisSegment &a = e.segments[k], &b = back.segments[k];
    FUZZ_CHECK(a.t == b.t);
    FUZZ_CHECK(a.frame == b.frame);
    for (std::size_t i = 0; i < a.t.size(); ++i) {
      const StateVector &x = a.state[i], &y = b.state[i];
      FUZZ_CHECK(near(x.r_km.x, y.r_km.x, 5e-7) && near(x.r_km.y, y.r_km.y, 5e-7) &&
                 near(x.r_km.z, y.r_km.z, 5e-7));
      FUZZ_CHECK(near(x.v_km_s.x, y.v_km_s.x, 5e-10) && near(x.v_km_s.y, y.v_km_s.y, 5e-10) &&
                 near(x.v_km_s.z, y.v_km_s.z, 5e-10));
    }
  }
  return 0;
}
