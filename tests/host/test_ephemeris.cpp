// Truth-ephemeris readers and interpolation (lazo/host/io/ephemeris.hpp) on synthetic files the
// test writes from an exact Keplerian orbit: OEM KVN, OEM XML and MEME.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <string_view>
#include <vector>

#include "lazo/host/io/ephemeris.hpp"
#include "lazo/host/io/errors.hpp"
#include "lazo/sky/precession.hpp"

using namespace lazo;
using namespace lazo::host;

namespace {

constexpr double kMu = 398600.4418;

// Two-body state (EME2000 taken as inertial) at t seconds after periapsis passage.
StateVector kepler(double t_s, double a_km = 6778.0, double e = 0.0012, double i_deg = 51.64,
                   double raan_deg = 40.0, double argp_deg = 70.0) {
  const double n = std::sqrt(kMu / (a_km * a_km * a_km));
  const double m = n * t_s;
  double ea = m;
  for (int k = 0; k < 30; ++k) ea -= (ea - e * std::sin(ea) - m) / (1 - e * std::cos(ea));
  const double c = std::cos(ea), s = std::sin(ea);
  const double b = a_km * std::sqrt(1 - e * e);
  const double xp = a_km * (c - e), yp = b * s;
  const double edot = n / (1 - e * c);
  const double vxp = -a_km * s * edot, vyp = b * c * edot;
  const Mat3 r = mat_mul(rot3(-raan_deg * kDegToRad),
                         mat_mul(rot1(-i_deg * kDegToRad), rot3(-argp_deg * kDegToRad)));
  return {mul(r, Vec3{xp, yp, 0}), mul(r, Vec3{vxp, vyp, 0})};
}

Instant t0() {
  const char* s = "2025-02-26T12:00:00Z";
  return *parse_iso8601(s, 20);
}

Ephemeris synthetic(std::int64_t step_s, int count, std::int64_t offset_s = 0) {
  Ephemeris e;
  e.source = "synthetic";
  EphemerisSegment s;
  s.object_name = "KEPLER";
  s.object_id = "2025-000A";
  s.ref_frame = "EME2000";
  for (int k = 0; k < count; ++k) {
    const std::int64_t ts = offset_s + k * step_s;
    s.t.push_back(t0() + ts * kMicrosPerSecond);
    s.state.push_back(kepler(static_cast<double>(ts)));
    s.line.push_back(0);
  }
  e.segments.push_back(s);
  return e;
}

std::string to_xml(const Ephemeris& e) {
  std::string o =
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\r\n<ndm>\r\n <oem id=\"CCSDS_OEM_VERS\" "
      "version=\"2.0\">\r\n  "
      "<header><CREATION_DATE>2025-057T18:18:07.830Z</CREATION_DATE></header>\r\n  "
      "<body><segment>\r\n"
      "   "
      "<metadata><OBJECT_NAME>KEPLER</OBJECT_NAME><OBJECT_ID>2025-000A</"
      "OBJECT_ID><CENTER_NAME>EARTH</CENTER_NAME>"
      "<REF_FRAME>EME2000</REF_FRAME><TIME_SYSTEM>UTC</TIME_SYSTEM></metadata>\r\n   <data>\r\n";
  const EphemerisSegment& s = e.segments.front();
  for (std::size_t i = 0; i < s.t.size(); ++i) {
    const CivilTime c = to_civil(s.t[i]);
    const std::int64_t doy = days_from_civil(c.year, c.month, c.day) -
                             days_from_civil(c.year, 1, 1) + 1;
    char ep[64];
    std::snprintf(ep, sizeof ep, "%04d-%03lldT%02d:%02d:%02d.%03dZ", c.year,
                  static_cast<long long>(doy), c.hour, c.minute, c.second, c.micro / 1000);
    char b[512];
    const StateVector& v = s.state[i];
    std::snprintf(
        b, sizeof b,
        "    <stateVector>\r\n     <EPOCH>%s</EPOCH>\r\n     <X units=\"km\">%.9f</X><Y "
        "units=\"km\">%.9f</Y><Z units=\"km\">%.9f</Z>\r\n"
        "     <X_DOT units=\"km/s\">%.12f</X_DOT><Y_DOT units=\"km/s\">%.12f</Y_DOT><Z_DOT "
        "units=\"km/s\">%.12f</Z_DOT>\r\n    </stateVector>\r\n",
        ep, v.r_km.x, v.r_km.y, v.r_km.z, v.v_km_s.x, v.v_km_s.y, v.v_km_s.z);
    o += b;
  }
  o += "   </data>\r\n  </segment></body>\r\n </oem>\r\n</ndm>\r\n";
  return o;
}

// Every other state held out: interpolate the held-out epochs from the rest; max error (m).
double holdout_error_m(const Ephemeris& full, InterpolationMethod method, int nodes,
                       double* vel_mm_s = nullptr) {
  Ephemeris half = full;
  EphemerisSegment& h = half.segments.front();
  h.t.clear();
  h.state.clear();
  h.line.clear();
  const EphemerisSegment& f = full.segments.front();
  for (std::size_t i = 0; i < f.t.size(); i += 2) {
    h.t.push_back(f.t[i]);
    h.state.push_back(f.state[i]);
    h.line.push_back(0);
  }
  const EphemerisInterpolator ip(half, method, nodes);
  double worst = 0, worst_v = 0;
  for (std::size_t i = 1; i + 1 < f.t.size(); i += 2) {
    StateVector s{};
    EXPECT_TRUE(ip.state(f.t[i], &s));
    worst = std::fmax(worst, norm(s.r_km - f.state[i].r_km) * 1e3);
    worst_v = std::fmax(worst_v, norm(s.v_km_s - f.state[i].v_km_s) * 1e6);
  }
  if (vel_mm_s != nullptr) *vel_mm_s = worst_v;
  return worst;
}

}  // namespace

