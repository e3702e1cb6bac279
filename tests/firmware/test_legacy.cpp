// labosat-v1, the reference design's upload, both ways:
//   * our host (`lazo upload --protocol labosat-v1`) against an INDEPENDENT board peer written
//     here from docs/protocol.md section 3 alone (plain reads and writes on a pty master; no
//     lazo protocol code): every stage's bytes are checked.
//   * our host against our board (lazo-board over a pty): the board stores exactly the plan
//     (its CRC, as reported by `lazo board status`, equals the file's words in the stored form)
//     and set its clock from stage 2.
//   * an independent host of full 1000-word blocks written here against our board: the board
//     acknowledges each stage, each 1000-word block, and answers 0x01 at the end; then a plan
//     executes from it. (The reference host's own pauses, after 999 words and then every 1000,
//     and every plan size around them: test_labosat_boundary.cpp.)
#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <sys/time.h>
#include <termios.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <thread>
#include <vector>

#include "board_runner.hpp"
#include "lazo/base/crc32.hpp"
#include "tools/cli_runner.hpp"

namespace lazo {
namespace {

using test::BoardProcess;
using test::run_lazo;

const std::string kPlan = test::kReferencePlanArgs + " --format labosat-v1 --dt-ms 100";

std::uint32_t be32(const std::uint8_t* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) |
         p[3];
}
void put_be32(std::uint32_t v, std::uint8_t* p) {
  p[0] = static_cast<std::uint8_t>(v >> 24);
  p[1] = static_cast<std::uint8_t>(v >> 16);
  p[2] = static_cast<std::uint8_t>(v >> 8);
  p[3] = static_cast<std::uint8_t>(v);
}
double now_s() {
  timeval tv{};
  gettimeofday(&tv, nullptr);
  return static_cast<double>(tv.tv_sec) + static_cast<double>(tv.tv_usec) * 1e-6;
}

// The LABOSAT1 file of docs/cli-plan.md, read by hand.
struct File {
  std::uint32_t ref = 0, count = 0, start_el = 0, culm = 0;
  std::int32_t dir = 0, start_az = 0;
  std::vector<std::uint32_t> words;
};
File read_file(const std::string& path) {
  const std::string s = test::slurp(path);
  const auto* d = reinterpret_cast<const std::uint8_t*>(s.data());
  File f;
  f.ref = be32(d + 8);
  f.count = be32(d + 12);
  f.start_el = be32(d + 16);
  f.culm = be32(d + 20);
  f.dir = static_cast<std::int32_t>(be32(d + 24));
  f.start_az = static_cast<std::int32_t>(be32(d + 28));
  for (std::uint32_t i = 0; i < f.count; ++i) f.words.push_back(be32(d + 64 + 4 * i));
  return f;
}

// The 2022 reference pass. A labosat-v1 upload gives the board this host's clock, by which that
// pass is over: `lazo upload` refuses it unless --force, which these protocol tests give.
std::string make_plan(const std::string& tag) {
  const std::string out = ::testing::TempDir() + "lazo_legacy_" + std::to_string(::getpid()) + "_" +
                          tag + ".bin";
  const auto r = run_lazo(kPlan + " -o " + out);
  EXPECT_EQ(r.rc, 0) << r.err;
  return out;
}

// Blocking exact read with a timeout on a non-blocking fd.
bool read_exact(int fd, std::uint8_t* buf, std::size_t n, int timeout_ms = 5000) {
  std::size_t got = 0;
  while (got < n) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, timeout_ms) <= 0) return false;
    const ssize_t k = ::read(fd, buf + got, n - got);
    if (k > 0) got += static_cast<std::size_t>(k);
    else if (k < 0 && errno != EAGAIN && errno != EIO) return false;
    else if (k < 0) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return true;
}
void write_byte(int fd, std::uint8_t b) { ASSERT_EQ(::write(fd, &b, 1), 1); }

// The board's end of a labosat-v1 upload over a pseudo-terminal: the master (non-blocking) and
// the slave, held open (`keep`) in raw mode before `lazo upload` opens it; slave empty when no
// pseudo-terminal could be had.
struct RawPty {
  int master = -1;
  int keep = -1;
  std::string slave;
};
RawPty open_raw_pty() {
  RawPty p;
  p.master = ::posix_openpt(O_RDWR | O_NOCTTY);
  if (p.master < 0 || ::grantpt(p.master) != 0 || ::unlockpt(p.master) != 0) return p;
  p.slave = ::ptsname(p.master);
  p.keep = ::open(p.slave.c_str(), O_RDWR | O_NOCTTY);
  termios t{};
  ::tcgetattr(p.keep, &t);
  ::cfmakeraw(&t);
  ::tcsetattr(p.keep, TCSANOW, &t);
  ::fcntl(p.master, F_SETFL, ::fcntl(p.master, F_GETFL) | O_NONBLOCK);
  return p;
}

