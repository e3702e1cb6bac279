// The acceptance of lazo align on the virtual board: a scripted operator (tmux send-keys on the
// real `lazo align` TUI) sights 12 stars, reading where the truth mount's beam points from the
// board's eyepiece file (docs/board.md "Eyepiece file"), then fits and writes the model; the
// reference ISS pass planned with that model and simulated against the truth mount must stay
// within kMaxPassErrorDeg (the plan without a model: > 1 deg).
//
// The set points are on a grid (0.1 deg over Easycomm, which carries one decimal; the microstep,
// 0.05625 deg, through the board's native link), so a centring by the arrows alone is good to
// half a step per axis. The operator does what an observer does with a coarse mount: parks each
// axis's wire just ahead of the drifting star and marks the moment it crosses (v: the vertical
// wire, h: the horizontal one), which is good to the drift during the key's latency. A star that
// would take over kMaxCrossingWaitS to cross a wire is skipped (n). Needs tmux (skipped without
// it); runs in real time, several minutes a case.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <thread>

#include "board_runner.hpp"
#include "lazo/host/io/mount_config.hpp"
#include "lazo/host/io/pointing_model_io.hpp"
#include "tools/cli_runner.hpp"
#include "tools/rotctld_process.hpp"

namespace fs = std::filesystem;
using lazo::test::BoardProcess;

namespace {

const std::string kSrc = LAZO_SOURCE_DIR;
const char* kTruth = "IA=1.3,IE=-0.4,AN=0.2,AW=-0.15,CA=0.05,NPAE=0.03,TF=0.02";
const std::string kStation = "-34.587353,-58.520116,25";
constexpr double kMaxPassErrorDeg = 0.08;

std::string sh(const std::string& cmd) {
  std::string out;
  if (std::FILE* p = ::popen(cmd.c_str(), "r")) {
    char buf[4096];
    std::size_t n = 0;
    while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
    ::pclose(p);
  }
  return out;
}

double wrap180(double d) {
  d = std::fmod(d + 180.0, 360.0);
  if (d < 0) d += 360.0;
  return d - 180.0;
}

struct Screen {
  std::string text;
  std::string target;
  double az = NAN, el = NAN;      // the target, observed
  double set0 = NAN, set1 = NAN;  // the set point
  bool arrived = false;
  int sightings = -1;
  bool crossed[2] = {false, false};  // the crossing of the axis's wire is marked
};

Screen parse_screen(const std::string& t) {
  Screen s;
  s.text = t;
  std::smatch m;
  if (std::regex_search(t, m, std::regex(R"(target\s+(.+?)\s+mag \S+\s+az (\S+) el (\S+))"))) {
    s.target = m[1];
    s.az = std::stod(m[2]);
    s.el = std::stod(m[3]);
  }
  if (std::regex_search(
          t, m, std::regex(R"(set point\s+axis0 (\S+) axis1 (\S+)\s+read \S+ \S+\s+(\w+))"))) {
    s.set0 = std::stod(m[1]);
    s.set1 = std::stod(m[2]);
    s.arrived = m[3] == "arrived";
  }
  if (std::regex_search(t, m, std::regex(R"(sightings (\d+))"))) s.sightings = std::stoi(m[1]);
  if (std::regex_search(t, m, std::regex(R"(crossings\s+axis0 (\S+).*?axis1 (\S+))"))) {
    s.crossed[0] = m[1] != "-";
    s.crossed[1] = m[2] != "-";
  }
  return s;
}

struct Eyepiece {
  bool ok = false;
  double axis0 = NAN, axis1 = NAN, beam_az = NAN, beam_el = NAN;
};
Eyepiece read_eyepiece(const std::string& path) {
  Eyepiece e;
  const std::string t = lazo::test::slurp(path);
  std::smatch m;
  if (!std::regex_search(
          t, m,
          std::regex(
              R"("axis_deg":\[([-0-9.]+),([-0-9.]+)\].*"beam_az_deg":([-0-9.]+),"beam_el_deg":([-0-9.]+))")))
    return e;
  e.ok = true;
  e.axis0 = std::stod(m[1]);
  e.axis1 = std::stod(m[2]);
  e.beam_az = std::stod(m[3]);
  e.beam_el = std::stod(m[4]);
  return e;
}

class Tmux {
 public:
  explicit Tmux(const std::string& command) : name_("lazo_align_" + std::to_string(::getpid())) {
    sh("tmux new-session -d -s " + name_ + " -x 160 -y 60 '" + command + "; sleep 600'");
  }
  ~Tmux() { sh("tmux kill-session -t " + name_ + " 2>/dev/null"); }
  Tmux(const Tmux&) = delete;
  Tmux& operator=(const Tmux&) = delete;
  [[nodiscard]] Screen screen() const {
    return parse_screen(sh("tmux capture-pane -p -t " + name_));
  }
  void keys(const std::string& k) const { sh("tmux send-keys -t " + name_ + " " + k); }

