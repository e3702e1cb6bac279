// `lazo upload` / `lazo board` against lazo-board over TCP: clock sync to the millisecond,
// status, start / abort / park, energy and its battery warning, usage errors.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <stdlib.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "board_runner.hpp"
#include "lazo/base/crc32.hpp"
#include "lazo/time/instant.hpp"
#include "tools/cli_runner.hpp"

namespace lazo {
namespace {

using test::BoardProcess;
using test::run_lazo;

const std::string kSrc = LAZO_SOURCE_DIR;
const std::string& kPlanArgs = test::kReferencePlanArgs;

std::string temp(const std::string& name) {
  return ::testing::TempDir() + "lazo_bcli_" + std::to_string(::getpid()) + "_" + name;
}

TEST(BoardCli, SyncOverTcpToTheMillisecond) {
  BoardProcess board({"--tcp", "0", "--start-time", "2020-01-01T00:00:00Z"}, "sync");
  ASSERT_FALSE(board.endpoint().empty()) << board.log();
  const std::string link = " --tcp 127.0.0.1:" + board.endpoint();
  const auto before = nlohmann::json::parse(run_lazo("board status" + link + " --format json").out);
  EXPECT_LT(before["clock_offset_ms"].get<double>(), -1e11);  // years behind
  const auto r = run_lazo("board sync" + link + " --format json");
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  std::printf("[ sync ] offset before %.3f ms, after %.3f ms, RTT %.3f ms\n",
              j["offset_before_ms"].get<double>(), j["offset_after_ms"].get<double>(),
              j["rtt_ms"].get<double>());
  EXPECT_LT(std::fabs(j["offset_after_ms"].get<double>()), 1.0);
  EXPECT_GT(j["rtt_ms"].get<double>(), 0.0);
  const auto after = nlohmann::json::parse(run_lazo("board status" + link + " --format json").out);
  EXPECT_LT(std::fabs(after["clock_offset_ms"].get<double>()),
            5.0);  // one STATUS round trip of slack
}

TEST(BoardCli, UploadStatusAbortStartParkAndEnergy) {
  const std::string plan = temp("p.lzp");
  ASSERT_EQ(run_lazo(kPlanArgs + " -o " + plan).rc, 0);
  BoardProcess board(
      {"--tcp", "0", "--start-time", "2022-08-22T19:00:00Z", "--board-id", "305419896"}, "ops");
  ASSERT_FALSE(board.endpoint().empty());
  const std::string link = " --tcp 127.0.0.1:" + board.endpoint();
  // plan-info shows the same energy the board will report.
  const auto info = nlohmann::json::parse(run_lazo("plan-info " + plan + " --format json").out);
  const double mah = info["charge_mah"].get<double>();
  EXPECT_NEAR(mah, (info["duration_s"].get<double>() + 60 + 2) / 3600.0 * 2 * 1.6 * 1000, 1e-6);
  const auto warn = run_lazo("plan-info " + plan + " --battery-mah 100");
  EXPECT_EQ(warn.rc, 0);
  EXPECT_NE(warn.err.find("warning: the pass needs"), std::string::npos) << warn.err;
  EXPECT_EQ(run_lazo("plan-info " + plan + " --battery-mah 3200").err, "");

  const auto up = run_lazo("upload " + plan + link +
                           " --no-time-sync --lead-s 90 --battery-mah 100");
  ASSERT_EQ(up.rc, 0) << up.err;
  EXPECT_NE(up.out.find("board       id 12345678"), std::string::npos) << up.out;
  EXPECT_NE(up.err.find("warning: the pass needs"), std::string::npos) << up.err;
  EXPECT_EQ(up.err.find("upload ["), std::string::npos)
      << "no progress bar when stderr is not a terminal";
  auto st = nlohmann::json::parse(run_lazo("board status" + link + " --format json").out);
  EXPECT_EQ(st["state"], "armed");
  EXPECT_EQ(st["lead_s"], 90);
  EXPECT_EQ(st["board_id"], "12345678");
  EXPECT_EQ(st["firmware"], "0.1.0");
  EXPECT_EQ(st["plan"]["kind"], "lazo");
  EXPECT_NEAR(st["charge_mah"].get<double>(), mah + 30.0 / 3600 * 3200, 0.2);  // +30 s of lead
  EXPECT_EQ(run_lazo("board abort" + link).rc, 0);
  st = nlohmann::json::parse(run_lazo("board status" + link + " --format json").out);
  EXPECT_EQ(st["state"], "aborted");
  EXPECT_TRUE(st["alarm_utc"].is_null());
  EXPECT_EQ(run_lazo("board start" + link).rc, 0);
  st = nlohmann::json::parse(run_lazo("board status" + link + " --format json").out);
  EXPECT_EQ(st["state"], "armed");
  // The alarm: the plan's start minus the 90 s lead, to the RTC's whole second.
  const auto iso_us = [](const std::string& t) {
    const auto r = lazo::parse_iso8601(t.c_str(), t.size());
    return r ? r->utc_us : -1;
  };
  const std::int64_t want_us = iso_us(info["start_utc"].get<std::string>()) - 90'000'000;
  ASSERT_TRUE(st["alarm_utc"].is_string());
  EXPECT_LE(std::llabs(iso_us(st["alarm_utc"].get<std::string>()) - want_us), 1'000'000)
      << st["alarm_utc"] << " vs plan start " << info["start_utc"];
  EXPECT_EQ(run_lazo("board park" + link).rc, 0);
  const auto table = run_lazo("board status" + link);
  EXPECT_EQ(table.rc, 0);
  EXPECT_NE(table.out.find("energy      motors on"), std::string::npos) << table.out;
}

// A pass that is over is refused before anything is sent (exit 2, one line naming
// its end and how to get the next one), by the board's clock (--no-time-sync) and by this
// host's (after the sync, and over labosat-v1, which sets the board clock from this host);
// --force stores it anyway, and says so.
TEST(BoardCli, UploadOfAPassThatIsOverIsRefused) {
  const std::string plan = temp("over.lzp"), lab = temp("over.labosat");
  ASSERT_EQ(run_lazo(kPlanArgs + " -o " + plan).rc, 0);
  ASSERT_EQ(run_lazo(kPlanArgs + " --format labosat-v1 -o " + lab).rc, 0);
  BoardProcess board({"--tcp", "0", "--start-time", "2022-08-22T20:00:00Z"}, "over");
  ASSERT_FALSE(board.endpoint().empty()) << board.log();
  const std::string link = " --tcp 127.0.0.1:" + board.endpoint();
  const auto stored = [&] {
    return nlohmann::json::parse(run_lazo("board status" + link + " --format json").out)["plan"];
  };
  // By the board's clock (2022-08-22T20:00:00Z, ten minutes after LOS).
  auto r = run_lazo("upload " + plan + link + " --no-time-sync");
  EXPECT_EQ(r.rc, 2) << r.out << r.err;
  EXPECT_EQ(test::count_lines(r.err), 1) << r.err;
  // ~9 min 36 s (host::format_duration; the board's clock runs on while the test does).
  EXPECT_NE(r.err.find("the pass ended 2022-08-22T19:50:24Z, 9 min 3"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(" s before the board's clock (2022-08-22T20:00:0"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("lazo plan --next"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--force"), std::string::npos) << r.err;
  EXPECT_EQ(r.out.find("stored"), std::string::npos) << r.out;
  EXPECT_TRUE(stored().is_null());
  // Over labosat-v1 (the board clock becomes this host's: the 2022 pass is years over).
  r = run_lazo("upload " + lab + " --protocol labosat-v1" + link);
  EXPECT_EQ(r.rc, 2) << r.out << r.err;
  EXPECT_EQ(test::count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("the pass ended 2022-08-22T19:50:2"), std::string::npos) << r.err;
  EXPECT_TRUE(stored().is_null());
  // --force: stored, the warning on stderr, exit 0.
  r = run_lazo("upload " + plan + link + " --no-time-sync --force");
  EXPECT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.err.find("warning (--force): "), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("board no-plan"), std::string::npos) << r.out;
  EXPECT_FALSE(stored().is_null());
  // With the sync (the default) the board runs on this host's clock: over as well.
  r = run_lazo("upload " + plan + link);
  EXPECT_EQ(r.rc, 2) << r.out << r.err;
  EXPECT_EQ(test::count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find(" d "), std::string::npos) << r.err;  // "1584 d 7 h"
  EXPECT_NE(r.err.find("before the board's clock"), std::string::npos) << r.err;
}

// The board's clock not set and --no-time-sync: it could not arm the pass; refused.
TEST(BoardCli, UploadToABoardWithoutAClockIsRefused) {
  const std::string plan = temp("noclock.lzp");
  ASSERT_EQ(run_lazo(kPlanArgs + " -o " + plan).rc, 0);
  BoardProcess board({"--tcp", "0", "--rtc-invalid"}, "noclock");
  ASSERT_FALSE(board.endpoint().empty()) << board.log();
  const std::string link = " --tcp 127.0.0.1:" + board.endpoint();
  const auto r = run_lazo("upload " + plan + link + " --no-time-sync");
  EXPECT_EQ(r.rc, 2) << r.out << r.err;
  EXPECT_EQ(test::count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("the board clock is not set"), std::string::npos) << r.err;
  const auto st = run_lazo("board status" + link);
  EXPECT_NE(st.out.find("clock       board clock not set"), std::string::npos) << st.out;
  EXPECT_EQ(st.out.find(" ms from this host"), std::string::npos) << st.out;
  EXPECT_TRUE(nlohmann::json::parse(
                  run_lazo("board status" + link + " --format json").out)["clock_offset_ms"]
                  .is_null());
}

// A pass in progress by the board's clock: stored, the board plays it from now, and the upload
// says so; `lazo board status` then shows the axes in degrees and the plan's target beside them.
TEST(BoardCli, UploadOfAPassInProgressPlaysFromNowAndStatusShowsDegrees) {
  const std::string plan = temp("inprogress.lzp");
  ASSERT_EQ(run_lazo(kPlanArgs + " -o " + plan).rc, 0);
  BoardProcess board({"--tcp", "0", "--start-time", "2022-08-22T19:42:00Z",
                      "--el-above-switch-steps", "20"},
                     "inprogress");
  ASSERT_FALSE(board.endpoint().empty()) << board.log();
  const std::string link = " --tcp 127.0.0.1:" + board.endpoint();
  const auto r = run_lazo("upload " + plan + link + " --no-time-sync");
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(r.err, "");
  // "2 min 3 s ago" (host::format_duration; the board's clock runs on while the test does).
  EXPECT_NE(r.out.find(
                "late        the pass is in progress (it began 2022-08-22T19:39:56Z, 2 min "),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find(" s ago by the board's clock): the board plays it from now"),
            std::string::npos)
      << r.out;
  // Homing (20 steps) and the slew to the pass take a few seconds: poll until it tracks.
  nlohmann::json st;
  for (int i = 0; i < 100; ++i) {
    st = nlohmann::json::parse(run_lazo("board status" + link + " --format json").out);
    if (st["state"] == "tracking" && !st["target_deg"].is_null() &&
        std::fabs(st["position_deg"][0].get<double>() - st["target_deg"][0].get<double>()) < 0.5)
      break;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  ASSERT_EQ(st["state"], "tracking") << st.dump();
  ASSERT_TRUE(st["target_deg"].is_array()) << st.dump();
  // Degrees are the microsteps of the labosat mount (0.05625 deg each), and the axes follow
  // the target (the plan's point now) within a few microsteps.
  for (std::size_t ax = 0; ax < 2; ++ax) {
    EXPECT_NEAR(st["position_deg"][ax].get<double>(),
                st["position_usteps"][ax].get<int>() * 0.05625, 1e-5)
        << st.dump();
    EXPECT_NEAR(st["position_deg"][ax].get<double>(), st["target_deg"][ax].get<double>(), 0.5)
        << st.dump();
  }
  // The target is the satellite at the board's clock (lazo look; the plan holds it to 0.02 deg,
  // the clock is read a few ms apart from the target): az unwrapped below north (-23.7 .. 122).
  const std::string at = st["clock_utc"];
  const auto look = run_lazo(
      "look --elements " + kSrc +
      "/data/reference.tle --sat iss --station -34.587353,-58.520116,25 --dut1 -0.0214"
      " --step-ms 1000 --format json --from " +
      at + " --to " + at);
  ASSERT_EQ(look.rc, 0) << look.err;
  const auto sat = nlohmann::json::parse(look.out)[0];
  EXPECT_NEAR(std::fmod(st["target_deg"][0].get<double>() + 360.0, 360.0),
              sat["az_deg"].get<double>(), 0.1)
      << st.dump() << sat;
  EXPECT_NEAR(st["target_deg"][1].get<double>(), sat["el_geometric_deg"].get<double>(), 0.1)
      << st.dump() << sat;
  const auto table = run_lazo("board status" + link);
  EXPECT_NE(table.out.find(" deg ("), std::string::npos) << table.out;
  EXPECT_NE(table.out.find(" microsteps), el "), std::string::npos) << table.out;
  EXPECT_NE(table.out.find("target      az "), std::string::npos) << table.out;
  EXPECT_NE(table.out.find("board clock 15"), std::string::npos)
      << table.out;  // "1585 d 2 h behind this host"
  EXPECT_NE(table.out.find(" d "), std::string::npos) << table.out;
  EXPECT_NE(table.out.find(" behind this host"), std::string::npos) << table.out;
}

// A pass that starts before the board can home and reach it (6 s after the upload; homing from
// the top of the elevation range alone takes 18 s): stored, played from there, and said.
// The board's clock at a fifth of real time: the seconds printed are those from its boot, and a
// sanitizer build on a loaded machine may take a second of real time to get the upload there.
TEST(BoardCli, UploadOfAPassStartingTooSoonSaysItJoinsLate) {
  const std::string plan = temp("soon.lzp");
  ASSERT_EQ(run_lazo(kPlanArgs + " -o " + plan).rc, 0);
  BoardProcess board({"--tcp", "0", "--start-time", "2022-08-22T19:39:50Z", "--speed", "0.2"},
                     "soon");
  ASSERT_FALSE(board.endpoint().empty()) << board.log();
  const auto r = run_lazo("upload " + plan + " --tcp 127.0.0.1:" + board.endpoint() +
                          " --no-time-sync");
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("late        the pass starts in 6."), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("plays it from there"), std::string::npos) << r.out;
  // ... and a pass ending sooner than that is refused.
  BoardProcess end({"--tcp", "0", "--start-time", "2022-08-22T19:50:10Z", "--speed", "0.2"},
                   "ending");
  ASSERT_FALSE(end.endpoint().empty()) << end.log();
  const auto e = run_lazo("upload " + plan + " --tcp 127.0.0.1:" + end.endpoint() +
                          " --no-time-sync");
  EXPECT_EQ(e.rc, 2) << e.out << e.err;
  EXPECT_EQ(test::count_lines(e.err), 1) << e.err;
  EXPECT_NE(e.err.find("the pass ends 2022-08-22T19:50:24Z, 1"), std::string::npos)
      << e.err;  // ~14 s
  EXPECT_NE(e.err.find(" s after the board's clock"), std::string::npos) << e.err;
  EXPECT_NE(e.err.find("before the board can home and reach it"), std::string::npos) << e.err;
}

// --elements: the board plans the next pass after its clock (7 s before the reference pass's
// AOS); it cannot be over, but it starts before the board can home: said, exit 0. The board's
// clock at a fifth of real time, as above (at real time a slow upload printed "6.8 s").
TEST(BoardCli, UploadElementsOfAPassStartingTooSoonSaysSo) {
  BoardProcess board({"--tcp", "0", "--start-time", "2022-08-22T19:39:50Z", "--speed", "0.2"},
                     "elements_soon");
  ASSERT_FALSE(board.endpoint().empty()) << board.log();
  const auto r = run_lazo(
      "upload --elements " + kSrc + "/data/reference.tle --sat iss --station unsam --config " +
      kSrc + "/data/lazo.toml --mount " + kSrc +
      "/data/mounts.toml --tcp 127.0.0.1:" + board.endpoint() + " --no-time-sync");
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("pass        AOS 2022-08-22T19:39:57"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("late        the pass starts in 7."), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("plays it from there"), std::string::npos) << r.out;
}

// --elements: the elements' age is checked at the board's clock (where the board plans), before
// any record is stored: elements of 2022 on a board whose clock says 2026 are refused (exit 2,
// naming --allow-old-elements), and the board keeps no plan; with the flag they go.
TEST(BoardCli, UploadElementsTooOldAtTheBoardsClockIsRefused) {
  BoardProcess board({"--tcp", "0", "--start-time", "2026-12-01T00:00:00Z"}, "elements_old");
  ASSERT_FALSE(board.endpoint().empty()) << board.log();
  const std::string cmd = "upload --elements " + kSrc +
                          "/data/reference.tle --sat iss --station unsam --config " + kSrc +
                          "/data/lazo.toml --mount " + kSrc +
                          "/data/mounts.toml --tcp 127.0.0.1:" + board.endpoint() +
                          " --no-time-sync";
  const auto r = run_lazo(cmd);
  EXPECT_EQ(r.rc, 2) << r.out << r.err;
  EXPECT_EQ(test::count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("old at 2026-12-01T"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--allow-old-elements"), std::string::npos) << r.err;
  EXPECT_EQ(r.out.find("records "), std::string::npos) << r.out;  // nothing sent
  const auto forced = run_lazo(cmd + " --allow-old-elements");
  EXPECT_NE(forced.out.find("records "), std::string::npos) << forced.out << forced.err;
}

// `lazo board status --watch`: one line per status (not a terminal), --count of them; the clock
// offset in human units; JSON lines with --format json.
TEST(BoardCli, StatusWatchGivesLiveLines) {
  BoardProcess board({"--tcp", "0", "--start-time", "2020-01-01T00:00:00Z"}, "watch");
  ASSERT_FALSE(board.endpoint().empty()) << board.log();
  const std::string link = " --tcp 127.0.0.1:" + board.endpoint();
  ASSERT_EQ(run_lazo("board sync" + link).rc, 0);
  const auto r = run_lazo("board status" + link + " --watch --count 3 --interval-s 0.1");
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(test::count_lines(r.out), 3) << r.out;
  EXPECT_EQ(r.out.find('\r'), std::string::npos);
  std::istringstream lines(r.out);
  for (std::string line; std::getline(lines, line);) {
    EXPECT_NE(line.find("no-plan"), std::string::npos) << line;
    EXPECT_NE(line.find("az    0.000 deg (0)"), std::string::npos) << line;
    EXPECT_NE(line.find("board clock "), std::string::npos) << line;
    EXPECT_NE(line.find(" ms "), std::string::npos)
        << line;  // synced: within milliseconds, said in ms
  }
  const auto j = run_lazo("board status" + link +
                          " --watch --count 2 --interval-s 0.1 --format json");
  ASSERT_EQ(j.rc, 0) << j.err;
  ASSERT_EQ(test::count_lines(j.out), 2) << j.out;
  const auto first = nlohmann::json::parse(j.out.substr(0, j.out.find('\n')));
  EXPECT_EQ(first["state"], "no-plan");
  EXPECT_LT(std::fabs(first["clock_offset_ms"].get<double>()), 50.0);
  EXPECT_EQ(first["position_deg"][1].get<double>(), 0.0);
  EXPECT_TRUE(first["target_deg"].is_null());
  const auto bad = run_lazo("board park --watch" + link);
  EXPECT_EQ(bad.rc, 2);
  EXPECT_NE(bad.err.find("--watch goes with lazo board status"), std::string::npos) << bad.err;
}

// A TCP man in the middle between `lazo upload` and the board: forwards both ways, and lets
// the test damage host->board bytes (return false: cut the connection there).
class Proxy {
 public:
  Proxy(int board_port, std::function<bool(std::size_t index, std::uint8_t& b)> edit)
      : edit_(std::move(edit)) {
    lfd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    EXPECT_EQ(::bind(lfd_, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
    EXPECT_EQ(::listen(lfd_, 1), 0);
    socklen_t len = sizeof a;
    ::getsockname(lfd_, reinterpret_cast<sockaddr*>(&a), &len);
    port_ = ntohs(a.sin_port);
    th_ = std::thread([this, board_port] { run(board_port); });
  }
  ~Proxy() {
    th_.join();
    ::close(lfd_);
  }
  [[nodiscard]] int port() const { return port_; }
  [[nodiscard]] std::size_t forwarded() const { return n_; }

 private:
  void run(int board_port) {
    const int h = ::accept(lfd_, nullptr, nullptr);
    const int b = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = htons(static_cast<std::uint16_t>(board_port));
    if (h < 0 || ::connect(b, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) return;
    std::uint8_t buf[512];
    for (bool open = true; open;) {
      pollfd p[2] = {{h, POLLIN, 0}, {b, POLLIN, 0}};
      if (::poll(p, 2, 10000) <= 0) break;
      if (p[0].revents != 0) {
        const ssize_t k = ::read(h, buf, sizeof buf);
        if (k <= 0) break;
        std::size_t out = 0;
        for (ssize_t i = 0; i < k && open; ++i) {
          open = edit_(n_++, buf[i]);
          if (open) buf[out++] = buf[i];
        }
        if (out > 0 && ::write(b, buf, out) != static_cast<ssize_t>(out)) break;
      }
      if (open && p[1].revents != 0) {
        const ssize_t k = ::read(b, buf, sizeof buf);
        if (k <= 0 || ::write(h, buf, static_cast<std::size_t>(k)) != k) break;
      }
    }
    ::close(h);
    ::close(b);
  }
  std::function<bool(std::size_t, std::uint8_t&)> edit_;
  int lfd_ = -1, port_ = 0;
  std::atomic<std::size_t> n_{0};
  std::thread th_;
};

TEST(BoardCli, CutLinkThenResumeAndCorruptedByte) {
  const std::string plan = temp("big.lzp");
  ASSERT_EQ(run_lazo(kPlanArgs + " --dt-ms 1000 -o " + plan).rc, 0);
  const std::string bytes = test::slurp(plan);
  ASSERT_GT(bytes.size(), 1500u);
  BoardProcess board({"--tcp", "0", "--start-time", "2022-08-22T19:00:00Z"}, "cut");
  ASSERT_FALSE(board.endpoint().empty());
  const int bport = std::stoi(board.endpoint());
  const std::string first_plan = temp("first.lzp");
  ASSERT_EQ(run_lazo(kPlanArgs + " -o " + first_plan).rc, 0);
  ASSERT_EQ(run_lazo("upload " + first_plan + " --tcp 127.0.0.1:" + board.endpoint() +
                     " --no-time-sync")
                .rc,
            0);
  {
    // Cut after 900 bytes from the host: HELLO, PLAN_BEGIN and a few PLAN_DATA frames got through.
    Proxy proxy(bport, [](std::size_t i, std::uint8_t&) { return i < 900; });
    const auto r = run_lazo("upload " + plan + " --tcp 127.0.0.1:" + std::to_string(proxy.port()) +
                            " --no-time-sync");
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.err.find("connection closed"), std::string::npos) << r.err;
  }
  // The board still holds the first plan (never a half-written one) ...
  const auto after_cut = run_lazo("board status --tcp 127.0.0.1:" + board.endpoint() +
                                  " --format json");
  ASSERT_EQ(after_cut.rc, 0) << after_cut.err << board.log();
  auto st = nlohmann::json::parse(after_cut.out);
  const std::string first = test::slurp(first_plan);
  char id[16];
  std::snprintf(id, sizeof id, "%08X",
                crc32(reinterpret_cast<const std::uint8_t*>(first.data()), first.size()));
  EXPECT_EQ(st["plan"]["id"], id);
  // ... and the next upload resumes; one flipped byte on the way is NAKed and resent.
  Proxy proxy(bport, [](std::size_t i, std::uint8_t& b) {
    if (i == 300) b ^= 0x20;
    return true;
  });
  const auto r = run_lazo("upload " + plan + " --tcp 127.0.0.1:" + std::to_string(proxy.port()) +
                          " --no-time-sync");
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto at = r.out.find("resumed     at byte ");
  ASSERT_NE(at, std::string::npos) << r.out;
  const int resumed = std::stoi(r.out.substr(at + 20));
  EXPECT_GT(resumed, 0);
  EXPECT_EQ(resumed % 224, 0);
  EXPECT_EQ(r.out.find(" 0 retransmissions"), std::string::npos) << r.out;
  std::printf("[ cut ] resumed at byte %d of %zu; %s", resumed, bytes.size(),
              r.out.substr(r.out.find("stored")).c_str());
  const auto final_status = run_lazo("board status --tcp 127.0.0.1:" + board.endpoint() +
                                     " --format json");
  ASSERT_EQ(final_status.rc, 0) << final_status.err << board.log();
  st = nlohmann::json::parse(final_status.out);
  std::snprintf(id, sizeof id, "%08X",
                crc32(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()));
  EXPECT_EQ(st["plan"]["id"], id);
  EXPECT_EQ(st["plan"]["seq"], 2);
}

TEST(BoardCli, UsageAndLinkErrors) {
  const std::string plan = temp("u.lzp");
  ASSERT_EQ(run_lazo(kPlanArgs + " -o " + plan).rc, 0);
  auto r = run_lazo("upload " + plan);
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("give exactly one of --port DEV and --tcp HOST:PORT"), std::string::npos)
      << r.err;
  r = run_lazo("upload " + plan + " --port /dev/nonexistent-lazo");
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("/dev/nonexistent-lazo: cannot open"), std::string::npos) << r.err;
  r = run_lazo("upload " + plan + " --tcp nocolon");
  EXPECT_EQ(r.rc, 2);
  r = run_lazo("upload " + plan + " --protocol labosat-v1 --tcp 127.0.0.1:1");
  EXPECT_EQ(r.rc, 2);  // a native plan cannot go over labosat-v1
  EXPECT_NE(r.err.find("labosat-v1 plans only"), std::string::npos) << r.err;
  r = run_lazo("board dance --tcp 127.0.0.1:1");
  EXPECT_EQ(r.rc, 2);
  const std::string junk = test::write_temp("junk.bin", "not a plan");
  r = run_lazo("upload " + junk + " --tcp 127.0.0.1:1");
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("neither a lazo plan"), std::string::npos) << r.err;
  // A serial line with nothing answering: HELLO is retransmitted, then a clear failure.
  const int m = ::posix_openpt(O_RDWR | O_NOCTTY);
  ASSERT_GE(m, 0);
  ASSERT_EQ(::grantpt(m), 0);
  ASSERT_EQ(::unlockpt(m), 0);
  r = run_lazo("board status --port " + std::string(::ptsname(m)));
  ::close(m);
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("no answer from the board to HELLO (8 transmissions)"), std::string::npos)
      << r.err;
}

}  // namespace
}  // namespace lazo
