// lazo::easycomm against the real Hamlib Easycomm II backend (rotctl -m 202, Debian
// libhamlib-utils) over a pty: the test plays the board -- bytes from the pty into the Parser,
// each reply written back in one write -- and rotctl sets, reads, stops and parks it.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "lazo/link/easycomm.hpp"

namespace {

class FakeBoard {
 public:
  FakeBoard() {
    char name[128] = {};
    termios raw{};
    cfmakeraw(&raw);
    if (::openpty(&master_, &slave_, name, &raw, nullptr) != 0) return;
    path_ = name;
    thread_ = std::thread([this] { loop(); });
  }
  ~FakeBoard() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    if (master_ >= 0) ::close(master_);
    if (slave_ >= 0) ::close(slave_);
  }
  [[nodiscard]] const std::string& path() const { return path_; }
  [[nodiscard]] std::string received() {
    std::lock_guard<std::mutex> l(mu_);
    return rx_;
  }
  [[nodiscard]] std::vector<std::string> log() {
    std::lock_guard<std::mutex> l(mu_);
    return events_;
  }
  lazo::easycomm::Position pos{0.0, 0.0};

 private:
  void loop() {
    lazo::easycomm::Parser parser;
    while (!stop_) {
      pollfd p{master_, POLLIN, 0};
      if (::poll(&p, 1, 20) <= 0) continue;
      char buf[256];
      const ssize_t n = ::read(master_, buf, sizeof buf);
      if (n <= 0) continue;
      {
        std::lock_guard<std::mutex> l(mu_);
        rx_.append(buf, static_cast<std::size_t>(n));
      }
      std::size_t off = 0;
      while (off < static_cast<std::size_t>(n)) {
        lazo::easycomm::Request r;
        bool ready = false;
        off += parser.feed(buf + off, static_cast<std::size_t>(n) - off, &r, &ready);
        if (!ready) continue;
        std::lock_guard<std::mutex> l(mu_);
        if (r.set_az) pos.az_deg = r.az_deg;
        if (r.set_el) pos.el_deg = r.el_deg;
        if (r.set_az || r.set_el) events_.push_back("set");
        if (r.stop_az && r.stop_el) events_.push_back("stop");
        if (r.park) {
          events_.push_back("park");
          pos = {0.0, 0.0};
        }
        if (r.query_az || r.query_el) events_.push_back("query");
        char out[lazo::easycomm::kMaxReplyBytes];
        const std::size_t k = lazo::easycomm::format_reply(r, pos, "lazo-test", out, sizeof out);
        if (k > 0) {
          [[maybe_unused]] const ssize_t w = ::write(master_, out, k);  // one write per reply
        }
      }
    }
  }

  int master_ = -1, slave_ = -1;
  std::string path_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  std::mutex mu_;
  std::string rx_;
  std::vector<std::string> events_;
};

std::string rotctl(const FakeBoard& b, const std::string& cmds) {
  const std::string out = ::testing::TempDir() + "rotctl_ec_" + std::to_string(::getpid()) + ".txt";
  const std::string cmd = "rotctl -m 202 -r " + b.path() + " -s 9600 " + cmds + " > '" + out +
                          "' 2>&1";
  const int rc = std::system(cmd.c_str());
  std::FILE* f = std::fopen(out.c_str(), "r");
  std::string s;
  char buf[512];
  std::size_t n = 0;
  while (f != nullptr && (n = std::fread(buf, 1, sizeof buf, f)) > 0) s.append(buf, n);
  if (f != nullptr) std::fclose(f);
  return rc == 0 ? s : "rc=" + std::to_string(rc) + ": " + s;
}

}  // namespace

TEST(EasycommHamlib, RotctlModel202SetsReadsStopsAndParks) {
  FakeBoard board;
  ASSERT_FALSE(board.path().empty());
  const std::string set = rotctl(board, "P 200.5 30.25");
  EXPECT_EQ(set, "") << set;
  // rotctl may exit before the board's thread has read the pty: wait for the bytes.
  for (int i = 0; i < 200 && board.received().find('\n') == std::string::npos; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_NE(board.received().find("AZ200.5 EL30.2\n"), std::string::npos)
      << board.received();  // 1-decimal truncation
  const std::string get = rotctl(board, "p");
  // Hamlib prints the two values it parsed from our "AZ200.5 EL30.2\n" (combined or split query).
  std::istringstream in(get);
  double az = 0, el = 0;
  in >> az >> el;
  EXPECT_DOUBLE_EQ(az, 200.5) << get;
  EXPECT_DOUBLE_EQ(el, 30.2) << get;
  EXPECT_EQ(rotctl(board, "S"), "");
  EXPECT_EQ(rotctl(board, "K"), "");
  const std::string after = rotctl(board, "p");
  std::istringstream in2(after);
  in2 >> az >> el;
  EXPECT_DOUBLE_EQ(az, 0.0) << after;
  EXPECT_DOUBLE_EQ(el, 0.0) << after;
  for (int i = 0; i < 200 && board.log().size() < 5; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  const auto log = board.log();
  const std::vector<std::string> want = {"set", "query", "stop", "park", "query"};
  EXPECT_EQ(log, want) << board.received();
  const std::string rx = board.received();
  EXPECT_NE(rx.find("SA SE"), std::string::npos) << rx;
  EXPECT_NE(rx.find("PARK\n"), std::string::npos) << rx;
}