// `lazo upload PLAN --protocol labosat-v1 --force` to the pseudo-terminal `slave`, on a thread
// (the test plays the board on the master); its result in *host when the thread ends.
std::thread start_upload(const std::string& plan, const std::string& slave, test::CliResult* host) {
  return std::thread([plan, slave, host] {
    *host = run_lazo("upload " + plan + " --protocol labosat-v1 --force --port " + slave);
  });
}

TEST(Legacy, OurHostAgainstAnIndependentBoardPeer) {
  const std::string plan = make_plan("peer");
  const File f = read_file(plan);
  ASSERT_GT(f.count, 2000u);  // at least three 1000-word blocks

  const RawPty pty = open_raw_pty();
  ASSERT_FALSE(pty.slave.empty()) << "no pseudo-terminal";
  const int m = pty.master, keep = pty.keep;

  test::CliResult host;
  std::thread th = start_upload(plan, pty.slave, &host);

  std::uint8_t b[16];
  // 1. 01 -> 01
  ASSERT_TRUE(read_exact(m, b, 1));
  EXPECT_EQ(b[0], 0x01);
  write_byte(m, 0x01);
  // 2. unix time at a whole second
  ASSERT_TRUE(read_exact(m, b, 4));
  const double arrived = now_s();
  const std::uint32_t clock = be32(b);
  EXPECT_NEAR(static_cast<double>(clock), arrived, 1.5);
  EXPECT_LT(arrived - static_cast<double>(clock), 0.3) << "sent right after the whole second";
  write_byte(m, 0x01);
  // 3. alarm = reference time
  ASSERT_TRUE(read_exact(m, b, 4));
  EXPECT_EQ(be32(b), f.ref);
  write_byte(m, 0x01);
  // 4. number of points, start elevation, culmination
  ASSERT_TRUE(read_exact(m, b, 12));
  EXPECT_EQ(be32(b), f.count);
  EXPECT_EQ(be32(b + 4), f.start_el);
  EXPECT_EQ(be32(b + 8), f.culm);
  write_byte(m, 0x01);
  // 5. direction as text NUL-padded to 4, start azimuth as text NUL-padded to 7
  ASSERT_TRUE(read_exact(m, b, 11));
  char dir_text[5] = {}, az_text[8] = {};
  std::memcpy(dir_text, b, 4);
  std::memcpy(az_text, b + 4, 7);
  EXPECT_EQ(std::string(dir_text), std::to_string(f.dir));
  EXPECT_EQ(std::string(az_text), std::to_string(f.start_az));
  for (std::size_t i = std::strlen(dir_text); i < 4; ++i) EXPECT_EQ(b[i], 0);
  for (std::size_t i = 4 + std::strlen(az_text); i < 11; ++i) EXPECT_EQ(b[i], 0);
  write_byte(m, 0x01);
  // 6. points; the reference host waits for 01 before its 1000th, 2000th, ... point counted
  // from 1 (0-based 999, 1999, ...: 999 words, then every 1000): nothing may arrive early, so
  // at each pause the line must be silent until we acknowledge.
  std::vector<std::uint8_t> w(4);
  for (std::uint32_t i = 0; i < f.count; ++i) {
    if ((i + 1) % 1000 == 0) {
      pollfd p{m, POLLIN, 0};
      EXPECT_EQ(::poll(&p, 1, 100), 0)
          << "host sent word " << i << " before the block acknowledgement";
      write_byte(m, 0x01);
    }
    ASSERT_TRUE(read_exact(m, w.data(), 4)) << "word " << i;
    ASSERT_EQ(be32(w.data()), f.words[i]) << "word " << i;
  }
  // 7. stored
  write_byte(m, 0x01);
  th.join();
  EXPECT_EQ(host.rc, 0) << host.err;
  EXPECT_NE(host.out.find("stored      labosat-v1, " + std::to_string(f.count) + " words"),
            std::string::npos)
      << host.out;
  ::close(keep);
  ::close(m);
}

