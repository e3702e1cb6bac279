// `lazo plan` and `lazo plan-info` as a user runs them: the reference ISS pass for the
// reference mount in both formats, the decode round trip, and bad input (exit 2, one line, no
// file left behind).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "core/mount/hand_aligned_model.hpp"
#include "lazo/mount/mount.hpp"
#include "tools/cli_runner.hpp"

using lazo::test::count_lines;
using lazo::test::run_lazo;
using lazo::test::slurp;

namespace {
const std::string kSrc = LAZO_SOURCE_DIR;
const std::string kPass = "plan --elements " + kSrc +
                          "/data/reference.tle --sat iss --station -34.587353,-58.520116,25 "
                          "--pass-at 2022-08-22T19:45:00Z --mount " +
                          kSrc + "/data/mounts.toml --dut1 -0.0214";

std::string tmp(const std::string& name) {
  return ::testing::TempDir() + "cli_plan_" + std::to_string(::getpid()) + "_" + name;
}

bool exists(const std::string& p) { return std::filesystem::exists(p); }

// No "<out>.tmp.*" left next to the output.
bool no_temp_left(const std::string& out) {
  const std::filesystem::path p(out);
  for (const auto& e : std::filesystem::directory_iterator(p.parent_path()))
    if (e.path().filename().string().rfind(p.filename().string() + ".tmp.", 0) == 0) return false;
  return true;
}
}  // namespace

