// Starts the built lazo-board executable as a child process and reads the serial path (or TCP
// port) it prints; stops it on destruction; reads its step log. For the end-to-end tests.
#pragma once

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace lazo::test {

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

}  // namespace lazo::test
