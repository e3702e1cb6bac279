// Times as a user types and reads them: --from defaults to now, relative
// times, --tz / TZ / the config's [defaults] tz with local offsets across a DST change, CSV and
// JSON kept in UTC, and human durations in the tables and in `lazo next`.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "lazo/time/instant.hpp"
#include "tools/cli_runner.hpp"

using lazo::test::run_lazo;

namespace {
const std::string kRef = std::string(LAZO_SOURCE_DIR) + "/data/reference.tle";
const std::string kMadrid = " --station 40.4,-3.7";

std::vector<std::string> lines_of(const std::string& s) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == '\n') out.push_back(cur), cur.clear();
    else cur += c;
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

// The instants of the footer "window A .. B, ...".
std::pair<lazo::Instant, lazo::Instant> window_of(const std::string& out) {
  const auto w = out.rfind("window ");
  EXPECT_NE(w, std::string::npos) << out;
  if (w == std::string::npos) return {};
  const auto dots = out.find(" .. ", w);
  const auto comma = out.find(',', dots);
  const std::string a = out.substr(w + 7, dots - w - 7), b = out.substr(dots + 4, comma - dots - 4);
  const auto ta = lazo::parse_iso8601(a.data(), a.size());
  const auto tb = lazo::parse_iso8601(b.data(), b.size());
  EXPECT_TRUE(ta && tb) << a << " / " << b;
  return {ta ? *ta : lazo::Instant{}, tb ? *tb : lazo::Instant{}};
}

lazo::Instant wall_now() {
  return lazo::Instant{std::chrono::duration_cast<std::chrono::microseconds>(
                           std::chrono::system_clock::now().time_since_epoch())
                           .count()};
}

// An environment variable for one scope (the lazo child inherits it).
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    if (value != nullptr) setenv(name, value, 1);
    else unsetenv(name);
  }
  ~ScopedEnv() {
    if (old_) setenv(name_.c_str(), old_->c_str(), 1);
    else unsetenv(name_.c_str());
  }
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

 private:
  std::string name_;
  std::optional<std::string> old_;
};

// No user config may change what these tests see.
const std::string& empty_config_home() {
  static const std::string d = [] {
    const std::string p = ::testing::TempDir() + "lazo_times_xdg_" + std::to_string(::getpid());
    std::system(("mkdir -p '" + p + "'").c_str());
    return p;
  }();
  return d;
}

// ISS over Madrid the night of 2022-10-30, when CEST (+02:00) ends at 01:00Z.
const std::string kDstNight = "passes --elements " + kRef + " --sat iss" + kMadrid +
                              " --from 2022-10-29T22:00:00Z --hours 8 --allow-old-elements";

}  // namespace