TEST(Legacy, OurHostReportsAnEepromFailure) {
  const std::string plan = make_plan("fail");
  const File f = read_file(plan);
  const RawPty pty = open_raw_pty();
  ASSERT_FALSE(pty.slave.empty()) << "no pseudo-terminal";
  const int m = pty.master, keep = pty.keep;
  test::CliResult host;
  std::thread th = start_upload(plan, pty.slave, &host);
  std::vector<std::uint8_t> buf(4 * f.count + 64);
  const std::size_t stage[] = {1, 4, 4, 12, 11};
  for (std::size_t n : stage) {
    ASSERT_TRUE(read_exact(m, buf.data(), n));
    write_byte(m, 0x01);
  }
  for (std::uint32_t i = 0; i < f.count; ++i) {
    if ((i + 1) % 1000 == 0) write_byte(m, 0x01);
    ASSERT_TRUE(read_exact(m, buf.data(), 4));
  }
  write_byte(m, 0x02);
  th.join();
  EXPECT_EQ(host.rc, 1);
  EXPECT_NE(host.err.find("failure (0x02)"), std::string::npos) << host.err;
  ::close(keep);
  ::close(m);
}

// The stored form the board keeps (docs/board.md): 6 big-endian u32 then the words.
std::uint32_t stored_crc(const File& f) {
  std::vector<std::uint8_t> s(24 + 4 * f.words.size());
  put_be32(f.ref, s.data());
  put_be32(f.count, s.data() + 4);
  put_be32(f.start_el, s.data() + 8);
  put_be32(f.culm, s.data() + 12);
  put_be32(static_cast<std::uint32_t>(f.dir), s.data() + 16);
  put_be32(static_cast<std::uint32_t>(f.start_az), s.data() + 20);
  for (std::size_t i = 0; i < f.words.size(); ++i) put_be32(f.words[i], s.data() + 24 + 4 * i);
  return crc32(s.data(), s.size());
}

TEST(Legacy, OurHostAgainstOurBoard) {
  const std::string plan = make_plan("ours");
  const File f = read_file(plan);
  BoardProcess board({"--rtc-invalid"}, "legacy");
  ASSERT_FALSE(board.endpoint().empty()) << board.log();
  const auto up = run_lazo("upload " + plan + " --protocol labosat-v1 --force --port " +
                           board.endpoint());
  ASSERT_EQ(up.rc, 0) << up.err << board.log();
  // The same board also answers the native protocol: what did it store?
  const auto st = run_lazo("board status --port " + board.endpoint() + " --format json");
  ASSERT_EQ(st.rc, 0) << st.err;
  char id[16];
  std::snprintf(id, sizeof id, "%08X", stored_crc(f));
  EXPECT_NE(st.out.find("\"kind\": \"labosat-v1\""), std::string::npos) << st.out;
  EXPECT_NE(st.out.find(std::string("\"id\": \"") + id + "\""), std::string::npos) << st.out;
  EXPECT_NE(st.out.find("\"clock_valid\": true"), std::string::npos) << st.out;  // set by stage 2
  // The clock came from stage 2 (whole seconds): within ~1.5 s of this host.
  const auto pos = st.out.find("\"clock_offset_ms\": ");
  ASSERT_NE(pos, std::string::npos);
  EXPECT_LT(std::fabs(std::stod(st.out.substr(pos + 19))), 1500.0) << st.out;
}

// A labosat-v1 plan can also travel over the native protocol (kind 2): same stored bytes.
TEST(Legacy, LabosatPlanOverTheNativeProtocol) {
  const std::string plan = make_plan("native");
  const File f = read_file(plan);
  BoardProcess board({"--tcp", "0", "--start-time", "2022-08-22T19:00:00Z"}, "legacy_native");
  ASSERT_FALSE(board.endpoint().empty());
  const auto up = run_lazo("upload " + plan + " --tcp 127.0.0.1:" + board.endpoint() +
                           " --no-time-sync");
  ASSERT_EQ(up.rc, 0) << up.err;
  EXPECT_NE(up.out.find("(labosat-v1, " + std::to_string(24 + 4 * f.count) + " bytes)"),
            std::string::npos)
      << up.out;
  const auto st = run_lazo("board status --tcp 127.0.0.1:" + board.endpoint() + " --format json");
  char id[16];
  std::snprintf(id, sizeof id, "%08X", stored_crc(f));
  EXPECT_NE(st.out.find(std::string("\"id\": \"") + id + "\""), std::string::npos) << st.out;
  EXPECT_NE(st.out.find("\"state\": \"armed\""), std::string::npos) << st.out;
  EXPECT_NE(st.out.find("\"alarm_utc\": \"2022-08-22T19:38:57Z\""), std::string::npos) << st.out;
}