TEST(ephemeris, OemKvnRoundTripAndExactAtNodes) {
  const Ephemeris src = synthetic(240, 200);
  const std::string text = format_oem_kvn(src);
  const Ephemeris e = parse_ephemeris_text(text, "syn.oem");
  EXPECT_EQ(e.format, "OEM KVN");
  ASSERT_EQ(e.segments.size(), 1u);
  EXPECT_EQ(e.object_name, "KEPLER");
  EXPECT_EQ(e.segments[0].frame, EphemerisFrame::kEme2000);
  ASSERT_EQ(e.state_count(), 200u);
  EXPECT_EQ(e.start(), src.start());
  EXPECT_EQ(e.stop(), src.stop());
  // The numbers printed with 6 decimals: the reader returns them to rounding; the writer of
  // what was read prints the same text again.
  for (std::size_t i = 0; i < 200; ++i)
    EXPECT_LT(norm(e.segments[0].state[i].r_km - src.segments[0].state[i].r_km),
              8.7e-7);  // sqrt(3) x 0.5e-6
  EXPECT_EQ(format_oem_kvn(e), text);
  // At its own epochs the interpolator returns the file's states exactly.
  const EphemerisInterpolator ip(e);
  for (std::size_t i = 0; i < 200; ++i) {
    StateVector s{};
    ASSERT_TRUE(ip.state(e.segments[0].t[i], &s));
    EXPECT_EQ(s.r_km.x, e.segments[0].state[i].r_km.x);
    EXPECT_EQ(s.r_km.y, e.segments[0].state[i].r_km.y);
    EXPECT_EQ(s.r_km.z, e.segments[0].state[i].r_km.z);
    EXPECT_EQ(s.v_km_s.z, e.segments[0].state[i].v_km_s.z);
  }
  StateVector s{};
  EXPECT_FALSE(ip.state(e.start() - 1, &s));
  EXPECT_FALSE(ip.state(e.stop() + 1, &s));
  EXPECT_TRUE(ip.state(e.stop(), &s));
}

TEST(ephemeris, OemXmlAndMemeRead) {
  const Ephemeris src = synthetic(60, 50);
  const Ephemeris x = parse_ephemeris_text(to_xml(src), "syn.xml");
  EXPECT_EQ(x.format, "OEM XML");
  ASSERT_EQ(x.state_count(), 50u);
  EXPECT_EQ(x.segments[0].ref_frame, "EME2000");
  EXPECT_EQ(x.segments[0].line[1], 13u);  // CRLF lines counted, 5 lines per stateVector
  for (std::size_t i = 0; i < 50; ++i) {
    EXPECT_EQ(x.segments[0].t[i], src.segments[0].t[i]);
    EXPECT_LT(norm(x.segments[0].state[i].r_km - src.segments[0].state[i].r_km), 1e-9);
  }
  const Ephemeris m = parse_ephemeris_text(format_meme(src), "syn.meme");
  EXPECT_EQ(m.format, "MEME");
  ASSERT_EQ(m.state_count(), 50u);
  EXPECT_EQ(m.segments[0].frame, EphemerisFrame::kEme2000);
  EXPECT_EQ(m.segments[0].line[1], 9u);  // 4 header lines, 4 lines per record
  for (std::size_t i = 0; i < 50; ++i) {
    EXPECT_EQ(m.segments[0].t[i], src.segments[0].t[i]);
    EXPECT_LT(norm(m.segments[0].state[i].r_km - src.segments[0].state[i].r_km), 1e-10);
  }
}