TEST(CliPlan, NativeReferencePassAndRoundTrip) {
  const std::string out = tmp("iss.lzp"), csv = tmp("iss_kf.csv");
  const auto r = run_lazo(kPass + " -o " + out + " --csv " + csv);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("ISS (ZARYA) (25544)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("keyholes    0"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("emission    1 window(s)"), std::string::npos) << r.out;
  const std::string bytes = slurp(out);
  ASSERT_GT(bytes.size(), 298u);
  EXPECT_EQ(bytes.substr(0, 4), "\x89LZP");
  EXPECT_LT(bytes.size(), 2048u);  // a handful of keyframes
  EXPECT_TRUE(no_temp_left(out));
  // CSV: a header and one line per keyframe.
  const std::string c = slurp(csv);
  EXPECT_EQ(c.substr(0, c.find('\n')),
            "t_us,utc,pos0_usteps,pos1_usteps,rate0_usteps_s,rate1_usteps_s,axis0_deg,axis1_deg");
  const int keyframes = count_lines(c) - 1;
  EXPECT_GE(keyframes, 5);
  EXPECT_LE(keyframes, 100);

  const auto info = run_lazo("plan-info " + out + " --format json");
  ASSERT_EQ(info.rc, 0) << info.err;
  const auto j = nlohmann::json::parse(info.out);
  EXPECT_EQ(j["format"], "lazo");
  EXPECT_EQ(j["bytes"].get<std::size_t>(), bytes.size());
  EXPECT_EQ(j["norad"], 25544);
  EXPECT_EQ(j["keyframes"].get<int>(), keyframes);
  EXPECT_EQ(j["mount"]["type"], "az-el");
  EXPECT_EQ(j["mount"]["axes"][1]["min_deg"].get<double>(), 0.0);
  EXPECT_EQ(j["mount"]["axes"][1]["max_deg"].get<double>(), 90.0);
  EXPECT_DOUBLE_EQ(j["mount"]["axes"][0]["microsteps_per_rev"].get<double>(), 6400.0);
  EXPECT_NEAR(j["dut1_s"].get<double>(), -0.0214, 1e-12);
  EXPECT_NEAR(j["mount"]["axes"][1]["plan_max_deg"].get<double>(), 28.5, 0.2);
  EXPECT_LE(j["mount"]["axes"][0]["plan_max_rate_deg_s"].get<double>(), 30.0);
  EXPECT_GT(j["duration_s"].get<double>(), 600.0);
  EXPECT_EQ(j["emission_windows"].size(), 1u);
  const auto table = run_lazo("plan-info " + out);
  ASSERT_EQ(table.rc, 0) << table.err;
  EXPECT_NE(table.out.find("lazo native v2"), std::string::npos);
  std::remove(out.c_str());
  std::remove(csv.c_str());
}

TEST(CliPlan, LabosatReferencePassAndRoundTrip) {
  const std::string out = tmp("iss.lbs"), csv = tmp("iss_words.csv");
  const auto r = run_lazo(kPass + " --format labosat-v1 --dt-ms 1000 -o " + out + " --csv " + csv);
  ASSERT_EQ(r.rc, 0) << r.err;
  const std::string bytes = slurp(out);
  ASSERT_GE(bytes.size(), 68u);
  EXPECT_EQ(bytes.substr(0, 8), "LABOSAT1");
  EXPECT_EQ((bytes.size() - 68) % 4, 0u);
  const std::size_t words = (bytes.size() - 68) / 4;
  // One word per 1 s sample with at least one step: ~625 s of pass.
  EXPECT_GT(words, 550u);
  EXPECT_LT(words, 630u);
  const std::string c = slurp(csv);
  EXPECT_EQ(c.rfind("# labosat-v1 reference_time_s=1661197", 0), 0u) << c.substr(0, 200);
  EXPECT_NE(c.find("\nt_ms,az_steps,el_steps\n"), std::string::npos);
  EXPECT_EQ(count_lines(c), static_cast<int>(words) + 2);

  const auto info = run_lazo("plan-info " + out + " --format json");
  ASSERT_EQ(info.rc, 0) << info.err;
  const auto j = nlohmann::json::parse(info.out);
  EXPECT_EQ(j["format"], "labosat-v1");
  EXPECT_EQ(j["word_count"].get<std::size_t>(), words);
  EXPECT_EQ(j["az_direction"], 1);                                    // NW -> N -> E: clockwise
  EXPECT_NEAR(j["start_az_deg"].get<double>(), 336.35 - 360.0, 0.1);  // mapped to -180..180
  EXPECT_EQ(j["start_el_steps"], 0);
  EXPECT_NEAR(j["max_el_deg"].get<double>(), 28.55, 0.06);
  EXPECT_NEAR(j["end_az_deg"].get<double>(), 122.05, 0.1);
  EXPECT_NEAR(j["end_el_deg"].get<double>(), 0.0, 0.06);
  EXPECT_LE(j["max_az_steps_per_word"].get<int>(), 15);
  EXPECT_DOUBLE_EQ(j["az_deg_per_step"].get<double>(), 0.05625);
  // Culmination near TCA (19:45:07.9).
  EXPECT_NEAR(j["reference_time_s"].get<double>() + j["culmination_ms"].get<double>() / 1000.0,
              1661197507.9, 1.1);

  // A coarser resolution and a start elevation.
  const auto r2 = run_lazo(kPass +
                           " --format labosat-v1 --dt-ms 200 --res-az-deg 0.1125 --res-el-deg "
                           "0.1125 --start-el-deg 10 -o " +
                           out);
  ASSERT_EQ(r2.rc, 0) << r2.err;
  const auto j2 = nlohmann::json::parse(run_lazo("plan-info " + out + " --format json").out);
  EXPECT_NEAR(j2["start_el_deg"].get<double>(), 10.0, 0.12);
  EXPECT_EQ(j2["dt_ms"], 200);
  std::remove(out.c_str());
  std::remove(csv.c_str());
}

TEST(CliPlan, DamagedFileIsRefused) {
  const std::string out = tmp("dmg.lbs");
  ASSERT_EQ(run_lazo(kPass + " --format labosat-v1 -o " + out).rc, 0);
  std::string b = slurp(out);
  b[100] = static_cast<char>(b[100] ^ 0x10);
  const std::string bad = lazo::test::write_temp("dmg2.lbs", b);
  const auto r = run_lazo("plan-info " + bad);
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("CRC-32 mismatch"), std::string::npos) << r.err;
  const std::string junk = lazo::test::write_temp("junk.bin", "hello world, not a plan");
  const auto r2 = run_lazo("plan-info " + junk);
  EXPECT_EQ(r2.rc, 2);
  EXPECT_EQ(count_lines(r2.err), 1);
  std::remove(out.c_str());
  std::remove(bad.c_str());
  std::remove(junk.c_str());
}