TEST(CliTimes, MadridTableAcrossTheAutumnDstChange) {
  const ScopedEnv xdg("XDG_CONFIG_HOME", empty_config_home().c_str());
  const auto r = run_lazo(kDstNight + " --tz Europe/Madrid");
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto l = lines_of(r.out);
  ASSERT_GE(l.size(), 4u) << r.out;
  EXPECT_NE(l[0].find("aos_local"), std::string::npos) << l[0];
  EXPECT_NE(l[0].find("duration"), std::string::npos) << l[0];
  // Same passes as in UTC: the first before the change in CEST, the next ones after it in CET.
  EXPECT_NE(l[1].find("2022-10-30T02:41:20.894+02:00"), std::string::npos) << l[1];
  EXPECT_NE(l[2].find("2022-10-30T03:16:19.922+01:00"), std::string::npos) << l[2];
  EXPECT_NE(r.out.find("window 2022-10-30T00:00:00+02:00 .. 2022-10-30T07:00:00+01:00"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("times in Europe/Madrid"), std::string::npos) << r.out;
  // The default is UTC, headed so.
  const auto u = run_lazo(kDstNight);
  ASSERT_EQ(u.rc, 0) << u.err;
  EXPECT_NE(u.out.find("aos_utc"), std::string::npos) << u.out;
  EXPECT_NE(u.out.find("2022-10-30T00:41:20.894Z"), std::string::npos) << u.out;
  EXPECT_NE(u.out.find("2022-10-30T02:16:19.922Z"), std::string::npos) << u.out;
  EXPECT_EQ(u.out.find("+0"), std::string::npos) << u.out;
  // TZ=Europe/Madrid with --tz local: the same table.
  {
    const ScopedEnv tz("TZ", "Europe/Madrid");
    const auto loc = run_lazo(kDstNight + " --tz local");
    ASSERT_EQ(loc.rc, 0) << loc.err;
    EXPECT_EQ(loc.out, r.out);
  }
}

TEST(CliTimes, CsvAndJsonStayUtcWhateverTheZone) {
  const ScopedEnv xdg("XDG_CONFIG_HOME", empty_config_home().c_str());
  for (const char* f : {"csv", "json"}) {
    const auto utc = run_lazo(kDstNight + " --format " + f);
    const auto loc = run_lazo(kDstNight + " --format " + f + " --tz Europe/Madrid");
    ASSERT_EQ(utc.rc, 0) << utc.err;
    ASSERT_EQ(loc.rc, 0) << loc.err;
    EXPECT_EQ(loc.out, utc.out) << f;
    EXPECT_NE(utc.out.find("2022-10-30T02:16:19.922Z"), std::string::npos) << utc.out;
  }
  const auto j = nlohmann::json::parse(
      run_lazo(kDstNight + " --format json --tz Europe/Madrid").out);
  EXPECT_TRUE(j[0]["duration_s"].is_number());  // seconds, not "8 min 24 s"
  EXPECT_EQ(j[1]["aos"]["utc"].get<std::string>(), "2022-10-30T02:16:19.922Z");
}

TEST(CliTimes, ConfigDefaultZoneAndTheCommandLineWins) {
  const ScopedEnv xdg("XDG_CONFIG_HOME", empty_config_home().c_str());
  const std::string cfg = ::testing::TempDir() + "lazo_times_" + std::to_string(::getpid()) +
                          ".toml";
  std::ofstream(cfg) << "[defaults]\ntz = \"Europe/Madrid\"\n";
  const auto r = run_lazo(kDstNight + " --config " + cfg);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("2022-10-30T03:16:19.922+01:00"), std::string::npos) << r.out;
  const auto u = run_lazo(kDstNight + " --config " + cfg + " --tz UTC");
  ASSERT_EQ(u.rc, 0) << u.err;
  EXPECT_NE(u.out.find("2022-10-30T02:16:19.922Z"), std::string::npos) << u.out;
  // The default config file ($XDG_CONFIG_HOME/lazo/lazo.toml) is read too, for a command without
  // --config.
  const std::string home = ::testing::TempDir() + "lazo_times_home_" + std::to_string(::getpid());
  std::system(("mkdir -p '" + home + "/lazo'").c_str());
  std::ofstream(home + "/lazo/lazo.toml") << "[defaults]\ntz = \"Asia/Tokyo\"\n";
  {
    const ScopedEnv x("XDG_CONFIG_HOME", home.c_str());
    const auto t = run_lazo("tle " + kRef + " --sat iss --at 2022-08-23T00:00:00Z");
    ASSERT_EQ(t.rc, 0) << t.err;
    EXPECT_NE(t.out.find("age relative to 2022-08-23T09:00:00.000+09:00"), std::string::npos)
        << t.out;
  }
  // An unknown zone in the config is refused with the file and line.
  std::ofstream(cfg) << "\n[defaults]\ntz = \"Europe/Madird\"\n";
  const auto bad = run_lazo(kDstNight + " --config " + cfg);
  EXPECT_EQ(bad.rc, 2);
  EXPECT_NE(bad.err.find(cfg + ":3: defaults.tz: unknown time zone \"Europe/Madird\""),
            std::string::npos)
      << bad.err;
  std::remove(cfg.c_str());
}

