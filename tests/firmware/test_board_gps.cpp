// End to end: lazo-board (the firmware on the virtual board, a separate process) boots with a
// clock two hours wrong whose crystal runs 50 ppm fast, replays an NMEA file (one second of
// RMC + GGA + GSV after each PPS edge, --gps / --gps-ppm), and `lazo board status` over TCP
// shows the GPS block: disciplined, the fix, the station from GPS, the measured ppm. The
// board's PPS log (--gps-log: GPS second of each edge and the RTC at that moment, before the
// firmware saw the edge) is the truth: within 1 ms of GPS time at every edge after lock.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "board_runner.hpp"
#include "nmea_file.hpp"
#include "tools/cli_runner.hpp"

namespace lazo {
namespace {

using test::BoardProcess;
using test::kGps0;
using test::run_lazo;

std::string temp(const std::string& name) {
  return ::testing::TempDir() + "lazo_bgps_" + std::to_string(::getpid()) + "_" + name;
}

TEST(BoardGps, WrongDriftingClockIsDisciplinedAndStatusShowsTheFix) {
  const std::string nmea = temp("replay.nmea"), log = temp("pps.log");
  {
    std::ofstream f(nmea);
    for (const std::string& l : test::nmea_file(60, 3)) f << l << "\r\n";
  }
  char start[kIsoBufferSize];
  format_iso8601(kGps0 - 7'200'000'000LL, 3, start, sizeof start);  // two hours behind
  BoardProcess board({"--tcp", "0", "--start-time", start, "--speed", "10", "--gps", nmea,
                      "--gps-ppm", "50", "--gps-log", log, "--station-from-gps", "--exit-after-s",
                      "62"},
                     "gps");
  ASSERT_FALSE(board.endpoint().empty()) << board.log();
  const std::string link = " --tcp 127.0.0.1:" + board.endpoint();
  std::this_thread::sleep_for(std::chrono::milliseconds(3500));  // ~35 simulated seconds
  const auto r = run_lazo("board status" + link + " --format json");
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j["gps"].is_object()) << r.out;
  const auto& g = j["gps"];
  EXPECT_EQ(g["state"], "disciplined");
  EXPECT_EQ(g["quality"], 1);
  EXPECT_EQ(g["satellites"], 9);
  EXPECT_TRUE(g["rtc_from_gps"].get<bool>());
  EXPECT_TRUE(g["station_from_gps"].get<bool>());
  EXPECT_NEAR(g["rtc_ppm"].get<double>(), 50.0, 0.05);
  EXPECT_LT(g["pps_age_ms"].get<int>(), 1100);
  ASSERT_TRUE(g["position"].is_object());
  EXPECT_NEAR(g["position"]["lat_deg"].get<double>(), -(34 + 35.24118 / 60), 1e-7);
  EXPECT_NEAR(g["position"]["lon_deg"].get<double>(), -(58 + 31.20696 / 60), 1e-7);
  EXPECT_DOUBLE_EQ(g["position"]["height_m"].get<double>(), 25.0);
  const auto text = run_lazo("board status" + link);
  EXPECT_NE(text.out.find("gps         disciplined, quality 1, 9 satellites"), std::string::npos)
      << text.out;
  EXPECT_NE(text.out.find(
                "gps fix     -34.5873530, -58.5201160, 25.000 m (ellipsoid), the board's station"),
            std::string::npos)
      << text.out;
  board.unpace();  // the rest of the 62 s (the PPS log is in board time) at full speed
  ASSERT_EQ(board.wait(30), 0) << board.log();

  std::ifstream f(log);
  std::string line;
  std::int64_t worst = 0;
  int edges = 0;
  while (std::getline(f, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream in(line);
    std::string tag;
    long long k = 0, board_us = 0, gps_us = 0, rtc_us = 0;
    ASSERT_TRUE(in >> tag >> k >> board_us >> gps_us >> rtc_us) << line;
    ++edges;
    const long long err = rtc_us - gps_us;
    if (k <= 5) {
      EXPECT_GT(std::llabs(err), 7'000'000'000LL) << line;  // before the fix + two agreeing edges
    }
    if (k >= 6) worst = std::max<std::int64_t>(worst, std::llabs(err));
  }
  EXPECT_EQ(edges, 60);
  EXPECT_LE(worst, 1000);
  EXPECT_LE(worst, 51);  // 50 ppm over the one second between corrections
  std::printf(
      "[ gps ] 50 ppm board, 2 h wrong at boot: worst |RTC - GPS| at edges 6..59 = %lld us, "
      "measured %+.3f ppm\n",
      static_cast<long long>(worst), g["rtc_ppm"].get<double>());
}

// --gps-pty: a user writes NMEA into the second pty; the board's PPS edges come every board
// second (0.437 s + k). One RMC + GGA written between edges k and k + 1 at real-time pace gives
// edge k + 1 its time; after two agreeing edges the RTC is GPS time.
TEST(BoardGps, NmeaWrittenToTheGpsPtySetsTheClock) {
  const auto t_start = std::chrono::steady_clock::now();
  BoardProcess board({"--tcp", "0", "--start-time", "2000-01-01T00:00:00Z", "--gps-pty"}, "gpspty");
  ASSERT_FALSE(board.endpoint().empty()) << board.log();
  std::string path;
  for (int i = 0; i < 100 && path.empty(); ++i) {
    const std::string out = board.output();
    const auto p = out.find("gps ");
    if (p != std::string::npos && out.find('\n', p) != std::string::npos)
      path = out.substr(p + 4, out.find('\n', p) - p - 4);
    if (path.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_FALSE(path.empty()) << board.output();
  const int fd = ::open(path.c_str(), O_WRONLY | O_NOCTTY);
  ASSERT_GE(fd, 0) << path;
  const std::vector<std::string> lines = test::nmea_file(6, 0);
  auto real_s = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  };
  for (std::size_t i = 0; i < 4; ++i) {
    while (real_s() < 0.9 + static_cast<double>(i))
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    const std::string s = lines[3 * i] + "\r\n" + lines[3 * i + 1] + "\r\n";
    ASSERT_EQ(::write(fd, s.data(), s.size()), static_cast<ssize_t>(s.size()));
  }
  const auto r = run_lazo("board status --tcp 127.0.0.1:" + board.endpoint() + " --format json");
  const double at_s = real_s();
  ::close(fd);
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["gps"]["state"], "disciplined") << r.out;
  EXPECT_TRUE(j["gps"]["rtc_from_gps"].get<bool>());
  // GPS time at board time s is kGps0 + (s - 0.437 s); the board started just after t_start
  const auto clock = parse_iso8601(j["clock_utc"].get<std::string>().c_str(),
                                   j["clock_utc"].get<std::string>().size());
  ASSERT_TRUE(clock.has_value());
  // The phase: the clock at the last PPS edge (clock - the edge's age, both in the same STATUS)
  // is a whole GPS second -- it was set from a sentence at an edge, not from the wall clock.
  const double clock_s = static_cast<double>(clock->utc_us) * 1e-6;
  const double at_edge_s = clock_s - j["gps"]["pps_age_ms"].get<double>() * 1e-3 -
                           static_cast<double>(kGps0.utc_us) * 1e-6;
  EXPECT_NEAR(at_edge_s, std::round(at_edge_s), 0.005) << j.dump();
  // And the second: the board's clock started when the process did, a moment after t_start (a
  // sanitizer build under load takes a few tenths of a second to get there).
  const double expect_s = static_cast<double>(kGps0.utc_us) * 1e-6 + at_s - 0.437;
  EXPECT_LE(clock_s, expect_s + 0.05) << j["clock_utc"];
  EXPECT_GE(clock_s, expect_s - 1.0) << j["clock_utc"];
}

}  // namespace
}  // namespace lazo