TEST(CliPlan, BadInputExitsTwoWithOneLineAndNoFile) {
  const std::string out = tmp("bad.out");
  const std::string mount_bad = lazo::test::write_temp(
      "bad_mount.toml", "[mount.m]\ntype = \"az-el\"\naz = { max_rate_deg_s = 0 }\nel = {}\n");
  const std::string base = "plan --elements " + kSrc +
                           "/data/reference.tle --sat iss --station -34.587353,-58.520116,25 ";
  const std::string ref_mount = " --mount " + kSrc + "/data/mounts.toml";
  const struct {
    std::string args;
    std::string needle;
  } cases[] = {
      {base + "--pass-at 2022-08-22T19:45:00Z --mount " + mount_bad,
       "bad_mount.toml:3: mount.m.az.max_rate_deg_s"},
      {base + "--pass-at 2022-08-22T19:30:00Z --from 2022-08-22T19:00:00Z" + ref_mount,
       "--from goes with --next"},
      {base + "--pass-at 2022-08-22T19:45:00Z" + ref_mount + " --plot " + out + ".txt",
       ".png, .svg or .pdf"},
      {base + "--pass-at 2022-08-22T19:45:00Z" + ref_mount + " --format labosat-v1 --plot " + out +
           ".png",
       "--plot goes with --format lazo"},
      {base + "--pass-at 2022-08-22T19:45:00Z --next" + ref_mount, "exactly one of --pass-at"},
      {base + "--pass-at 2022-08-22T19:45:00Z --mount nosuch --config " + kSrc + "/data/lazo.toml",
       "unknown mount \"nosuch\""},
      {base + "--pass-at 2022-08-22T19:45:00Z" + ref_mount + " --format labosat-v1 --dt-ms 30000",
       "max 15"},
      {base + "--pass-at 2022-08-22T19:45:00Z" + ref_mount + " --start-el-deg 40",
       "above the pass's maximum elevation"},
      {base + "--pass-at 2022-08-22T19:45:00Z" + ref_mount + " --res-az-deg 0.1",
       "apply to --format labosat-v1"},
      {base + "--pass-at 2022-08-22T19:45:00Z" + ref_mount +
           " --dt-ms 100 --max-interp-error-deg 0.1",
       "only one of"},
      {base + "--pass-at someday" + ref_mount, "--pass-at"},
  };
  for (const auto& c : cases) {
    const auto r = run_lazo(c.args + " -o " + out);
    EXPECT_EQ(r.rc, 2) << c.args << "\n" << r.err;
    EXPECT_EQ(count_lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find(c.needle), std::string::npos) << r.err;
    EXPECT_FALSE(exists(out)) << c.args;
    EXPECT_TRUE(no_temp_left(out)) << c.args;
  }
  // An existing output is left untouched by a failing run.
  lazo::test::write_temp("keep.out", "old");
  const std::string keep = ::testing::TempDir() + std::to_string(::getpid()) + "_keep.out";
  const auto r = run_lazo(base + "--pass-at 2022-08-22T19:45:00Z" + ref_mount +
                          " --format labosat-v1 --dt-ms 30000 -o " + keep);
  EXPECT_EQ(r.rc, 2);
  EXPECT_EQ(slurp(keep), "old");
  std::remove(keep.c_str());
  std::remove(mount_bad.c_str());
}

TEST(CliPlan, FixedStepAndNextPass) {
  const std::string out = tmp("fixed.lzp");
  const auto r = run_lazo(kPass + " --dt-ms 1000 -o " + out);
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto j = nlohmann::json::parse(run_lazo("plan-info " + out + " --format json").out);
  EXPECT_GT(j["keyframes"].get<int>(), 600);
  const auto n = run_lazo("plan --elements " + kSrc +
                          "/data/reference.tle --sat iss --station -34.587353,-58.520116,25 --next "
                          "--from 2022-08-22T19:19:26Z --min-el 10 --mount " +
                          kSrc + "/data/mounts.toml -o " + out);
  ASSERT_EQ(n.rc, 0) << n.err;
  EXPECT_NE(n.out.find("TCA 2022-08-22T19:45:07"), std::string::npos) << n.out;
  std::remove(out.c_str());
}