TEST(ephemeris, HermiteMidpointsOfAKeplerOrbit) {
  // Exact two-body states every 120 s / 30 s; hold out every other one (spacing 240 s / 60 s,
  // the ISS OEM's and the Starlink MEME's) and interpolate them from the rest.
  const Ephemeris iss_like = synthetic(120, 400);
  const Ephemeris meme_like = synthetic(30, 400);
  for (int nodes : {2, 4, 6, 8}) {
    double dv = 0;
    const double e240 = holdout_error_m(iss_like, InterpolationMethod::kHermite, nodes, &dv);
    const double e60 = holdout_error_m(meme_like, InterpolationMethod::kHermite, nodes);
    std::printf(
        "  Hermite %d nodes (degree %d): 240 s spacing max %.3g m (velocity %.3g mm/s), 60 s "
        "spacing max %.3g m\n",
        nodes, 2 * nodes - 1, e240, dv, e60);
    if (nodes >= 6) {
      EXPECT_LT(e240, 0.01);
      EXPECT_LT(e60, 0.001);
    }
    if (nodes == 2) {
      EXPECT_GT(e240, 1.0);  // the measurement can see a poor interpolation
    }
  }
  for (int nodes : {4, 8, 10}) {
    double dv = 0;
    const double e60 = holdout_error_m(meme_like, InterpolationMethod::kLagrange, nodes, &dv);
    std::printf("  Lagrange %d nodes (degree %d): 60 s spacing max %.3g m (velocity %.3g mm/s)\n",
                nodes, nodes - 1, e60, dv);
    if (nodes >= 8) {
      EXPECT_LT(e60, 0.01);
    }
  }
}

// Acceptance: each reader, with its format's default interpolation, returns the file's
// positions exactly at the file's own epochs and the true position to <= 1 m at the midpoints
// between them, at the real files' spacing (ISS OEM 4 min, Starlink MEME 60 s). Truth is the
// exact two-body orbit the files were written from (printed to 1 mm or finer).
TEST(ephemeris, ReadersExactAtOwnEpochsAndWithinAMetreAtMidpoints) {
  struct Case {
    const char* name;
    std::int64_t step_s;
    std::string text;
    InterpolationMethod method;
  };
  const Ephemeris oem = synthetic(240, 60), meme = synthetic(60, 240);
  const Case cases[] = {{"OEM KVN", 240, format_oem_kvn(oem), InterpolationMethod::kHermite},
                        {"OEM XML", 240, to_xml(oem), InterpolationMethod::kHermite},
                        {"MEME", 60, format_meme(meme), InterpolationMethod::kLagrange}};
  for (const Case& c : cases) {
    const Ephemeris e = parse_ephemeris_text(c.text, "syn");
    ASSERT_EQ(e.format, c.name);
    const EphemerisInterpolator ip(e);
    EXPECT_EQ(ip.method(), c.method) << c.name;
    const EphemerisSegment& seg = e.segments.front();
    for (std::size_t i = 0; i < seg.t.size(); ++i) {
      StateVector s{};
      ASSERT_TRUE(ip.state(seg.t[i], &s));
      EXPECT_EQ(s.r_km.x, seg.state[i].r_km.x) << c.name << " state " << i;
      EXPECT_EQ(s.r_km.y, seg.state[i].r_km.y) << c.name << " state " << i;
      EXPECT_EQ(s.r_km.z, seg.state[i].r_km.z) << c.name << " state " << i;
    }
    double worst_m = 0;
    for (std::size_t i = 0; i + 1 < seg.t.size(); ++i) {
      const std::int64_t mid_s = static_cast<std::int64_t>(i) * c.step_s + c.step_s / 2;
      StateVector s{};
      ASSERT_TRUE(ip.state(t0() + mid_s * kMicrosPerSecond, &s));
      worst_m = std::fmax(worst_m, norm(s.r_km - kepler(static_cast<double>(mid_s)).r_km) * 1e3);
    }
    std::printf("  %s at %lld s: exact at its %zu epochs, midpoints max %.2e m from the orbit\n",
                c.name, static_cast<long long>(c.step_s), seg.t.size(), worst_m);
    EXPECT_LE(worst_m, 1.0) << c.name;
  }
}

