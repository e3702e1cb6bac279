// The optional GPS (firmware/app/include/lazo/fw/gps.hpp, docs/board.md "GPS"), in process:
// the Tracker on a VirtualBoard that replays NMEA (RMC + GGA + GSV, one second of sentences
// after each PPS edge) on a board clock that starts wrong and runs P ppm fast. The truth is the
// board's own record of each edge (board micros, the GPS second it marks, the RTC at that
// moment before the app saw the edge). Checks: the RTC is stepped to GPS time only after a
// valid fix and two agreeing edges, then stays within 1 ms of GPS time at every edge; the
// measured rate error is the simulated one; STATUS carries the GPS block (and its first 72
// bytes are the old body); a bad sentence never moves the clock; the station can come from GPS.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "lazo/fw/tracker.hpp"
#include "lazo/link/link.hpp"
#include "lazo/link/nmea.hpp"
#include "link_exchange.hpp"
#include "nmea_file.hpp"
#include "virtual_board.hpp"

namespace lazo {
namespace {

using vboard::VirtualBoard;
using vboard::VirtualBoardOptions;
using Mem = fw::TrackerMemory<4096, 256, 8, true>;
using Tracker = fw::Tracker<VirtualBoard, Mem>;

using test::kGps0;
using test::nmea_file;

struct Rig {
  explicit Rig(VirtualBoardOptions o, fw::GpsConfig gc = {}) : opts(std::move(o)) {
    opts.speed = 0;
    board = std::make_unique<VirtualBoard>(opts);
    tracker = std::make_unique<Tracker>(*board, fw::TrackerConfig{}, gc);
    tracker->boot();
  }
  void run_until(std::int64_t t_us) {
    while (board->micros() < t_us) {
      tracker->poll();
      board->idle(std::min(tracker->next_deadline_us(), t_us));
    }
  }
  // One native request (LinkClient, the host end) and its response body.
  std::vector<std::uint8_t> request(LinkType type) {
    LinkClient c;
    std::vector<std::uint8_t> body;
    const std::optional<LinkStatus> st = test::run_exchange(
        c, *board, *tracker, type, {}, 100000,
        [&] {
          for (std::size_t i = 0; i < c.tx_size(); ++i) board->feed_input(c.tx_data() + i, 1);
          c.consume_tx();
        },
        &body);
    EXPECT_EQ(st, std::optional<LinkStatus>(LinkStatus::kOk)) << "no response, or not OK";
    return body;
  }
  VirtualBoardOptions opts;
  std::unique_ptr<VirtualBoard> board;
  std::unique_ptr<Tracker> tracker;
};

// |RTC - GPS| at every edge from `first` on; returns the largest.
std::int64_t worst_error_from(const VirtualBoard& b, std::size_t first) {
  std::int64_t worst = 0;
  const auto& e = b.gps_edges();
  for (std::size_t k = first; k < e.size(); ++k)
    worst = std::max<std::int64_t>(worst, std::llabs(e[k].rtc_utc_us - e[k].gps_utc_us));
  return worst;
}

void disciplines(double ppm) {
  VirtualBoardOptions o;
  o.rtc_start = kGps0 - 3'723'456'789;  // wrong by an hour and change
  o.gps_lines = nmea_file(200, 5);
  o.gps_ppm = ppm;
  Rig r(o);
  ASSERT_EQ(r.board->gps_seconds(), 200u);
  r.run_until(200'000'000);
  const auto& e = r.board->gps_edges();
  ASSERT_EQ(e.size(), 200u);
  // No step before the fix (edges 0..5: the sentences before edge 6 were V / quality 0); the
  // first sentence with a fix is read after edge 5, so edge 6 is its edge; the step needs edge 7
  // to agree: the RTC is wrong until edge 7 and right from edge 8 on.
  for (std::size_t k = 0; k <= 7; ++k)
    EXPECT_GT(std::llabs(e[k].rtc_utc_us - e[k].gps_utc_us), 3'000'000'000LL) << k;
  const std::int64_t worst = worst_error_from(*r.board, 8);
  EXPECT_LE(worst, 1000) << "RTC within 1 ms of GPS at every edge after lock";
  // between corrections the RTC drifts one second's worth: ppm x 1 s (+1 us rounding)
  EXPECT_LE(worst, static_cast<std::int64_t>(std::ceil(std::fabs(ppm))) + 1);
  std::printf("ppm %+.1f: worst |RTC - GPS| at edges 8..199: %lld us\n", ppm,
              static_cast<long long>(worst));
  const LinkGpsStatus g = r.tracker->gps_status();
  EXPECT_EQ(g.state, static_cast<std::uint8_t>(fw::GpsState::kDisciplined));
  EXPECT_EQ(g.quality, 1);
  EXPECT_EQ(g.satellites, 9);
  EXPECT_EQ(g.pps_edges, 200u);
  EXPECT_NE(g.flags & kGpsFlagRtcFromGps, 0);
  // the rate error over the published 60 s windows: the simulated ppm (1e-3 ppm units)
  EXPECT_NEAR(g.rtc_ppm_milli, ppm * 1000, 20) << g.rtc_ppm_milli;
  std::printf("ppm %+.1f: measured %+.3f ppm\n", ppm, g.rtc_ppm_milli / 1000.0);
}

TEST(Gps, WrongClockIsSetAndDisciplinedWithinOneMillisecond) { disciplines(0); }
TEST(Gps, FastClock50PpmIsCorrectedAndMeasured) { disciplines(50); }
TEST(Gps, SlowClock120PpmIsCorrectedAndMeasured) { disciplines(-120); }

TEST(Gps, StatusCarriesTheGpsBlockAfterTheOldBody) {
  VirtualBoardOptions o;
  o.rtc_start = kGps0 + 5'000'000'000;
  o.gps_lines = nmea_file(30, 0);
  fw::GpsConfig gc;
  gc.station_from_gps = true;
  Rig r(o, gc);
  r.run_until(20'500'000);
  const std::vector<std::uint8_t> body = r.request(LinkType::kStatus);
  // the GPS block, then the motion block and the mount block
  ASSERT_EQ(body.size(), kLinkStatusMountOffset + kLinkStatusMountBytes);
  const LinkBoardStatus s = link_decode_status(body.data());  // what an old host reads
  EXPECT_EQ(s.clock_valid, 1);
  EXPECT_LT(std::llabs(s.clock_utc_us - (kGps0.utc_us + 20'500'000 - 437'000)), 2000);
  const LinkGpsStatus g = link_decode_status_gps(body.data() + kLinkStatusGpsOffset);
  EXPECT_EQ(g.state, static_cast<std::uint8_t>(fw::GpsState::kDisciplined));
  EXPECT_EQ(g.flags, kGpsFlagPosition | kGpsFlagRtcFromGps | kGpsFlagStationFromGps);
  EXPECT_EQ(g.lat_e7_deg, static_cast<std::int32_t>(std::lround(-(34 + 35.24118 / 60) * 1e7)));
  EXPECT_EQ(g.lon_e7_deg, static_cast<std::int32_t>(std::lround(-(58 + 31.20696 / 60) * 1e7)));
  EXPECT_EQ(g.height_mm, 25000);  // 11.0 m MSL + 14.0 m geoid separation
  EXPECT_LT(g.pps_age_ms, 1000u);
  // the GPS stops: no data after fix_timeout, the RTC keeps its time
  r.run_until(40'000'000);
  const LinkGpsStatus later = r.tracker->gps_status();
  EXPECT_EQ(later.state, static_cast<std::uint8_t>(fw::GpsState::kNoData));
  EXPECT_EQ(later.flags & kGpsFlagPosition, 0);
  EXPECT_GT(later.pps_age_ms, 10'000u);
}

TEST(Gps, WithoutReceiverBytesTheBlockSaysNone) {
  VirtualBoardOptions o;
  o.rtc_start = kGps0;
  Rig r(o);
  r.run_until(3'000'000);
  const std::vector<std::uint8_t> body = r.request(LinkType::kStatus);
  // the GPS block, then the motion block and the mount block
  ASSERT_EQ(body.size(), kLinkStatusMountOffset + kLinkStatusMountBytes);
  const LinkGpsStatus g = link_decode_status_gps(body.data() + kLinkStatusGpsOffset);
  EXPECT_EQ(g.state, static_cast<std::uint8_t>(fw::GpsState::kNone));
  EXPECT_EQ(g.pps_age_ms, 0xFFFFFFFFu);
  EXPECT_EQ(g.rtc_ppm_milli, INT32_MIN);
  EXPECT_EQ(g.pps_edges, 0u);
}

TEST(Gps, OneBadSentenceNeverMovesTheClock) {
  // Second 40's sentences claim an hour later (a receiver glitch), with a good checksum.
  std::vector<std::string> lines = nmea_file(80, 0);
  const std::vector<std::string> bad = nmea_file(1, 0, kGps0 + 3'640'000'000LL);
  lines[40 * 3] = bad[0];
  lines[40 * 3 + 1] = bad[1];
  VirtualBoardOptions o;
  o.rtc_start = kGps0 + 1'000'000;  // off by 1 s: a step after two agreeing edges
  o.gps_lines = lines;
  o.gps_ppm = 20;
  Rig r(o);
  r.run_until(80'000'000);
  const auto& e = r.board->gps_edges();
  ASSERT_EQ(e.size(), 80u);
  // the truth of edge 40 is the file's (bad) time: skip it; every other edge after lock is good
  std::int64_t worst = 0;
  for (std::size_t k = 3; k < e.size(); ++k)
    if (k != 40)
      worst = std::max<std::int64_t>(worst, std::llabs(e[k].rtc_utc_us - e[k].gps_utc_us));
  EXPECT_LE(worst, 21);
}

TEST(Gps, TimeSetFromTheHostIsStillObeyedAndTheGpsTakesOverAgain) {
  VirtualBoardOptions o;
  o.rtc_start = kGps0;
  o.gps_lines = nmea_file(60, 0);
  Rig r(o);
  r.run_until(10'000'000);
  std::uint8_t t[8];
  link_put_i64(t, kGps0.utc_us + 86'400'000'000LL);
  LinkClient c;
  ASSERT_TRUE(c.send(LinkType::kTimeSet, t, 8, r.board->micros()));
  for (std::size_t i = 0; i < c.tx_size(); ++i) r.board->feed_input(c.tx_data() + i, 1);
  c.consume_tx();
  r.tracker->poll();
  EXPECT_GT(r.board->rtc_now().utc_us - kGps0.utc_us, 86'000'000'000LL);
  r.run_until(20'000'000);
  // within two edges the GPS steps it back (a day off is a coarse step, two agreeing edges)
  EXPECT_LE(worst_error_from(*r.board, 14), 1);
}

}  // namespace
}  // namespace lazo

namespace lazo {
namespace {

// GpsDiscipline alone: a spurious PPS edge (noise on the line, 0.3 s into a second) after
// lock is counted and ignored, not taken as a 0.3 s phase error.
TEST(Gps, SpuriousEdgeIsAnOutlier) {
  fw::GpsDiscipline d;
  const std::vector<std::string> lines = nmea_file(4, 0);
  std::int64_t rtc_offset = 0;  // RTC = kGps0 + offset + board time
  auto rtc_at = [&](std::int64_t board_us) {
    return Instant{kGps0.utc_us + rtc_offset + board_us};
  };
  auto edge = [&](std::int64_t board_us) {
    const auto c = d.on_pps(board_us, rtc_at(board_us), true, false);
    if (c.set) rtc_offset = c.utc_at_edge.utc_us - kGps0.utc_us - board_us;
    d.applied(c, c.set, board_us);
    return c;
  };
  rtc_offset = 7'000'000;  // 7 s wrong
  for (int k = 0; k < 4; ++k) {
    edge(static_cast<std::int64_t>(k) * 1'000'000);
    for (int i = 0; i < 3; ++i) {
      const std::string s = lines[static_cast<std::size_t>(k * 3 + i)] + "\r\n";
      d.on_bytes(reinterpret_cast<const std::uint8_t*>(s.data()), s.size(),
                 static_cast<std::int64_t>(k) * 1'000'000 + 100'000);
    }
  }
  // edges 1 (first sentence) and 2 (agrees) stepped the clock: edge k is kGps0 + (k - 1) s... here
  // the file's second k is read after edge k, so edge k + 1 is second k + 1
  EXPECT_TRUE(d.rtc_set_by_gps());
  EXPECT_EQ(rtc_at(3'000'000).utc_us, kGps0.utc_us + 3'000'000);
  const auto spurious = edge(3'300'000);
  EXPECT_FALSE(spurious.set);
  EXPECT_EQ(d.outlier_edges(), 1u);
  EXPECT_EQ(rtc_at(3'300'000).utc_us, kGps0.utc_us + 3'300'000);
}

}  // namespace
}  // namespace lazo