// --pass-at means the same for `lazo plan` and `lazo budget` (one shared function): the pass in
// progress at T, else the first that rises after T.
TEST(CliPlan, PassAtSameAsBudget) {
  const std::string out = tmp("passat.lzp");
  const std::string common =
      " --elements " + kSrc +
      "/data/reference.tle --sat iss --station -34.587353,-58.520116,25 --dut1 -0.0214";
  for (const char* t : {"2022-08-22T19:19:26Z", "2022-08-22T19:45:00Z"}) {
    const auto p = run_lazo("plan" + common + " --pass-at " + t + " --mount " + kSrc +
                            "/data/mounts.toml -o " + out);
    ASSERT_EQ(p.rc, 0) << p.err;
    EXPECT_NE(p.out.find("TCA 2022-08-22T19:45:07"), std::string::npos) << t << "\n" << p.out;
    const auto b = run_lazo("budget" + common + " --pass-at " + t + " --format json");
    ASSERT_EQ(b.rc, 0) << b.err;
    const auto j = nlohmann::json::parse(b.out);
    EXPECT_EQ(j["pass"]["tca_utc"].get<std::string>().substr(0, 19), "2022-08-22T19:45:07") << t;
  }
  std::remove(out.c_str());
}

namespace {
// PNG: signature, then the IHDR chunk with the width and height (big endian).
bool png_size(const std::string& d, unsigned* w, unsigned* h) {
  static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (d.size() < 24 || std::memcmp(d.data(), sig, 8) != 0 || d.compare(12, 4, "IHDR") != 0)
    return false;
  auto be = [&](std::size_t o) {
    return (static_cast<unsigned>(static_cast<unsigned char>(d[o])) << 24) |
           (static_cast<unsigned>(static_cast<unsigned char>(d[o + 1])) << 16) |
           (static_cast<unsigned>(static_cast<unsigned char>(d[o + 2])) << 8) |
           static_cast<unsigned>(static_cast<unsigned char>(d[o + 3]));
  };
  *w = be(16);
  *h = be(20);
  return true;
}
}  // namespace

TEST(CliPlan, PlotFilesByExtension) {
  const std::string out = tmp("plot.lzp");
  for (const char* ext : {"png", "svg", "pdf"}) {
    const std::string plot = tmp(std::string("pass.") + ext);
    const auto r = run_lazo(kPass + " -o " + out + " --plot " + plot);
    ASSERT_EQ(r.rc, 0) << r.err;
    const std::string d = slurp(plot);
    if (std::string(ext) == "png") {
      unsigned w = 0, h = 0;
      ASSERT_TRUE(png_size(d, &w, &h));
      EXPECT_EQ(w, 1500u);
      EXPECT_EQ(h, 860u);
    } else if (std::string(ext) == "svg") {
      EXPECT_NE(d.find("<svg"), std::string::npos);
      EXPECT_NE(d.find("</svg>"), std::string::npos);
    } else {
      EXPECT_EQ(d.rfind("%PDF-", 0), 0u);
      EXPECT_NE(d.find("%%EOF"), std::string::npos);
    }
    EXPECT_TRUE(no_temp_left(plot));
    std::remove(plot.c_str());
  }
  std::remove(out.c_str());
}

// ---- Emission and the pointing error (--max-emission-error-deg) -------------------------------
namespace {
// Seconds of the day of "YYYY-MM-DDTHH:MM:SS.fffZ".
double day_s(const std::string& iso) {
  return std::stod(iso.substr(11, 2)) * 3600.0 + std::stod(iso.substr(14, 2)) * 60.0 +
         std::stod(iso.substr(17));
}
struct Interval {
  double start_s, end_s;
};
struct PlanSummary {
  std::vector<Interval> keyholes;
  std::vector<double> keyhole_error_deg;
  std::vector<Interval> windows;
  double limit_deg = -1;
  double blocked_s = -1;
};
PlanSummary parse_summary(const std::string& out) {
  PlanSummary s;
  const std::regex kh(
      R"(^  keyhole axis \d[^:]*: (\S+) \.\. (\S+) \([0-9.]+ s\), max error ([0-9.]+) deg)");
  const std::regex win(R"(^  window \d+: (\S+) \.\. (\S+) \()");
  const std::regex lim(
      R"(^  error limit ([0-9.]+) deg[^:]*: ([0-9.]+) s of the track blocked by pointing error)");
  std::istringstream in(out);
  std::string line;
  std::smatch m;
  while (std::getline(in, line)) {
    if (std::regex_search(line, m, kh)) {
      s.keyholes.push_back({day_s(m[1]), day_s(m[2])});
      s.keyhole_error_deg.push_back(std::stod(m[3]));
    } else if (std::regex_search(line, m, win)) {
      s.windows.push_back({day_s(m[1]), day_s(m[2])});
    } else if (std::regex_search(line, m, lim)) {
      s.limit_deg = std::stod(m[1]);
      s.blocked_s = std::stod(m[2]);
    }
  }
  return s;
}
}  // namespace