 private:
  std::string name_;
};

// The target's drift across the parked field, from the places the screen shows (deg/s; the
// first 1.5 s of a target give its rate).
struct Drift {
  std::chrono::steady_clock::time_point t0{};
  double az0 = NAN, el0 = NAN;
  double dt_s = 0, daz = 0, del = 0;
  bool slew_reported = false;
  void see(std::chrono::steady_clock::time_point t, double az, double el) {
    if (std::isnan(az0)) {
      t0 = t;
      az0 = az;
      el0 = el;
      return;
    }
    dt_s = std::chrono::duration<double>(t - t0).count();
    daz = wrap180(az - az0);
    del = el - el0;
  }
  [[nodiscard]] bool rated() const { return dt_s >= 1.5; }
  [[nodiscard]] double rate(int axis) const { return (axis == 0 ? daz : del) / dt_s; }
};
// A target that would take longer than this to cross a wire is skipped.
constexpr double kMaxCrossingWaitS = 60;

// The keys that move an axis by d_deg: Shift+arrow (coarse, ten fine steps) for whole coarse
// steps, then plain arrows (fine: 0.1 deg over Easycomm, one microstep over the native link).
std::string jog_keys(double d_deg, const char* plus, const char* minus, double fine_deg) {
  std::string k;
  const long tenths = std::lround(d_deg / fine_deg);
  const long whole = tenths / 10, rest = tenths % 10;
  for (long i = 0; i < std::labs(whole); ++i) k += std::string(" S-") + (whole > 0 ? plus : minus);
  for (long i = 0; i < std::labs(rest); ++i) k += std::string(" ") + (rest > 0 ? plus : minus);
  return k;
}

// The whole calibration through the board's Easycomm port: Hamlib in lazo's process
// (hamlib:202:PTY), or a `rotctld -m 202` in front of the board (rotctld:HOST:PORT); or
// through its native link (lazo:PTY, POINT).
// The sky of one fixed evening, so that every run sights the same stars (with the wall clock
// the stars of the moment, and the model's quality with them, changed from run to run).
// LAZO_ALIGN_SKY_TIME replaces it for measuring over many skies (docs/align.md "Measured").
const std::string kSkyTime = "2026-12-24T22:15:00Z";
enum class Path { kHamlib, kRotctld, kNative };

std::string sky_time() {
  const char* e = std::getenv("LAZO_ALIGN_SKY_TIME");
  return e != nullptr && *e != 0 ? std::string(e) : kSkyTime;
}

void calibrate(Path path) {
  const bool via_rotctld = path == Path::kRotctld, native = path == Path::kNative;
  const double fine = native ? 0.05625 : 0.1;  // the set-point grid of the path
  const std::string dir = ::testing::TempDir() + "lazo_align_op_" + std::to_string(::getpid()) +
                          (via_rotctld ? "_rotctld"
                           : native    ? "_native"
                                       : "_hamlib");
  fs::create_directories(dir);
  const std::string eye = dir + "/eyepiece.json", mount = dir + "/mount.toml",
                    csv = dir + "/night.csv", plot = dir + "/residuals.png";
  std::ofstream(mount) << lazo::test::slurp(kSrc + "/data/mounts.toml");
  BoardProcess board({"--eeprom", dir + "/ee.bin", "--el-above-switch-steps", "0", "--speed", "4",
                      "--truth-model", kTruth, "--eyepiece-file", eye},
                     "align");
  ASSERT_FALSE(board.endpoint().empty()) << board.output();
  std::optional<lazo::test::Rotctld> daemon;
  if (via_rotctld) {
    daemon.emplace("", 202, board.endpoint());
    ASSERT_TRUE(daemon->up());
  }
  const std::string rotator = via_rotctld ? daemon->spec()
                              : native    ? "lazo:" + board.endpoint()
                                          : "hamlib:202:" + board.endpoint();
  const std::string jog = native ? " --fine-deg 0.05625 --coarse-deg 0.5625" : "";
  const Tmux tui(std::string(LAZO_CLI) + " align --mount " + mount + " --station " + kStation +
                 " --rotator " + rotator + " --save " + csv + " --min-el 10 --max-el 85" +
                 " --sky-time " + sky_time() + jog + " --plot " + plot);
  const auto t0 = std::chrono::steady_clock::now();
  int recorded = 0, rounds = 0, skipped = 0;
  std::string last_target;
  Drift drift;
  while (recorded < 12 && std::chrono::steady_clock::now() - t0 < std::chrono::minutes(20)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    const Screen s = tui.screen();
    if (s.sightings < 0 || s.target.empty()) continue;
    const auto now = std::chrono::steady_clock::now();
    if (s.target != last_target) {
      drift = Drift{};
      last_target = s.target;
    }
    drift.see(now, s.az, s.el);
    if (!s.arrived) continue;
    const Eyepiece e = read_eyepiece(eye);
    // The eyepiece is rewritten once the axes stop: it must be at the set point first.
    if (!e.ok || std::fabs(wrap180(e.axis0 - s.set0)) > 0.04 || std::fabs(e.axis1 - s.set1) > 0.04)
      continue;
    if (!drift.slew_reported) {
      // How far the model's slew landed from the star, before any jog.
      std::printf("slew %2d %-12s beam off by az %+.3f el %+.3f deg\n", recorded + 1,
                  s.target.c_str(), wrap180(s.az - e.beam_az), s.el - e.beam_el);
      drift.slew_reported = true;
    }
    if (!drift.rated()) continue;
    // The target's offset from the beam (what the eyepiece shows), per axis, and how fast it
    // changes (the target's own motion: the beam is parked).
    const double d[2] = {wrap180(s.az - e.beam_az), s.el - e.beam_el};
    const double v[2] = {drift.rate(0), drift.rate(1)};
    std::string k;
    bool too_slow = false;
    for (int a = 0; a < 2; ++a) {
      if (s.crossed[a]) continue;
      // Park the axis's wire just ahead of the target: the offset then shrinks to 0 within one
      // grid step (a jog moves the beam by whole steps of the grid).
      const double ahead = v[a] > 0 ? std::ceil(d[a] / fine - 1e-6)
                                    : std::floor(d[a] / fine + 1e-6);
      const double left = d[a] - ahead * fine;
      if (std::fabs(left) / std::max(std::fabs(v[a]), 1e-9) > kMaxCrossingWaitS) too_slow = true;
      if (ahead != 0)
        k += a == 0 ? jog_keys(ahead * fine, "Right", "Left", fine)
                    : jog_keys(ahead * fine, "Up", "Down", fine);
    }
    ++rounds;
    if (too_slow) {
      // The target moves too slowly along an axis to cross its wire soon (near the meridian the
      // elevation stands still): the next one.
      std::printf("skip    %-12s rate az %+.5f el %+.5f deg/s\n", s.target.c_str(), v[0], v[1]);
      ++skipped;
      tui.keys("n");
      last_target.clear();
      continue;
    }
    if (!k.empty()) {
      tui.keys(k);
      continue;
    }
    // Parked ahead on both axes: mark each crossing at the moment it comes.
    for (int a = 0; a < 2; ++a) {
      if (s.crossed[a]) continue;
      const double wait_s = -d[a] / v[a];
      if (wait_s > 0.3) continue;
      std::this_thread::sleep_for(std::chrono::duration<double>(std::max(0.0, wait_s)));
      tui.keys(a == 0 ? "v" : "h");
      for (int i = 0; i < 20 && !tui.screen().crossed[a] && tui.screen().sightings == s.sightings;
           ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      break;
    }
    recorded = tui.screen().sightings;
  }
  std::printf("operator: %d skipped for their slow drift\n", skipped);
  ASSERT_EQ(recorded, 12) << tui.screen().text;
  tui.keys("f");
  std::this_thread::sleep_for(std::chrono::seconds(1));
  std::printf("%s\n", tui.screen().text.c_str());
  tui.keys("w");
  for (int i = 0; i < 50 && tui.screen().text.find("written:") == std::string::npos; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  ASSERT_NE(tui.screen().text.find("written:"), std::string::npos) << tui.screen().text;
  // With --plot, w writes the fit's residual figure beside the model.
  EXPECT_NE(tui.screen().text.find("residual plot " + plot + "; written:"), std::string::npos)
      << tui.screen().text;
  EXPECT_EQ(lazo::test::slurp(plot).substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  tui.keys("q");
  std::printf("operator: %d looks at the screen for 12 sightings\n", rounds);

  // The model on file, and the reference pass planned with it against the truth mount.
  const lazo::host::NamedMount m = lazo::host::resolve_mount(mount, std::nullopt);
  ASSERT_FALSE(m.config.model.empty());
  std::printf("model written: %s\n",
              lazo::host::format_term_list(m.config.model, m.config.type).c_str());
  const std::string plan = dir + "/cal.lzp";
  const auto p = lazo::test::run_lazo("plan --elements " + kSrc +
                                      "/data/reference.tle --sat iss "
                                      "--station unsam --config " +
                                      kSrc +
                                      "/data/lazo.toml "
                                      "--pass-at 2022-08-22T19:45:00Z --mount " +
                                      mount + " --dut1 -0.0214 -o " + plan);
  ASSERT_EQ(p.rc, 0) << p.err;
  const auto sim = lazo::test::run_lazo("simulate " + plan + " --elements " + kSrc +
                                        "/data/reference.tle --truth-model " + kTruth);
  ASSERT_EQ(sim.rc, 0) << sim.err;
  std::smatch mt;
  ASSERT_TRUE(std::regex_search(sim.out, mt, std::regex(R"(\n  total\s+([0-9.]+) ([0-9.]+))")))
      << sim.out;
  std::printf("ISS pass vs the truth mount: max %s deg, rms %s deg\n", mt[1].str().c_str(),
              mt[2].str().c_str());
  // The operator marks wire crossings, so a sighting is good to the target's drift during the
  // key's latency (~0.004 deg/s x ~0.1 s), not to the set-point grid: the issue's 0.08 deg on
  // every path (without a model the pass is 1.54 deg off).
  EXPECT_LE(std::stod(mt[1]), kMaxPassErrorDeg) << sim.out;
  fs::remove_all(dir);
}

TEST(AlignOperator, TwelveStarsThroughHamlibThenTheIssPassWithinTheBudget) {
  if (sh("command -v tmux").empty()) GTEST_SKIP() << "tmux is not installed";
  calibrate(Path::kHamlib);
}

TEST(AlignOperator, TwelveStarsThroughRotctldThenTheIssPassWithinTheBudget) {
  if (sh("command -v tmux").empty()) GTEST_SKIP() << "tmux is not installed";
  calibrate(Path::kRotctld);
}

TEST(AlignOperator, TwelveStarsThroughTheNativeLinkThenTheIssPassWithinTheBudget) {
  if (sh("command -v tmux").empty()) GTEST_SKIP() << "tmux is not installed";
  calibrate(Path::kNative);
}

}  // namespace