TEST(CliTimes, FromDefaultsToNowAndRelativeTimes) {
  const ScopedEnv xdg("XDG_CONFIG_HOME", empty_config_home().c_str());
  const std::string base = "passes --elements " + kRef + " --sat iss" + kMadrid +
                           " --allow-old-elements";
  // No --from: now.
  const lazo::Instant before = wall_now();
  auto r = run_lazo(base + " --hours 2");
  ASSERT_EQ(r.rc, 0) << r.err;
  auto [a, b] = window_of(r.out);
  EXPECT_LE(std::llabs(a - before), 60 * lazo::kMicrosPerSecond) << r.out;
  EXPECT_EQ(b - a, 2 * 3600 * lazo::kMicrosPerSecond);
  // --from now --to now+2h: one "now" per command, so exactly 2 h.
  r = run_lazo(base + " --from now --to now+2h");
  ASSERT_EQ(r.rc, 0) << r.err;
  std::tie(a, b) = window_of(r.out);
  EXPECT_EQ(b - a, 2 * 3600 * lazo::kMicrosPerSecond) << r.out;
  // +1d2h alone is from now.
  r = run_lazo(base + " --from +1d2h --hours 1");
  ASSERT_EQ(r.rc, 0) << r.err;
  std::tie(a, b) = window_of(r.out);
  EXPECT_LE(std::llabs(a - (before + 26 * 3600 * lazo::kMicrosPerSecond)),
            60 * lazo::kMicrosPerSecond)
      << r.out;
  // tomorrow: the next midnight in the output zone.
  r = run_lazo(base + " --from tomorrow --hours 1 --tz Asia/Tokyo");
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("T00:00:00+09:00 .. "), std::string::npos) << r.out;
  std::tie(a, b) = window_of(r.out);
  EXPECT_GT(a, before);
  EXPECT_LE(a - before, lazo::kMicrosPerDay);
  EXPECT_EQ((a.utc_us / lazo::kMicrosPerSecond + 9 * 3600) % 86400, 0) << r.out;
  // look and propagate take --from now by default too.
  const auto look = run_lazo("look --elements " + kRef + " --sat iss" + kMadrid +
                             " --to +1m --step-ms 10000 --allow-old-elements");
  ASSERT_EQ(look.rc, 0) << look.err;
  EXPECT_EQ(lines_of(look.out).size(), 1u + 7u) << look.out;
  const auto prop = run_lazo("propagate --elements " + kRef +
                             " --sat iss --to now+60s --step 30 --allow-old-elements");
  ASSERT_EQ(prop.rc, 0) << prop.err;
  EXPECT_EQ(lines_of(prop.out).size(), 1u + 3u) << prop.out;
}

TEST(CliTimes, ZoneLessAndBadTimesAreRefused) {
  const std::string base = "passes --elements " + kRef + " --sat iss" + kMadrid + " --hours 2";
  auto r = run_lazo(base + " --from 2022-08-22T19:00:00");
  EXPECT_EQ(r.rc, 2);
  EXPECT_EQ(r.err,
            "lazo: --from: \"2022-08-22T19:00:00\" has no time zone: add Z for UTC or an offset "
            "like +01:00 (\"2022-08-22T19:00:00Z\")\n");
  r = run_lazo(base + " --from 2022-08-22T21:00:00+02:00 --format csv");  // an offset is a zone
  EXPECT_EQ(r.rc, 0) << r.err;
  const auto z = run_lazo(base + " --from 2022-08-22T19:00:00Z --format csv");
  EXPECT_EQ(r.out, z.out);
  r = run_lazo(base + " --from now+2x");
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("--from: bad relative time \"now+2x\""), std::string::npos) << r.err;
  r = run_lazo(base + " --from now --tz Mars/Olympus");
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("--tz: unknown time zone \"Mars/Olympus\""), std::string::npos) << r.err;
}

