// Starts the built lazo-board executable as a child process and reads the serial path (or TCP
// port) it prints; stops it on destruction; reads its step log. For the end-to-end tests.
#pragma once

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "lazo/mount/mount.hpp"
#include "lazo/plan/plan.hpp"
#include "lazo/time/instant.hpp"

namespace lazo::test {

// `lazo plan` of the reference ISS pass over the UNSAM station for the bundled mount: the plan
// the end-to-end board tests upload (each adds its format and output options).
inline const std::string kReferencePlanArgs =
    std::string("plan --elements ") + LAZO_SOURCE_DIR +
    "/data/reference.tle --sat iss --station -34.587353,-58.520116,25 --pass-at "
    "2022-08-22T19:45:00Z --mount " +
    LAZO_SOURCE_DIR + "/data/mounts.toml --dut1 -0.0214";

class BoardProcess {
 public:
  explicit BoardProcess(const std::vector<std::string>& args, const std::string& tag) {
    out_ = ::testing::TempDir() + "lazo_board_" + std::to_string(::getpid()) + "_" + tag + ".out";
    err_ = out_ + ".err";
    pid_ = ::fork();
    if (pid_ == 0) {
      if (!std::freopen(out_.c_str(), "w", stdout) || !std::freopen(err_.c_str(), "w", stderr))
        ::_exit(127);
      std::vector<char*> argv;
      argv.push_back(const_cast<char*>(LAZO_BOARD));
      for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      ::execv(LAZO_BOARD, argv.data());
      ::_exit(127);
    }
    for (int i = 0; i < 500 && endpoint_.empty(); ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      std::ifstream f(out_);
      std::string kind, value;
      if (f >> kind >> value) endpoint_ = value;
    }
  }
  ~BoardProcess() {
    if (pid_ > 0 && !exited_) {
      ::kill(pid_, SIGTERM);
      int st = 0;
      ::waitpid(pid_, &st, 0);
    }
  }
  BoardProcess(const BoardProcess&) = delete;
  BoardProcess& operator=(const BoardProcess&) = delete;

  [[nodiscard]] const std::string& endpoint() const { return endpoint_; }
  // The test is done talking to the board: it runs unpaced from now on (SIGUSR1, lazo-board's
  // --speed 0), so what is left of a pass takes no real time. The steps, the alarm and the
  // GPS edges stay on the same simulated microseconds (the clock never jumps over them).
  void unpace() const {
    if (pid_ > 0 && !exited_) ::kill(pid_, SIGUSR1);
  }
  // Everything it printed on stdout so far ("serial ...", "gps /dev/pts/N" ...).
  [[nodiscard]] std::string output() const {
    std::ifstream f(out_);
    return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  }
  // Waits up to timeout_s for the process to end; its exit code, or -1 on timeout.
  int wait(double timeout_s) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (std::chrono::steady_clock::now() < end) {
      int st = 0;
      const pid_t r = ::waitpid(pid_, &st, WNOHANG);
      if (r == pid_) {
        exited_ = true;
        return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return -1;
  }
  [[nodiscard]] std::string log() const {
    std::ifstream f(err_);
    return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  }

 private:
  pid_t pid_ = -1;
  bool exited_ = false;
  std::string out_, err_, endpoint_;
};

// One line of lazo-board's step log: "utc_us axis dir" (dir: the motor direction), '#' comments.
struct LoggedStep {
  std::int64_t utc_us;
  int axis;
  int dir;
};
inline std::vector<LoggedStep> read_step_log(const std::string& path) {
  std::vector<LoggedStep> v;
  std::ifstream f(path);
  std::string line;
  while (std::getline(f, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    LoggedStep s{};
    ss >> s.utc_us >> s.axis >> s.dir;
    v.push_back(s);
  }
  return v;
}

// Replay of a step log against the keyframes kf[0 .. n) of a plan that starts at `start`, for
// the axes `ax`: axis positions (microsteps) from the physical start (az 0 by hand, el
// el_above_switch microsteps above the switch whose position is the axis's home); each axis
// within one microstep of the plan at every keyframe. worst[a]: the largest |replayed - plan|
// of axis a (kept if larger already).
inline void expect_replay_within_one_microstep(const std::vector<LoggedStep>& s,
                                               const AxisConfig (&ax)[2], Instant start,
                                               const Keyframe* kf, std::size_t n,
                                               std::int32_t el_above_switch, double (&worst)[2]) {
  const double home_el = std::round(ax[1].home_deg / ax[1].deg_per_microstep());
  std::int64_t pos[2] = {0, static_cast<std::int64_t>(home_el) + el_above_switch};
  std::size_t i = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const std::int64_t t = (start + kf[k].t_us).utc_us;
    while (i < s.size() && s[i].utc_us <= t) {
      pos[s[i].axis] += s[i].dir * ax[s[i].axis].direction;
      ++i;
    }
    for (int a = 0; a < 2; ++a) {
      const double err = std::fabs(static_cast<double>(pos[a]) - kf[k].pos_usteps[a]);
      worst[a] = std::max(worst[a], err);
      EXPECT_LE(err, 1.0) << "axis " << a << " at keyframe t = " << kf[k].t_us << " us";
    }
  }
}

}  // namespace lazo::test