// A keyhole pass: the reference ISS elements seen from a station 3.5 km off the ground track,
// so that the pass culminates at ~89.5 deg (azimuth rate ~120 deg/s at the top, 30 deg/s
// allowed): the planner cuts the corner. By default (4 microsteps of the coarser axis,
// 0.225 deg for the reference mount) emission is off wherever the replayed beam is farther from
// the target than that, i.e. the windows stop inside the corner cut and resume after it;
// --max-emission-error-deg 180 gives the planner's unlimited behaviour (one window through it).
TEST(CliPlan, KeyholeEmissionStopsWhereTheBeamLeavesTheTrack) {
  const std::string out = tmp("keyhole.lzp");
  const std::string pass = "plan --elements " + kSrc +
                           "/data/reference.tle --sat iss --station -30.17656,-53.60306,0 "
                           "--pass-at 2022-08-22T19:45:00Z --mount " +
                           kSrc + "/data/mounts.toml -o " + out;
  const auto r = run_lazo(pass);
  ASSERT_EQ(r.rc, 0) << r.err;
  const PlanSummary d = parse_summary(r.out);
  ASSERT_EQ(d.keyholes.size(), 1u) << r.out;
  EXPECT_NEAR(d.limit_deg, 4 * 360.0 / 6400.0, 1e-4) << r.out;
  EXPECT_GT(d.keyhole_error_deg[0], 2 * d.limit_deg)
      << r.out;  // the corner cut leaves the track by ~0.8 deg
  EXPECT_GT(d.blocked_s, 0.5) << r.out;
  const Interval k = d.keyholes[0];
  ASSERT_GE(d.windows.size(), 2u) << r.out;
  // Windows on both sides of the cut, a gap inside it, no window spanning it.
  bool before = false, after = false;
  for (std::size_t i = 0; i < d.windows.size(); ++i) {
    const Interval w = d.windows[i];
    EXPECT_FALSE(w.start_s <= k.start_s && w.end_s >= k.end_s) << r.out;
    before = before || (w.start_s < k.start_s && w.end_s > k.start_s - 1e-3 && w.end_s < k.end_s);
    after = after || (w.end_s > k.end_s && w.start_s < k.end_s + 1e-3 && w.start_s > k.start_s);
  }
  EXPECT_TRUE(before && after) << r.out;
  // The file carries the same windows.
  const auto j = nlohmann::json::parse(run_lazo("plan-info " + out + " --format json").out);
  EXPECT_EQ(j["emission_windows"].size(), d.windows.size());

  // No limit: the old behaviour, one window straight through the corner cut.
  const auto r180 = run_lazo(pass + " --max-emission-error-deg 180");
  ASSERT_EQ(r180.rc, 0) << r180.err;
  const PlanSummary u = parse_summary(r180.out);
  ASSERT_EQ(u.windows.size(), 1u) << r180.out;
  ASSERT_EQ(u.keyholes.size(), 1u) << r180.out;
  EXPECT_LT(u.windows[0].start_s, u.keyholes[0].start_s);
  EXPECT_GT(u.windows[0].end_s, u.keyholes[0].end_s);
  EXPECT_EQ(u.blocked_s, 0.0) << r180.out;
  EXPECT_DOUBLE_EQ(u.limit_deg, 180.0);

  // A limit above the cut's error lets the whole cut emit again; bad values are refused.
  const auto wide = run_lazo(pass + " --max-emission-error-deg " +
                             std::to_string(d.keyhole_error_deg[0] + 0.5));
  ASSERT_EQ(wide.rc, 0) << wide.err;
  EXPECT_EQ(parse_summary(wide.out).windows.size(), 1u) << wide.out;
  for (const char* bad : {"0", "-1", "181", "nan"}) {
    const auto b = run_lazo(pass + " --max-emission-error-deg " + bad);
    EXPECT_EQ(b.rc, 2) << bad;
    EXPECT_NE(b.err.find("--max-emission-error-deg"), std::string::npos) << b.err;
  }
  const auto lbs = run_lazo(pass + " --format labosat-v1 --max-emission-error-deg 1");
  EXPECT_EQ(lbs.rc, 2);
  EXPECT_NE(lbs.err.find("goes with --format lazo"), std::string::npos) << lbs.err;
  std::remove(out.c_str());
}