TEST(ephemeris, TemeIsTheRotatedState) {
  const Ephemeris e = parse_ephemeris_text(format_oem_kvn(synthetic(240, 20)), "syn.oem");
  const EphemerisInterpolator ip(e);
  const Instant t = e.start() + 1000 * kMicrosPerSecond + 123456;
  StateVector j{}, te{};
  ASSERT_TRUE(ip.state(t, &j));
  ASSERT_TRUE(ip.state_teme(t, &te));
  const StateVector back = teme_to_j2000(teme_to_j2000_matrix(t), te);
  EXPECT_LT(norm(back.r_km - j.r_km), 1e-9);
  // 25 years of precession: TEME and J2000 differ by ~0.35 deg, ~40 km at this radius.
  EXPECT_GT(norm(te.r_km - j.r_km), 30.0);
}

TEST(ephemeris, ErrorsNameFileAndLine) {
  const std::string good = format_oem_kvn(synthetic(240, 5));
  auto msg = [](const std::string& text) {
    try {
      parse_ephemeris_text(text, "f.oem");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  std::string bad = good;
  bad.replace(bad.find("REF_FRAME = EME2000"), 19, "REF_FRAME = ITRF");
  EXPECT_NE(msg(bad).find("f.oem:9: REF_FRAME ITRF is not supported"), std::string::npos)
      << msg(bad);
  bad = good;
  bad.replace(bad.find("TIME_SYSTEM = UTC"), 17, "TIME_SYSTEM = TAI");
  EXPECT_NE(msg(bad).find("only UTC"), std::string::npos) << msg(bad);
  bad = good;
  const std::size_t p = bad.rfind(' ');
  bad.replace(p + 1, 3, "x.y");
  EXPECT_NE(msg(bad).find("f.oem:19: Z_DOT: expected a number"), std::string::npos) << msg(bad);
  EXPECT_NE(msg("hello\n").find("not an ephemeris"), std::string::npos);
  // Out of order epochs.
  Ephemeris e = synthetic(240, 5);
  std::swap(e.segments[0].t[2], e.segments[0].t[3]);
  EXPECT_NE(msg(format_oem_kvn(e)).find("f.oem:18: epoch"), std::string::npos)
      << msg(format_oem_kvn(e));
  EXPECT_THROW(read_ephemeris("/nonexistent/x.oem"), InputError);
}

// The source line of an XML state is the line its <stateVector> starts on, with XML's line ends
// (XML 1.0 section 2.11: CR LF, LF, and a CR alone) and counted in the file's own bytes
// whatever its encoding. Several states may share a line (whitespace between elements is free
// in NDM/XML): they are read, with the line they share.
TEST(ephemeris, XmlSourceLinesFollowXmlLineEndsAndEncodings) {
  const Ephemeris src = synthetic(60, 4);
  const std::string crlf = to_xml(src);  // first stateVector on line 8, 5 lines each
  auto replaced = [](std::string s, std::string_view from, std::string_view to) {
    for (std::size_t p = s.find(from); p != std::string::npos; p = s.find(from, p + to.size()))
      s.replace(p, from.size(), to);
    return s;
  };
  auto lines_of = [](const Ephemeris& e) { return e.segments.at(0).line; };
  const std::vector<std::size_t> expected{8, 13, 18, 23};
  EXPECT_EQ(lines_of(parse_ephemeris_text(crlf, "f.xml")), expected);
  // Classic Mac line ends: before, every state was on "line 1".
  EXPECT_EQ(lines_of(parse_ephemeris_text(replaced(crlf, "\r\n", "\r"), "f.xml")), expected);
  // ISO-8859-1, with 300 non-ASCII bytes in a comment line before the data (pugixml parses a
  // UTF-8 copy in which each of them is two bytes).
  std::string latin1 = replaced(crlf, "encoding=\"UTF-8\"", "encoding=\"ISO-8859-1\"");
  latin1.insert(latin1.find("<ndm>"), "<!-- " + std::string(300, '\xe9') + " -->\r\n");
  const Ephemeris l = parse_ephemeris_text(latin1, "f.xml");
  EXPECT_EQ(lines_of(l), (std::vector<std::size_t>{9, 14, 19, 24}));
  EXPECT_EQ(l.segments[0].t, src.segments[0].t);
  // UTF-16 (pugixml would convert it and give offsets in the converted copy): refused.
  std::string utf16;
  for (const char c : crlf) utf16 += std::string{c, '\0'};
  try {
    parse_ephemeris_text(utf16, "f.xml");
    ADD_FAILURE() << "UTF-16 accepted";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "f.xml: XML in UTF-16: lazo reads OEM XML in UTF-8 (or ASCII) or ISO-8859-1");
  }
  // All on one line: read, every state on line 1; an error names the line and the epoch.
  const std::string one_line = replaced(crlf, "\r\n", "");
  EXPECT_EQ(lines_of(parse_ephemeris_text(one_line, "f.xml")), (std::vector<std::size_t>(4, 1)));
  Ephemeris swapped = src;
  std::swap(swapped.segments[0].t[1], swapped.segments[0].t[2]);
  try {
    parse_ephemeris_text(replaced(to_xml(swapped), "\r\n", "\r"), "f.xml");
    ADD_FAILURE() << "epochs out of order accepted";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "f.xml:18: epoch 2025-02-26T12:01:00.000Z is not after the previous state's");
  }
  try {
    parse_ephemeris_text(replaced(to_xml(swapped), "\r\n", ""), "f.xml");
    ADD_FAILURE() << "epochs out of order accepted";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "f.xml:1: epoch 2025-02-26T12:01:00.000Z is not after the previous state's");
  }
}

