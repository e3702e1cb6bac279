// Writes the generated seed corpora of the fuzz targets (run at build time by
// tests/fuzz/CMakeLists.txt; nothing generated is committed):
//   make_seeds OUT_DIR SOURCE_DIR [SGP4_VER_TLE] [STAGING_DIR]
// OUT_DIR/<target>/ receives seeds built from real data: the repository's data/ and
// tests/data/elements/ files, Debian python3-sgp4's SGP4-VER.TLE (Vallado's verification
// sets, when given), and the plans `lazo plan` wrote into STAGING_DIR for the reference pass.
// Seeds of targets that read an option byte first carry one ('0' = default options).
#include <fmt/format.h>

#include <cmath>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "lazo/base/crc32.hpp"
#include "lazo/elements/tle.hpp"
#include "lazo/host/io/elements_io.hpp"
#include "lazo/host/io/ephemeris.hpp"
#include "lazo/host/io/errors.hpp"
#include "lazo/link/link.hpp"
#include "lazo/sky/precession.hpp"

namespace fs = std::filesystem;
using namespace lazo;

namespace {

fs::path g_out;
int g_count = 0;

std::string read_file(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

void seed(const std::string& target, const std::string& name, const std::string& bytes) {
  const fs::path dir = g_out / target;
  fs::create_directories(dir);
  std::ofstream(dir / name, std::ios::binary) << bytes;
  ++g_count;
}

// Pairs of "1 ..." / "2 ..." lines (with the name line before them when there is one).
std::vector<std::string> tle_chunks(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  std::vector<std::string> out;
  for (std::size_t i = 0; i + 1 < lines.size(); ++i) {
    if (lines[i].rfind("1 ", 0) == 0 && lines[i + 1].rfind("2 ", 0) == 0) {
      std::string chunk;
      if (i > 0 && lines[i - 1].rfind("2 ", 0) != 0 && lines[i - 1].rfind("1 ", 0) != 0 &&
          lines[i - 1].rfind("#", 0) != 0)
        chunk = lines[i - 1] + "\n";
      out.push_back(chunk + lines[i] + "\n" + lines[i + 1] + "\n");
      ++i;
    }
  }
  return out;
}

void element_seeds(const std::string& tag, const std::string& text, bool trailing) {
  const std::string opt = trailing ? "2" : "0";
  seed("tle", tag + "_all.tle", opt + text);
  seed("elements", tag + "_all.tle", opt + text);
  const std::vector<std::string> chunks = tle_chunks(text);
  std::vector<ElementSet> sets;
  for (std::size_t i = 0; i < chunks.size(); ++i) {
    seed("tle", fmt::format("{}_{:03}.tle", tag, i), opt + chunks[i]);
    host::ReadOptions ro;
    ro.allow_trailing_text = trailing;
    try {
      for (const ElementSet& e : host::parse_tle_text(chunks[i], tag, ro)) sets.push_back(e);
    } catch (const host::InputError&) {
      // a deliberately broken verification set: it stays a TLE seed only
    }
    // decimal fields (inclination, RAAN, mean motion, epoch day) and their column text
    std::istringstream in(chunks[i]);
    for (std::string l; std::getline(in, l);) {
      if (l.size() < 63) continue;
      if (l[0] == '2') {
        seed("decimal", fmt::format("{}_{:03}_incl", tag, i), std::string(1, ' ') + l.substr(8, 8));
        seed("decimal", fmt::format("{}_{:03}_mm", tag, i), std::string(1, ' ') + l.substr(52, 11));
        seed("decimal", fmt::format("{}_{:03}_ecc", tag, i),
             std::string(1, static_cast<char>(32 - 7)) + l.substr(26, 7));
      } else if (l[0] == '1') {
        seed("decimal", fmt::format("{}_{:03}_day", tag, i),
             std::string(1, ' ') + l.substr(20, 12));
        seed("decimal", fmt::format("{}_{:03}_ndot", tag, i),
             std::string(1, ' ') + l.substr(33, 10));
      }
    }
  }
  for (std::size_t i = 0; i < sets.size(); ++i) {
    const std::span<const ElementSet> one(&sets[i], 1);
    seed("omm_csv", fmt::format("{}_{:03}.csv", tag, i), host::format_omm_csv(one));
    seed("omm_json", fmt::format("{}_{:03}.json", tag, i), host::format_omm_json(one));
    seed("omm_xml", fmt::format("{}_{:03}.xml", tag, i), host::format_omm_xml(one));
    char iso[kIsoBufferSize];
    for (int digits : {0, 3, 6}) {
      const std::size_t n = format_iso8601(sets[i].epoch, digits, iso, sizeof iso);
      seed("iso8601", fmt::format("{}_{:03}_{}", tag, i, digits), std::string(iso, n));
    }
  }
  if (!sets.empty()) {
    seed("omm_csv", tag + "_all.csv", host::format_omm_csv(sets));
    seed("omm_json", tag + "_all.json", host::format_omm_json(sets));
    seed("omm_xml", tag + "_all.xml", host::format_omm_xml(sets));
    seed("elements", tag + "_all.csv", "0" + host::format_omm_csv(sets));
    seed("elements", tag + "_all.json", "0" + host::format_omm_json(sets));
    seed("elements", tag + "_all.xml", "0" + host::format_omm_xml(sets));
  }
}

// finals2000A rows in IERS's fixed columns (readme.finals2000A), values made up here.
std::string eop_row(int yy, int mm, int dd, double mjd, char flag, double pmx, double pmy,
                    double ut1, bool bulletin_b) {
  std::string s =
      fmt::format("{:02}{:02}{:02} {:8.2f} {} {:9.6f}{:9.6f} {:9.6f}{:9.6f}  {}{:10.7f}{:10.7f}",
                  yy, mm, dd, mjd, flag, pmx, 0.000091, pmy, 0.000071, flag, ut1, 0.0000168);
  s.resize(134, ' ');
  if (bulletin_b)
    s += fmt::format("{:10.6f}{:10.6f}{:11.7f}", pmx + 0.0001, pmy + 0.0001, ut1 + 0.00001);
  return s + "\n";
}

void eop_seeds() {
  std::string a, b;
  for (int d = 0; d < 6; ++d) {
    a += eop_row(22, 8, 20 + d, 59811.0 + d, d < 4 ? 'I' : 'P', 0.2 + 0.01 * d, 0.4 - 0.01 * d,
                 -0.01 - 0.0005 * d, d < 2);
  }
  // across the 2016-12-31 leap second: UT1-UTC jumps by +1 s
  b += eop_row(16, 12, 30, 57752.0, 'I', 0.05, 0.28, -0.4112, true);
  b += eop_row(16, 12, 31, 57753.0, 'I', 0.05, 0.28, -0.4121, true);
  b += eop_row(17, 1, 1, 57754.0, 'I', 0.05, 0.28, 0.5870, true);
  b += eop_row(17, 1, 2, 57755.0, 'I', 0.05, 0.28, 0.5862, false);
  std::string c = a;
  c.resize(c.size() / 2);  // a row cut in the middle
  seed("eop", "finals_a", a);
  seed("eop", "finals_leap", b);
  seed("eop", "finals_cut", c);
  seed("eop", "finals_crlf", [&] {
    std::string s;
    for (char ch : a) {
      if (ch == '\n') s += '\r';
      s += ch;
    }
    return s;
  }());
}

void plan_seeds(const fs::path& staging) {
  if (staging.empty()) return;
  const std::string native = read_file(staging / "reference.lzp");
  const std::string labosat = read_file(staging / "reference.labosat");
  if (!native.empty()) {
    seed("plan_native", "reference", std::string(1, '\0') + native);
    seed("plan_native", "reference_repair", std::string(1, '\1') + native);
    seed("cli_plan_info", "native_table", std::string(1, '\0') + native);
    seed("cli_plan_info", "native_json", std::string(1, '\2') + native);
  }
  if (labosat.size() >= 68) {
    seed("cli_plan_info", "labosat_table", std::string(1, '\0') + labosat);
    seed("cli_plan_info", "labosat_json", std::string(1, '\2') + labosat);
    seed("cli_plan_info", "labosat_repair", std::string(1, '\5') + labosat);
    // The same plan as upload payloads: reference time, stage 4 (count, start el, culmination),
    // stage 5 (direction "1"/"-1" NUL-padded to 4, start az NUL-padded to 7), then the words.
    const auto u32 = [&](std::size_t off) {
      return static_cast<std::uint32_t>(static_cast<unsigned char>(labosat[off]) << 24 |
                                        static_cast<unsigned char>(labosat[off + 1]) << 16 |
                                        static_cast<unsigned char>(labosat[off + 2]) << 8 |
                                        static_cast<unsigned char>(labosat[off + 3]));
    };
    std::string p(1, '\0');
    p += labosat.substr(8, 4);                                                   // reference time
    p += labosat.substr(12, 4) + labosat.substr(16, 4) + labosat.substr(20, 4);  // stage 4
    std::string dir = std::to_string(static_cast<std::int32_t>(u32(24)));
    std::string az = std::to_string(static_cast<std::int32_t>(u32(28)));
    dir.resize(4, '\0');
    az.resize(7, '\0');
    p += dir + az;
    p += labosat.substr(64, labosat.size() - 68);
    seed("labosat", "reference_payloads", p);
  }
}

// ---- link, board, Easycomm and ephemeris targets ------------------------------------------------
// Records of link_stream.hpp: a valid frame (ctl 0, type, seq, n, payload); an event (ctl 3).
std::string rec_frame(std::uint8_t type, std::uint8_t seq, const std::string& payload) {
  std::string r(1, '\0');
  r += static_cast<char>(type);
  r += static_cast<char>(seq);
  r += static_cast<char>(payload.size());
  return r + payload;
}
std::string rec_event(unsigned a) { return std::string(1, static_cast<char>((a << 2) | 3u)); }
std::string wire_frame(std::uint8_t type, std::uint8_t seq, const std::string& payload) {
  std::uint8_t w[kLinkMaxEncoded];
  const std::size_t m = link_build_frame(
      type, seq, reinterpret_cast<const std::uint8_t*>(payload.data()), payload.size(), w);
  return std::string(1, '\0') + std::string(reinterpret_cast<const char*>(w), m);
}
std::string le32(std::uint32_t v) {
  std::string s(4, '\0');
  for (int i = 0; i < 4; ++i) s[static_cast<std::size_t>(i)] = static_cast<char>(v >> (8 * i));
  return s;
}

// A host session as it goes on the wire: HELLO, STATUS, PLAN_BEGIN, PLAN_DATA..., COMMIT of `plan`.
void link_seeds(const std::string& plan) {
  std::string records, wire;
  std::uint8_t seq = 0;
  auto add = [&](LinkType t, const std::string& p) {
    ++seq;
    records += rec_frame(static_cast<std::uint8_t>(t), seq, p);
    wire += wire_frame(static_cast<std::uint8_t>(t), seq, p);
    // and the board's answer
    const std::string ok(1, '\0');
    records += rec_frame(static_cast<std::uint8_t>(static_cast<std::uint8_t>(t) | kLinkResponseBit),
                         seq, ok + p.substr(0, 4));
    records += rec_event(0);
  };
  add(LinkType::kHello, std::string("\x01\x00\x00\x01\x00\x00", 6));
  add(LinkType::kStatus, "");
  const auto crc = crc32(reinterpret_cast<const std::uint8_t*>(plan.data()), plan.size());
  add(LinkType::kPlanBegin,
      le32(static_cast<std::uint32_t>(plan.size())) + le32(crc) + std::string(1, '\1'));
  for (std::size_t off = 0; off < plan.size() && off < 8 * kLinkPlanChunk; off += kLinkPlanChunk)
    add(LinkType::kPlanData,
        le32(static_cast<std::uint32_t>(off)) + plan.substr(off, kLinkPlanChunk));
  add(LinkType::kPlanCommit, "");
  seed("link", "session_records", "\1" + records);
  seed("link", "session_wire", std::string(1, '\0') + wire);
}

void board_seeds(const std::string& labosat) {
  // fuzz_board_link events: 4 HELLO, 5/6 BEGIN A/B, 7 next DATA, 8 DATA chunk a/16, 9 COMMIT,
  // 10 STATUS, 11 START, 12 ABORT, 13 PARK, 14 TIME_SET, 15 repeat, 0-3 run.
  std::string up = rec_event(4) + rec_event(5);
  for (int i = 0; i < 8; ++i) up += rec_event(7);
  up += rec_event(9) + rec_event(10);
  seed("board_link", "upload_a", up);
  seed("board_link", "upload_a_then_pass",
       up + rec_event(3) + rec_event(10) + rec_event(12) + rec_event(13) + rec_event(2));
  std::string dup = rec_event(4) + rec_event(6) + rec_event(7) + rec_event(15) + rec_event(7) +
                    rec_event(15) + rec_event(9);
  seed("board_link", "upload_b_duplicated", dup);
  std::string reorder = rec_event(4) + rec_event(5) + rec_event(8 + 16) + rec_event(7) +
                        rec_event(8 + 32) + rec_event(7) + rec_event(7) + rec_event(7) +
                        rec_event(9);
  seed("board_link", "upload_a_reordered", reorder);
  seed("board_link", "cut_then_other_plan",
       rec_event(5) + rec_event(7) + rec_event(7) + rec_event(6) + rec_event(7) + rec_event(9) +
           rec_event(11) + rec_event(14 + 16) + rec_event(9));
  // fuzz_board_stream: chunks (control byte: length - 1, run time in the top bits).
  auto chunks = [](const std::string& bytes, unsigned run) {
    std::string out(1, '\0');  // RTC valid
    for (std::size_t i = 0; i < bytes.size(); i += 64) {
      const std::string c = bytes.substr(i, 64);
      out += static_cast<char>((c.size() - 1) | (run << 6));
      out += c;
    }
    return out;
  };
  seed("board_stream", "easycomm",
       chunks("AZ EL \nVE\nAZ10.0 EL5.0\nAZ\nEL\nSA SE\nPARK\nAZ12,5\r\nEL-3.\n", 1));
  // jogs (Hamlib M) run 1.2 s, a one-axis stop, sets outside the mount, RESET.
  seed("board_stream", "easycomm_jog",
       chunks("MR\n", 2) + chunks("MU\n", 2).substr(1) + chunks("SE\n", 2).substr(1) +
           chunks("AZ295 EL100\nEL-5\n", 2).substr(1) + chunks("MD\n", 2).substr(1) +
           chunks("RESET\nAZ EL\n", 1).substr(1));
  seed("board_stream", "easycomm_partial_then_native",
       chunks("AZ12 EL" + wire_frame(static_cast<std::uint8_t>(LinkType::kHello), 1,
                                     std::string("\x01\x00\x00\x01\x00\x00", 6)),
              1));
  std::string native;
  native += wire_frame(static_cast<std::uint8_t>(LinkType::kHello), 1,
                       std::string("\x01\x00\x00\x01\x00\x00", 6));
  native += wire_frame(static_cast<std::uint8_t>(LinkType::kStatus), 2, "");
  native += wire_frame(static_cast<std::uint8_t>(LinkType::kAbort), 3, "");
  native += wire_frame(static_cast<std::uint8_t>(LinkType::kPark), 4, "");
  seed("board_stream", "native", chunks(native, 1));
  // POINT (docs/protocol.md 2.3): a move to the microstep, a second during it, refusals (an
  // elevation above the limit, no axis, a short payload), STATUS with its mount block, ABORT.
  const auto point = [&](std::uint8_t seq, std::uint32_t a0, std::uint32_t a1) {
    return wire_frame(static_cast<std::uint8_t>(LinkType::kPoint), seq, le32(a0) + le32(a1));
  };
  const std::uint32_t none = 0x80000000u;
  std::string pt = point(1, 200'000'000u, 393'750u);
  pt += point(2, static_cast<std::uint32_t>(-45'000'000), none);
  pt += point(3, 10'000'000u, 90'000'001u);
  pt += point(4, none, none);
  pt += wire_frame(static_cast<std::uint8_t>(LinkType::kPoint), 5, le32(1));
  pt += wire_frame(static_cast<std::uint8_t>(LinkType::kStatus), 6, "");
  pt += wire_frame(static_cast<std::uint8_t>(LinkType::kAbort), 7, "");
  seed("board_stream", "native_point", chunks(pt, 2));
  if (labosat.size() >= 68) {
    // A labosat-v1 session (docs/protocol.md section 3): 01, clock, reference, stage 4, stage 5,
    // words.
    const auto u32 = [&](std::size_t off) {
      return static_cast<std::uint32_t>(static_cast<unsigned char>(labosat[off]) << 24 |
                                        static_cast<unsigned char>(labosat[off + 1]) << 16 |
                                        static_cast<unsigned char>(labosat[off + 2]) << 8 |
                                        static_cast<unsigned char>(labosat[off + 3]));
    };
    std::string s(1, '\1');
    const std::uint32_t ref = u32(8);
    const std::uint32_t clock = ref - 600;
    s += static_cast<char>(clock >> 24);
    s += static_cast<char>(clock >> 16);
    s += static_cast<char>(clock >> 8);
    s += static_cast<char>(clock);
    s += labosat.substr(8, 4) + labosat.substr(12, 12);
    std::string dir = std::to_string(static_cast<std::int32_t>(u32(24)));
    std::string az = std::to_string(static_cast<std::int32_t>(u32(28)));
    dir.resize(4, '\0');
    az.resize(7, '\0');
    s += dir + az + labosat.substr(64, labosat.size() - 68);
    seed("board_stream", "labosat_session", chunks(s, 1));
  }
}

void easycomm_seeds() {
  const char* lines[] = {"AZ EL \n", "AZ\nEL\n", "AZ123.4 EL45.6\n",
                         "AZ123,4 EL-0,5 UP000 XXX DN000 XXX\r\n", "SA SE \n", "PARK\nVE\n",
                         "az10 el20\n", "AZ12x EL\n", "AZ1e5\n",
                         // Hamlib's M / R ("MU" "MD" "ML" "MR" "RESET"), azimuths of any turn
                         "MU\nMD\nML\nMR\nRESET\n", "mu mr\nSA\n",
                         "AZ295.0 EL10.0\nAZ-90.0 EL10.0\nAZ725\n"};
  int i = 0;
  for (const char* l : lines)
    seed("easycomm", fmt::format("line_{}", i++), std::string("\7\3") + l);
  seed("easycomm", "long_line", std::string("\0\0", 2) + std::string(120, 'A') + "\nAZ EL\n");
}

// A two-body orbit sampled every step_s (EME2000 taken as inertial), as the test writes them.
StateVector kepler_state(double t_s) {
  const double mu = 398600.4418, a = 6778.0, e = 0.0012;
  const double n = std::sqrt(mu / (a * a * a));
  double ea = n * t_s;
  for (int k = 0; k < 30; ++k) ea -= (ea - e * std::sin(ea) - n * t_s) / (1 - e * std::cos(ea));
  const double c = std::cos(ea), s = std::sin(ea), b = a * std::sqrt(1 - e * e),
               edot = n / (1 - e * c);
  const Mat3 r = mat_mul(rot3(-40.0 * kDegToRad), rot1(-51.64 * kDegToRad));
  return {mul(r, Vec3{a * (c - e), b * s, 0}), mul(r, Vec3{-a * s * edot, b * c * edot, 0})};
}

void ephemeris_seeds() {
  host::Ephemeris e;
  e.source = "seed";
  e.format = "OEM KVN";
  const Instant t0 = Instant::from_unix_s(1'740'571'200);  // 2025-02-26T12:00:00Z
  for (int seg = 0; seg < 2; ++seg) {
    host::EphemerisSegment s;
    s.object_name = "KEPLER";
    s.object_id = "2025-000A";
    s.ref_frame = seg == 0 ? "EME2000" : "TEME";
    s.frame = seg == 0 ? host::EphemerisFrame::kEme2000 : host::EphemerisFrame::kTeme;
    for (int k = 0; k < 12; ++k) {
      const std::int64_t ts = seg * 3600 + k * 60;
      s.t.push_back(t0 + ts * kMicrosPerSecond);
      s.state.push_back(kepler_state(static_cast<double>(ts)));
      s.line.push_back(0);
    }
    e.segments.push_back(s);
  }
  seed("ephemeris", "two_segments.oem", std::string(1, '\0') + host::format_oem_kvn(e));
  seed("ephemeris", "two_segments_kvn.oem", std::string(1, '\1') + host::format_oem_kvn(e));
  seed("ephemeris", "lagrange4.oem",
       std::string(1, static_cast<char>((3u << 2) | 1u)) + host::format_oem_kvn(e));
  e.segments.pop_back();
  seed("ephemeris", "one.meme", std::string(1, '\0') + host::format_meme(e));
  seed("ephemeris", "one_meme_reader.meme", std::string(1, '\3') + host::format_meme(e));
  std::string x =
      "<?xml version=\"1.0\"?>\n<ndm><oem id=\"CCSDS_OEM_VERS\" "
      "version=\"2.0\"><header></header><body><segment>\n"
      "<metadata><OBJECT_NAME>KEPLER</OBJECT_NAME><OBJECT_ID>2025-000A</"
      "OBJECT_ID><CENTER_NAME>EARTH</CENTER_NAME>"
      "<REF_FRAME>EME2000</REF_FRAME><TIME_SYSTEM>UTC</TIME_SYSTEM></metadata>\n<data>\n";
  for (std::size_t i = 0; i < 6; ++i) {
    char ep[kIsoBufferSize];
    format_iso8601(e.segments[0].t[i], 3, ep, sizeof ep);
    const StateVector& v = e.segments[0].state[i];
    x += fmt::format(
        "<stateVector><EPOCH>{}</EPOCH><X>{:.6f}</X><Y>{:.6f}</Y><Z>{:.6f}</Z><X_DOT>{:.9f}</"
        "X_DOT><Y_DOT>{:.9f}</Y_DOT>"
        "<Z_DOT>{:.9f}</Z_DOT></stateVector>\n",
        ep, v.r_km.x, v.r_km.y, v.r_km.z, v.v_km_s.x, v.v_km_s.y, v.v_km_s.z);
  }
  x += "</data></segment></body></oem></ndm>\n";
  seed("ephemeris", "six.xml", std::string(1, '\0') + x);
  seed("ephemeris", "six_xml_reader.xml", std::string(1, '\2') + x);
}

// fuzz_host_link scripts: the board answering every read with the expected body (record 1).
void host_link_seeds() {
  seed("host_link", "hello", std::string(1, '\0') + "\1\1");
  seed("host_link", "status", std::string(1, '\1') + "\1" + std::string(kLinkStatusBytes, '\0'));
  std::string up(1, '\3');
  up += std::string("\1\0\0\0\0", 5);       // PLAN_BEGIN: resume offset 0
  for (int i = 0; i < 14; ++i) up += "\1";  // PLAN_DATA answers
  up += "\1\2";                             // PLAN_COMMIT, seq 2
  seed("host_link", "upload", up);
  std::string nak = up;
  nak.insert(6, "\2");  // a NAK before the first PLAN_DATA answer
  seed("host_link", "upload_nak", nak);
  std::string sync(1, '\2');
  for (int i = 0; i < 10; ++i) sync += std::string("\1\0\0\0\0", 5);
  seed("host_link", "sync", sync);
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: make_seeds OUT_DIR SOURCE_DIR [SGP4_VER_TLE] [STAGING_DIR]\n");
    return 2;
  }
  g_out = argv[1];
  const fs::path src = argv[2];
  const fs::path sgp4_ver = argc > 3 ? argv[3] : "";
  const fs::path staging = argc > 4 ? argv[4] : "";
  fs::remove_all(g_out);
  element_seeds("reference", read_file(src / "data/reference.tle"), false);
  for (const char* f : {"iss_2022.tle", "arsat2_2022.tle", "synthetic.tle"})
    element_seeds(fs::path(f).stem().string(), read_file(src / "tests/data/elements" / f), false);
  for (const char* f : {"synthetic.csv", "synthetic.json", "synthetic.xml"}) {
    const std::string text = read_file(src / "tests/data/elements" / f);
    const std::string ext = fs::path(f).extension().string().substr(1);
    seed("omm_" + ext, f, text);
    seed("elements", f, "0" + text);
  }
  if (!sgp4_ver.empty() && fs::exists(sgp4_ver)) {
    element_seeds("sgp4ver", read_file(sgp4_ver), true);
  } else {
    std::printf(
        "make_seeds: no SGP4-VER.TLE (python3-sgp4 not installed): TLE seeds from data/ only\n");
  }
  for (const char* f : {"data/lazo.toml", "data/mounts.toml"})
    seed("toml", fs::path(f).filename().string(), read_file(src / f));
  eop_seeds();
  plan_seeds(staging);
  if (!staging.empty()) {
    link_seeds(read_file(staging / "reference.lzp"));
    board_seeds(read_file(staging / "reference.labosat"));
  }
  easycomm_seeds();
  ephemeris_seeds();
  host_link_seeds();
  std::printf("make_seeds: %d seeds in %s\n", g_count, g_out.c_str());
  return 0;
}