// The mount's pointing model reaches the planner through MountConfig: a plan for a calibrated
// mount differs from the uncalibrated one in both formats, and an empty [mount.X.model] table
// gives the uncalibrated bytes exactly.
TEST(CliPlan, PointingModelOfTheMountChangesThePlanAndAnEmptyOneDoesNot) {
  const std::string mounts = slurp(kSrc + "/data/mounts.toml");
  const std::string cal = tmp("cal.toml"), empty = tmp("empty.toml");
  {
    std::ofstream(cal) << mounts
                       << "\n[mount.labosat.model]\nrms_arcsec = 10\nIA = 1.3\nIE = -0.4\n"
                          "AN = 0.2\nAW = -0.15\nCA = 0.05\nNPAE = 0.03\nTF = 0.02\n";
    std::ofstream(empty) << mounts << "\n[mount.labosat.model]\nrms_arcsec = 10\n";
  }
  const std::string with_mount = kPass.substr(0, kPass.find("--mount "));
  for (const std::string format : {"lazo", "labosat-v1"}) {
    const auto plan = [&](const std::string& mount, const std::string& name) {
      const std::string out = tmp(name + "." + format);
      const auto r = run_lazo(with_mount + "--mount " + mount + " --dut1 -0.0214 --format " +
                              format + " -o " + out);
      EXPECT_EQ(r.rc, 0) << r.err;
      const std::string d = slurp(out);
      std::remove(out.c_str());
      return d;
    };
    const std::string base = plan(kSrc + "/data/mounts.toml", "base");
    ASSERT_FALSE(base.empty());
    EXPECT_TRUE(plan(empty, "empty") == base) << format;
    EXPECT_TRUE(plan(cal, "cal") != base) << format;
  }
  // labosat-v1 carries axis readings: the calibrated plan starts where the model's inverse of
  // the uncalibrated start direction is (both quantised to a step, 0.05625 deg).
  const auto start = [&](const std::string& mount) {
    const std::string out = tmp("start.labosat");
    EXPECT_EQ(run_lazo(with_mount + "--mount " + mount + " --dut1 -0.0214 --format labosat-v1 -o " +
                       out)
                  .rc,
              0);
    const auto j = nlohmann::json::parse(run_lazo("plan-info " + out + " --format json").out);
    std::remove(out.c_str());
    return std::pair{j["start_az_deg"].get<double>(), j["start_el_deg"].get<double>()};
  };
  const auto [az0, el0] = start(kSrc + "/data/mounts.toml");
  const auto [az1, el1] = start(cal);
  lazo::MountConfig m = lazo::reference_mount_config();
  m.model = lazo::test::hand_aligned_model();
  const auto model = lazo::MountModel::create(m, -34.587353);
  ASSERT_TRUE(model.has_value());
  const double a = az0 * lazo::kDegToRad, e = el0 * lazo::kDegToRad;
  const lazo::AxisAngles r = model->inverse(
      lazo::Vec3{std::cos(e) * std::sin(a), std::cos(e) * std::cos(a), std::sin(e)}, 0);
  EXPECT_NEAR(std::remainder(az1 - r.deg[0], 360.0), 0.0, 0.05625 * 1.01) << az0 << " " << az1;
  EXPECT_NEAR(el1, r.deg[1], 0.05625 * 1.01) << el0 << " " << el1;
  EXPECT_GT(std::fabs(std::remainder(az1 - az0, 360.0)), 1.0);  // IA 1.3 deg
  std::remove(cal.c_str());
  std::remove(empty.c_str());
}