// Decoder audit: the readers accept epochs of years -200000..200000
// (parse_iso8601), and the interpolator took each node's time minus t as an int64 difference,
// which overflows for a segment spanning more than 292,000 years (undefined behaviour, UBSan
// "signed integer overflow" in EphemerisInterpolator::state). Such differences are now taken
// in doubles; the state is finite, and at a node's own epoch still the record exactly.
TEST(ephemeris, InterpolatorOnASegmentSpanningMoreThanInt64Microseconds) {
  std::string text = format_oem_kvn(synthetic(240, 2));
  const std::string_view a = "2025-02-26T12:00:00.000", b = "2025-02-26T12:04:00.000";
  ASSERT_NE(text.find(a), std::string::npos) << text;
  ASSERT_NE(text.find(b), std::string::npos) << text;
  for (std::size_t at = text.find(a); at != std::string::npos; at = text.find(a))
    text.replace(at, a.size(), "-199999-01-01T00:00:00.000");
  for (std::size_t at = text.find(b); at != std::string::npos; at = text.find(b))
    text.replace(at, b.size(), "+199999-01-01T00:00:00.000");
  const Ephemeris e = parse_ephemeris_text(text, "wide.oem");
  ASSERT_EQ(e.segments.size(), 1u);
  const EphemerisSegment& s = e.segments.front();
  ASSERT_EQ(s.t.size(), 2u);
  ASSERT_LT(s.t[0].utc_us, -6'000'000'000'000'000'000);
  ASSERT_GT(s.t[1].utc_us, 6'000'000'000'000'000'000);
  for (InterpolationMethod m : {InterpolationMethod::kHermite, InterpolationMethod::kLagrange}) {
    const EphemerisInterpolator ip(e, m, 2);
    // t near either end: the far node is more than INT64_MAX microseconds away
    for (const Instant t : {s.t[1] - kMicrosPerDay, s.t[0] + kMicrosPerDay, Instant{0}}) {
      StateVector out{};
      ASSERT_TRUE(ip.state(t, &out));
      EXPECT_TRUE(std::isfinite(out.r_km.x) && std::isfinite(out.r_km.y) &&
                  std::isfinite(out.r_km.z));
      EXPECT_TRUE(std::isfinite(out.v_km_s.x) && std::isfinite(out.v_km_s.y) &&
                  std::isfinite(out.v_km_s.z));
    }
    StateVector at_node{};
    ASSERT_TRUE(ip.state(s.t[1], &at_node));
    EXPECT_EQ(at_node.r_km.x, s.state[1].r_km.x);
  }
}