// An independent host that sends full 1000-word blocks (it waits for 01 before the 0-based
// word 1000, 2000, ...; the reference host's own pauses are tested in test_labosat_boundary.cpp)
// against our board: stage replies, block pacing, the final 0x01; and the board then executes
// it (clock set to before the pass).
TEST(Legacy, IndependentHostAgainstOurBoardThenExecutes) {
  const std::string plan = make_plan("exec");
  const File f = read_file(plan);
  const std::string dir = ::testing::TempDir() + "lazo_legacy_exec_" + std::to_string(::getpid());
  ASSERT_EQ(std::system(("mkdir -p " + dir).c_str()), 0);
  const std::string steps = dir + "/steps.log";
  BoardProcess board({"--speed", "60", "--step-log", steps, "--el-above-switch-steps", "200",
                      "--exit-after-passes", "1"},
                     "legacy_exec");
  ASSERT_FALSE(board.endpoint().empty()) << board.log();
  const int fd = ::open(board.endpoint().c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
  ASSERT_GE(fd, 0);
  termios t{};
  ::tcgetattr(fd, &t);
  ::cfmakeraw(&t);
  ::tcsetattr(fd, TCSANOW, &t);
  std::uint8_t b[16];
  auto ack = [&](const char* what) {
    ASSERT_TRUE(read_exact(fd, b, 1)) << what;
    ASSERT_EQ(b[0], 0x01) << what;
  };
  write_byte(fd, 0x01);
  ack("stage 1");
  put_be32(
      f.ref - 300,
      b);  // the board's clock: 300 s before the reference time (4 s of real time to its alarm)
  ASSERT_EQ(::write(fd, b, 4), 4);
  ack("stage 2");
  put_be32(f.ref, b);
  ASSERT_EQ(::write(fd, b, 4), 4);
  ack("stage 3");
  put_be32(f.count, b);
  put_be32(f.start_el, b + 4);
  put_be32(f.culm, b + 8);
  ASSERT_EQ(::write(fd, b, 12), 12);
  ack("stage 4");
  std::memset(b, 0, sizeof b);
  const std::string d = std::to_string(f.dir), a = std::to_string(f.start_az);
  std::memcpy(b, d.data(), d.size());
  std::memcpy(b + 4, a.data(), a.size());
  ASSERT_EQ(::write(fd, b, 11), 11);
  ack("stage 5");
  for (std::uint32_t i = 0; i < f.count; ++i) {
    if (i > 0 && i % 1000 == 0) ack("block");
    put_be32(f.words[i], b);
    std::size_t put = 0;
    while (put < 4) {
      const ssize_t k = ::write(fd, b + put, 4 - put);
      if (k > 0) put += static_cast<std::size_t>(k);
      else std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }
  ack("stage 7 (stored)");
  ::close(fd);
  board.unpace();  // the pass on the simulated clock, unpaced: the step log is the same
  ASSERT_EQ(board.wait(180.0), 0) << board.log();

  // Replay: azimuth from 0 (aligned by hand), elevation from the switch (0 steps); at each word's
  // time (after the positioning) the position must be the word-by-word signed sum.
  std::ifstream in(steps);
  std::string line;
  std::vector<std::pair<std::int64_t, std::pair<int, int>>> s;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    long long tu = 0;
    int ax = 0, dr = 0;
    ss >> tu >> ax >> dr;
    s.push_back({tu, {ax, dr}});
  }
  ASSERT_FALSE(s.empty());
  const std::int64_t ref_us = static_cast<std::int64_t>(f.ref) * 1'000'000;
  std::int64_t pos[2] = {0, 200};
  std::size_t k = 0;
  std::int64_t want[2] = {f.start_az, static_cast<std::int64_t>(f.start_el)};
  int worst = 0;
  for (std::uint32_t i = 0; i < f.count; ++i) {
    const std::uint32_t w = f.words[i];
    const std::uint32_t tms = w >> 8;
    const int az = static_cast<int>((w >> 4) & 0xF), el = static_cast<int>(w & 0xF);
    want[0] += f.dir * az;
    want[1] += (tms < f.culm ? 1 : -1) * el;
    // the steps of word i are issued from its time on, 200 us apart: look 5 ms later
    const std::int64_t until = ref_us + static_cast<std::int64_t>(tms) * 1000 + 5000;
    while (k < s.size() && s[k].first <= until) {
      pos[s[k].second.first] += s[k].second.second;
      ++k;
    }
    if (i + 1 < f.count && (f.words[i + 1] >> 8) * 1000 <= tms * 1000 + 5000)
      continue;  // next word too close
    worst = std::max(worst, static_cast<int>(std::max(std::llabs(pos[0] - want[0]),
                                                      std::llabs(pos[1] - want[1]))));
  }
  EXPECT_EQ(worst, 0);
  std::printf("[ legacy ] %u words executed; worst step difference at word times %d\n", f.count,
              worst);
}

}  // namespace
}  // namespace lazo
