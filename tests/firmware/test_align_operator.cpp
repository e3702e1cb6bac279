// The acceptance of lazo align on the virtual board: a scripted operator (tmux send-keys on the
// real `lazo align` TUI) centres 12 stars, reading where the truth mount's beam points from the
// board's eyepiece file (docs/board.md "Eyepiece file"), then fits and writes the model; the
// reference ISS pass planned with that model and simulated against the truth mount must stay
// within kMaxPassErrorDeg (the plan without a model: > 1 deg).
//
// The operator centres a star to the set-point grid (0.1 deg: Easycomm carries one decimal),
// i.e. within +-0.05 deg per axis, the sighting noise of this test; through the board's native
// link (POINT) the grid is the microstep, 0.05625 deg (+-0.028 deg). Needs tmux (skipped
// without it); runs in real time, about two minutes a case.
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
constexpr double kMaxPassErrorDeg = 0.10;
// Through the native link: the issue's bound.
constexpr double kMaxPassErrorDegNative = 0.08;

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
  int recorded = 0, rounds = 0;
  std::string last_target;
  while (recorded < 12 && std::chrono::steady_clock::now() - t0 < std::chrono::minutes(6)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
    const Screen s = tui.screen();
    if (s.sightings < 0 || s.target.empty() || !s.arrived) continue;
    const Eyepiece e = read_eyepiece(eye);
    // The eyepiece is rewritten once the axes stop: it must be at the set point first.
    if (!e.ok || std::fabs(wrap180(e.axis0 - s.set0)) > 0.04 || std::fabs(e.axis1 - s.set1) > 0.04)
      continue;
    if (s.target != last_target) {
      // How far the model's slew landed from the star, before any jog.
      std::printf("slew %2d %-12s beam off by az %+.3f el %+.3f deg\n", recorded + 1,
                  s.target.c_str(), wrap180(s.az - e.beam_az), s.el - e.beam_el);
      last_target = s.target;
    }
    const double d0 = wrap180(s.az - e.beam_az), d1 = s.el - e.beam_el;
    const std::string k = jog_keys(d0, "Right", "Left", fine) + jog_keys(d1, "Up", "Down", fine);
    ++rounds;
    if (!k.empty()) {
      tui.keys(k);
      continue;
    }
    tui.keys("Enter");
    for (int i = 0; i < 40 && tui.screen().sightings == s.sightings; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    recorded = tui.screen().sightings;
  }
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
  std::printf("operator: %d rounds of keys for 12 sightings\n", rounds);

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
  // The issue's 0.08 deg assumes sightings good to 0.01 deg; over Easycomm a centring is good
  // to the 0.1 deg set-point grid (+-0.05 deg per axis): with 12 such sightings the fitted
  // model's 1-sigma prediction over this pass is 0.034..0.048 deg however the targets are
  // chosen, and the pass's maximum over ten skies was 0.060..0.129 deg, median 0.085
  // (docs/align.md "Measured"). 0.08 is not reliable over this interface: the bound stays 0.10
  // at the fixed sky; without a model the pass is 1.54 deg off.
  // Through the native link a centring is good to the microstep (+-0.028 deg per axis): the
  // issue's 0.08 deg (measured: docs/align.md).
  EXPECT_LE(std::stod(mt[1]), native ? kMaxPassErrorDegNative : kMaxPassErrorDeg) << sim.out;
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

TEST(AlignOperator, TwelveStarsThroughTheNativeLinkThenTheIssPassWithinTheIssuesBound) {
  if (sh("command -v tmux").empty()) GTEST_SKIP() << "tmux is not installed";
  calibrate(Path::kNative);
}

}  // namespace