TEST(CliTimes, HumanDurationsInTheTableAndInNext) {
  const ScopedEnv xdg("XDG_CONFIG_HOME", empty_config_home().c_str());
  const std::string iss = ::testing::TempDir() + "lazo_times_iss_" + std::to_string(::getpid()) +
                          ".tle";
  {
    std::ifstream in(kRef);
    std::ofstream out(iss);
    std::string line;
    for (int k = 0; k < 3 && std::getline(in, line); ++k) out << line << "\n";
  }
  const std::string unsam = " --station -34.587353,-58.520116,25";
  // The reference pass over UNSAM (AOS 19:39:57.5Z, 10 min 26 s above the horizon).
  const auto csv = run_lazo("passes --elements " + kRef + " --sat iss" + unsam +
                            " --from 2022-08-22T19:00:00Z --hours 1 --format csv");
  const auto tab = run_lazo("passes --elements " + kRef + " --sat iss" + unsam +
                            " --from 2022-08-22T19:00:00Z --hours 1");
  ASSERT_EQ(tab.rc, 0) << tab.err;
  const auto rows = lines_of(csv.out);
  ASSERT_EQ(rows.size(), 2u) << csv.out;
  // duration_s is the 10th CSV column; the table shows it as minutes and seconds.
  std::vector<std::string> f;
  std::string cur;
  for (char c : rows[1] + ",") {
    if (c == ',') f.push_back(cur), cur.clear();
    else cur += c;
  }
  const double d = std::stod(f[9]);
  const long s = std::lround(d);
  const std::string want = std::to_string(s / 60) + " min " + std::to_string(s % 60) + " s";
  EXPECT_NE(tab.out.find(want), std::string::npos) << want << "\n" << tab.out;
  const auto next = run_lazo("next --elements " + iss + unsam + " --from 2022-08-22T19:00:00Z");
  ASSERT_EQ(next.rc, 0) << next.err;
  EXPECT_NE(next.out.find("ISS (ZARYA) (25544): AOS in 39 min 58 s, for " + want),
            std::string::npos)
      << next.out;
  std::remove(iss.c_str());
}

// The figures' time axes follow --tz (the plan's axis panels and simulate's error against time):
// --tz UTC draws exactly the default figure, another zone relabels the clock times.
TEST(CliTimes, FigureTimeAxesFollowTz) {
  const std::string dir = ::testing::TempDir() + "lazo_tz_figures_" + std::to_string(::getpid()) +
                          "/";
  std::filesystem::create_directories(dir);
  const std::string plan =
      "plan --elements " + kRef +
      " --sat iss --station -34.587353,-58.520116,25 --pass-at 2022-08-22T19:45:00Z --mount " +
      std::string(LAZO_SOURCE_DIR) + "/data/mounts.toml -o " + dir + "p.lzp --plot ";
  const auto slurp = [](const std::string& p) {
    std::ifstream f(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(f), {});
  };
  for (const auto& [tz, file] :
       std::vector<std::pair<std::string, std::string>>{{"", "plan.png"},
                                                        {" --tz UTC", "plan_utc.png"},
                                                        {" --tz Asia/Tokyo", "plan_tokyo.png"}}) {
    const auto r = run_lazo(plan + dir + file + tz);
    ASSERT_EQ(r.rc, 0) << r.err;
  }
  EXPECT_EQ(slurp(dir + "plan.png"), slurp(dir + "plan_utc.png"));
  EXPECT_NE(slurp(dir + "plan.png"), slurp(dir + "plan_tokyo.png"));
  const std::string sim = "simulate " + dir + "p.lzp --elements " + kRef + " --plot ";
  for (const auto& [tz, file] : std::vector<std::pair<std::string, std::string>>{
           {"", "sim.png"}, {" --tz UTC", "sim_utc.png"}, {" --tz Asia/Tokyo", "sim_tokyo.png"}}) {
    const auto r = run_lazo(sim + dir + file + tz);
    ASSERT_EQ(r.rc, 0) << r.err;
  }
  EXPECT_EQ(slurp(dir + "sim.png"), slurp(dir + "sim_utc.png"));
  EXPECT_NE(slurp(dir + "sim.png"), slurp(dir + "sim_tokyo.png"));
}
