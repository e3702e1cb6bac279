// Test helpers: a free loopback port, spawning a program quietly, and `rotctld -m 1` (Hamlib's
// dummy rotator daemon, Debian libhamlib-utils) on a free port for a test's lifetime.
#pragma once

#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "tools/cli_runner.hpp"

extern char** environ;

namespace lazo::test {

inline int free_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t len = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  ::close(fd);
  return ntohs(a.sin_port);
}

inline bool can_connect(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  const bool ok = ::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
  ::close(fd);
  return ok;
}

// Starts a program with stdout and stderr sent to /dev/null.
inline pid_t spawn(const std::vector<std::string>& argv) {
  std::vector<char*> args;
  for (const auto& s : argv) args.push_back(const_cast<char*>(s.c_str()));
  args.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  ::posix_spawn_file_actions_init(&fa);
  ::posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  ::posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  const int rc = ::posix_spawnp(&pid, args[0], &fa, nullptr, args.data(), environ);
  ::posix_spawn_file_actions_destroy(&fa);
  return rc == 0 ? pid : -1;
}

// rotctld -m 1 on a free port for the test's lifetime; or another model on a serial device
// (e.g. -m 202, Easycomm II, on lazo-board's pty: Rotctld(conf, 202, "/dev/pts/N")).
class Rotctld {
 public:
  explicit Rotctld(const std::string& conf = "", int model = 1, const std::string& device = "")
      : port_(free_port()) {
    std::vector<std::string> argv = {"rotctld",   "-m", std::to_string(model), "-T",
                                     "127.0.0.1", "-t", std::to_string(port_)};
    if (!device.empty()) argv.insert(argv.end(), {"-r", device});
    if (!conf.empty()) argv.insert(argv.end(), {"-C", conf});
    pid_ = spawn(argv);
    for (int i = 0; i < 100 && pid_ > 0 && !can_connect(port_); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(30));
  }
  ~Rotctld() {
    if (pid_ > 0) {
      ::kill(pid_, SIGTERM);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  [[nodiscard]] bool up() const { return pid_ > 0 && can_connect(port_); }
  [[nodiscard]] std::string spec() const { return "rotctld:127.0.0.1:" + std::to_string(port_); }
  // Hamlib's own client on this daemon: `rotctl -m 2 -r 127.0.0.1:PORT <cmds>`; exit code, output.
  [[nodiscard]] std::pair<int, std::string> rotctl(const std::string& cmds) const {
    const std::string out = ::testing::TempDir() + "rotctl_" + std::to_string(::getpid()) + ".txt";
    const std::string cmd = "rotctl -m 2 -r 127.0.0.1:" + std::to_string(port_) + " " + cmds +
                            " > '" + out + "' 2>&1";
    const int st = std::system(cmd.c_str());
    return {WIFEXITED(st) ? WEXITSTATUS(st) : 128, slurp(out)};
  }
  // `rotctl -m 2 -r 127.0.0.1:PORT p`: az, el as the daemon reports them.
  [[nodiscard]] std::pair<double, double> rotctl_position() const {
    const std::string out = ::testing::TempDir() + "rotctl_" + std::to_string(::getpid()) + ".txt";
    const std::string cmd = "rotctl -m 2 -r 127.0.0.1:" + std::to_string(port_) + " p > '" + out +
                            "' 2>/dev/null";
    if (std::system(cmd.c_str()) != 0) return {NAN, NAN};
    std::istringstream in(slurp(out));
    double az = NAN, el = NAN;
    in >> az >> el;
    return {az, el};
  }

 private:
  int port_;
  pid_t pid_ = -1;
};

}  // namespace lazo::test
