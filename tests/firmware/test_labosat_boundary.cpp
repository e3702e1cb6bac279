// labosat-v1 stage 6, the block boundary, against the PEER's behaviour.
//
// The reference host (docs/protocol.md section 3, stages 1-7) counts its points with a counter
// that starts at 0 and is incremented BEFORE each point is sent; when the counter is a multiple
// of 1000 it first waits for 0x01. So it waits after 999 points, then after every 1000 further
// points, and at the end reads one byte (0x01 stored, 0x02 EEPROM failure). RefHost below is a
// test double written from that description alone (its own byte encoding, no lazo protocol
// code): the whole session, byte for byte, paced at 115200 baud on a simulated clock. BlockHost
// is the other kind of host the board must accept: full 1000-word blocks (it waits for 0x01
// before the 0-based word 1000, 2000, ...), as older lazo hosts do.
//
// Each plan of 1, 998, 999, 1000, 1001, 1999, 2000, 2474 and 32768 words goes
//   (a) through RefHost and through BlockHost into the firmware app (fw::Tracker on an
//       in-process VirtualBoard, simulated clock: no wall-clock waits), and
//   (b) through `lazo upload --protocol labosat-v1` into the same firmware app on a pty;
// each time: the session ends with the board's 0x01, the board sent exactly the bytes the
// host reads (no extra 0x01 a host would take for its final byte), the stored words are the
// plan's, and the played step log, after a power cycle to just before the pass, is the words
// (every word's steps at its millisecond, 200 us apart, in the header's directions).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstring>
#include <deque>
#include <fstream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "board_runner.hpp"
#include "lazo/fw/memory_configs.hpp"
#include "lazo/fw/plan_store.hpp"
#include "lazo/fw/tracker.hpp"
#include "lazo/host/io/labosat_file.hpp"
#include "tools/cli_runner.hpp"
#include "virtual_board.hpp"

namespace lazo {
namespace {

using vboard::VirtualBoard;
using vboard::VirtualBoardOptions;
// The STM32F103C8 image's memory (the legacy block buffer is its 4000-byte plan buffer).
using Mem = fw::StmC8Memory;
using Tracker = fw::Tracker<VirtualBoard, Mem>;

constexpr std::int64_t kByteUs = 87;  // one byte at 115200 baud, 8N1 (10 bits = 86.8 us)
constexpr std::int64_t kHostEpochUs = 1'766'000'000LL * 1'000'000;  // the hosts' UTC at sim time 0
const std::size_t kSizes[] = {1, 998, 999, 1000, 1001, 1999, 2000, 2474, 32768};
// The reference board's 4 x AT24C256 (128 KiB). Our board keeps two slots (the stored plan stays
// until the new one is verified) and the board's mount (two 192-byte copies at the end of the
// second slot), so one slot holds (65536 - 64 - 384 - 24) / 4 = 16266 words; the plans beyond
// that go to a board with 512 KiB (two AT24CM02).
std::uint32_t eeprom_for(std::size_t words) { return words > 16266 ? 16 * 32768 : 4 * 32768; }

// ---- the plan --------------------------------------------------------------------------------
struct Plan {
  std::uint32_t ref_s = 0;
  std::uint32_t count = 0;
  std::uint32_t start_el = 0;
  std::uint32_t culm = 0;
  std::int32_t dir = 1;
  std::int32_t start_az = 0;
  std::vector<std::uint32_t> words;
};

// n words, 5..7 ms apart, steps in every nibble value the budget allows; the motion stays inside
// a real mount (azimuth within +-270 deg, elevation 0..90 deg at 0.05625 deg a step): the
// elevation rises until the culmination (the middle word) and comes down by the same steps.
Plan make_plan(std::size_t n, std::uint32_t ref_s) {
  Plan p;
  p.ref_s = ref_s;
  p.count = static_cast<std::uint32_t>(n);
  p.dir = n % 2 == 0 ? 1 : -1;
  p.start_az = p.dir > 0 ? -1200 : 1200;
  p.start_el = 40;
  std::uint32_t rnd = 12345u + static_cast<std::uint32_t>(n);
  auto next = [&] {
    rnd = rnd * 1664525u + 1013904223u;
    return rnd >> 8;
  };
  const std::uint32_t az_max =
      n >= 6000 ? 0 : std::min<std::uint32_t>(15, static_cast<std::uint32_t>(6000 / n));
  const std::uint32_t el_max =
      n >= 1600 ? 0 : std::min<std::uint32_t>(15, static_cast<std::uint32_t>(1600 / n));
  std::vector<std::uint32_t> t(n), az(n), el(n);
  std::uint32_t tm = 1000;
  for (std::size_t i = 0; i < n; ++i) {
    t[i] = tm;
    tm += 5 + next() % 3;
    az[i] = az_max > 0 ? next() % (az_max + 1) : (next() % 8 == 0 ? 1 : 0);
    el[i] = el_max > 0 ? next() % (el_max + 1) : (next() % 16 == 0 ? 1 : 0);
  }
  const std::size_t mid = n / 2;
  for (std::size_t i = mid; i < n; ++i) el[i] = el[n - 1 - i];  // down by the steps it went up
  p.culm = t[mid];
  for (std::size_t i = 0; i < n; ++i) p.words.push_back(t[i] << 8 | az[i] << 4 | el[i]);
  return p;
}

void be32(std::uint32_t v, std::vector<std::uint8_t>& out) {
  for (int s = 24; s >= 0; s -= 8) out.push_back(static_cast<std::uint8_t>(v >> s));
}
std::uint32_t get_be32(const std::uint8_t* p) {
  return std::uint32_t{p[0]} << 24 | std::uint32_t{p[1]} << 16 | std::uint32_t{p[2]} << 8 | p[3];
}
// ASCII decimal, NUL-padded to `width` bytes (stage 5).
void ascii_field(std::int32_t v, std::size_t width, std::vector<std::uint8_t>& out) {
  char text[16] = {};
  std::snprintf(text, sizeof text, "%d", static_cast<int>(v));
  for (std::size_t i = 0; i < width; ++i)
    out.push_back(static_cast<std::uint8_t>(text[i < std::strlen(text) ? i : 15]));
}

// ---- the host test doubles ---------------------------------------------------------------------
// A host is a script of operations run on the simulated clock. The wire carries its bytes one
// per kByteUs; the board's bytes reach it at once and wait in its input buffer until it reads.
struct Op {
  enum Kind { kSend, kWaitAck, kWholeSecondClock, kPause, kReadFinal } kind;
  std::vector<std::uint8_t> bytes;  // kSend
  std::string what;                 // kWaitAck: which stage / point
  std::int64_t pause_us = 0;        // kPause
};

class HostDouble {
 public:
  explicit HostDouble(std::vector<Op> ops) : ops_(std::move(ops)) {}

  // Board -> host.
  void receive(std::uint8_t b) {
    in_.push_back(b);
    ++received_;
  }
  // Runs the script as far as it can at `now`; the host's bytes go into `wire` with due times.
  void run(std::int64_t now, std::deque<std::pair<std::int64_t, std::uint8_t>>& wire) {
    while (pc_ < ops_.size()) {
      const Op& op = ops_[pc_];
      switch (op.kind) {
        case Op::kSend:
          for (std::uint8_t b : op.bytes) {
            wire_free_ = std::max(wire_free_, now) + kByteUs;
            wire.emplace_back(wire_free_, b);
          }
          break;
        case Op::kWaitAck:
          // Reads until a 01 comes (the reference host waits for exactly that byte).
          while (!in_.empty() && in_.front() != 0x01) {
            unexpected_.push_back(op.what + ": byte " + std::to_string(in_.front()));
            in_.pop_front();
          }
          if (in_.empty()) return;
          in_.pop_front();
          break;
        case Op::kWholeSecondClock: {
          // Stage 2: waits for the next whole second of its clock, sends that unix time.
          const std::int64_t utc = kHostEpochUs + std::max(now, wire_free_);
          if (until_ < 0) until_ = (utc / 1'000'000 + 1) * 1'000'000 - kHostEpochUs;
          if (now < until_) return;
          std::vector<std::uint8_t> b;
          be32(static_cast<std::uint32_t>((kHostEpochUs + now) / 1'000'000), b);
          sent_clock_s_ = get_be32(b.data());
          for (std::uint8_t x : b) {
            wire_free_ = std::max(wire_free_, now) + kByteUs;
            wire.emplace_back(wire_free_, x);
          }
          until_ = -1;
          break;
        }
        case Op::kPause:
          if (until_ < 0) until_ = std::max(now, wire_free_) + op.pause_us;
          if (now < until_) return;
          until_ = -1;
          break;
        case Op::kReadFinal:
          if (in_.empty()) return;
          final_ = in_.front();
          in_.pop_front();
          break;
      }
      ++pc_;
    }
  }
  [[nodiscard]] bool done() const { return pc_ >= ops_.size(); }
  [[nodiscard]] std::int64_t wake_us() const { return until_; }  // -1: waits for input only
  [[nodiscard]] std::string where() const { return pc_ < ops_.size() ? ops_[pc_].what : "done"; }
  [[nodiscard]] int final_byte() const { return final_; }
  [[nodiscard]] std::size_t received() const { return received_; }
  [[nodiscard]] std::size_t unread() const { return in_.size(); }
  [[nodiscard]] const std::vector<std::string>& unexpected() const { return unexpected_; }
  [[nodiscard]] std::uint32_t sent_clock_s() const { return sent_clock_s_; }

 private:
  std::vector<Op> ops_;
  std::size_t pc_ = 0;
  std::deque<std::uint8_t> in_;
  std::int64_t wire_free_ = 0;
  std::int64_t until_ = -1;
  int final_ = -1;
  std::size_t received_ = 0;
  std::vector<std::string> unexpected_;
  std::uint32_t sent_clock_s_ = 0;
};

Op send(std::vector<std::uint8_t> b, std::string what = "") {
  return Op{Op::kSend, std::move(b), std::move(what)};
}
Op wait_ack(std::string what) { return Op{Op::kWaitAck, {}, std::move(what)}; }

// Steps 1-5, the same for both hosts.
std::vector<Op> stages_1_to_5(const Plan& p) {
  std::vector<Op> ops;
  ops.push_back(send({0x01}, "stage 1"));
  ops.push_back(wait_ack("stage 1"));
  ops.push_back(Op{Op::kWholeSecondClock, {}, "stage 2"});
  ops.push_back(wait_ack("stage 2 (clock)"));
  std::vector<std::uint8_t> b;
  be32(p.ref_s, b);
  ops.push_back(send(b, "stage 3"));
  ops.push_back(wait_ack("stage 3 (alarm)"));
  b.clear();
  be32(p.count, b);
  be32(p.start_el, b);
  be32(p.culm, b);
  ops.push_back(send(b, "stage 4"));
  ops.push_back(wait_ack("stage 4 (count, start el, culmination)"));
  b.clear();
  ascii_field(p.dir, 4, b);
  ascii_field(p.start_az, 7, b);
  ops.push_back(send(b, "stage 5"));
  ops.push_back(wait_ack("stage 5 (direction, start azimuth)"));
  return ops;
}

// The reference host, step 6 as its code counts.
std::vector<Op> reference_host(const Plan& p, std::size_t* pauses) {
  std::vector<Op> ops = stages_1_to_5(p);
  *pauses = 0;
  std::uint32_t counter = 0;
  for (std::uint32_t w : p.words) {
    counter += 1;
    if (counter % 1000 == 0) {
      ops.push_back(wait_ack("before point " + std::to_string(counter)));
      ++*pauses;
    }
    std::vector<std::uint8_t> b;
    be32(w, b);
    ops.push_back(send(b, "point " + std::to_string(counter)));
  }
  ops.push_back(Op{Op::kReadFinal, {}, "stage 7 (final byte)"});
  return ops;
}

// A host of full 1000-word blocks: block k >= 1 after a 01. `gap_us` > 0: it also pauses that
// long before the last word of every block (a host that does not wait but is slow).
std::vector<Op> block_host(const Plan& p, std::size_t* pauses, std::int64_t gap_us = 0) {
  std::vector<Op> ops = stages_1_to_5(p);
  *pauses = 0;
  for (std::size_t first = 0; first < p.words.size(); first += 1000) {
    if (first > 0) {
      ops.push_back(wait_ack("before word " + std::to_string(first)));
      ++*pauses;
    }
    const std::size_t end = std::min(p.words.size(), first + 1000);
    std::vector<std::uint8_t> b;
    for (std::size_t i = first; i < end; ++i) {
      if (gap_us > 0 && i + 1 == end && end - first == 1000) {
        ops.push_back(send(b));
        ops.push_back(Op{Op::kPause, {}, "gap", gap_us});
        b.clear();
      }
      be32(p.words[i], b);
    }
    ops.push_back(send(b));
  }
  ops.push_back(Op{Op::kReadFinal, {}, "stage 7 (final byte)"});
  return ops;
}

// ---- checks on the board -----------------------------------------------------------------------
// The stored plan (kind labosat: 24-byte header, then the words).
bool stored_plan(VirtualBoard& b, Plan* out) {
  fw::PlanStore<VirtualBoard> st(b);
  if (st.scan() < 0 || st.active_header().kind != PlanKind::kLabosat) return false;
  std::vector<std::uint8_t> d(st.active_header().length);
  if (d.size() < 24 || !st.read_active(0, d.data(), d.size())) return false;
  out->ref_s = get_be32(d.data());
  out->count = get_be32(d.data() + 4);
  out->start_el = get_be32(d.data() + 8);
  out->culm = get_be32(d.data() + 12);
  out->dir = static_cast<std::int32_t>(get_be32(d.data() + 16));
  out->start_az = static_cast<std::int32_t>(get_be32(d.data() + 20));
  out->words.clear();
  for (std::size_t off = 24; off + 4 <= d.size(); off += 4)
    out->words.push_back(get_be32(d.data() + off));
  return true;
}

void expect_same_plan(const Plan& got, const Plan& want, const std::string& what) {
  EXPECT_EQ(got.ref_s, want.ref_s) << what;
  EXPECT_EQ(got.count, want.count) << what;
  EXPECT_EQ(got.start_el, want.start_el) << what;
  EXPECT_EQ(got.culm, want.culm) << what;
  EXPECT_EQ(got.dir, want.dir) << what;
  EXPECT_EQ(got.start_az, want.start_az) << what;
  ASSERT_EQ(got.words.size(), want.words.size()) << what;
  for (std::size_t i = 0; i < want.words.size(); ++i)
    ASSERT_EQ(got.words[i], want.words[i]) << what << ": word " << i;
}

// Power-cycles a board with this EEPROM to 20 s before the alarm, plays the pass, and compares
// the step log from the reference time on with the words: word i's steps at ref + t_i ms, then
// every 200 us, azimuth (axis 0) in the header's direction and elevation (axis 1) up before the
// culmination instant, down from it, both axes at the same instants.
void expect_played(const std::vector<std::uint8_t>& eeprom, const Plan& p,
                   const std::string& what) {
  const std::string log = ::testing::TempDir() + "lazo_boundary_" + std::to_string(::getpid()) +
                          ".steps";
  {
    VirtualBoardOptions o;
    o.speed = 0;
    o.eeprom_bytes = static_cast<std::uint32_t>(eeprom.size());
    o.eeprom_initial = eeprom;
    o.rtc_start = Instant::from_unix_s(p.ref_s - 60 - 20);
    o.step_log = log;
    o.el_above_switch_steps = 100;
    VirtualBoard b(o);
    Tracker t(b, fw::TrackerConfig{});
    t.boot();
    ASSERT_EQ(t.state(), fw::TrackerState::kArmed) << what;
    const std::int64_t end = static_cast<std::int64_t>((p.words.back() >> 8) + 200'000) * 1000;
    while (t.passes_done() == 0 && b.micros() < end) {
      t.poll();
      b.idle(t.next_deadline_us());
    }
    ASSERT_EQ(t.passes_done(), 1u) << what << ": state " << fw::to_string(t.state()) << ", error "
                                   << fw::to_string(t.last_error());
  }
  const std::int64_t ref_us = static_cast<std::int64_t>(p.ref_s) * 1'000'000;
  std::vector<test::LoggedStep> want;
  for (std::uint32_t w : p.words) {
    const std::int64_t t_ms = w >> 8;
    const int az = static_cast<int>(w >> 4 & 15), el = static_cast<int>(w & 15);
    const int el_dir = static_cast<std::uint32_t>(t_ms) < p.culm ? 1 : -1;
    for (int k = 0; k < std::max(az, el); ++k) {
      const std::int64_t at = ref_us + t_ms * 1000 + 200 * k;
      if (k < az) want.push_back({at, 0, p.dir});
      if (k < el) want.push_back({at, 1, el_dir});
    }
  }
  std::vector<test::LoggedStep> got;
  for (const test::LoggedStep& s : test::read_step_log(log)) {
    if (s.utc_us >= ref_us) got.push_back(s);
  }
  std::remove(log.c_str());
  ASSERT_EQ(got.size(), want.size()) << what;
  for (std::size_t i = 0; i < want.size(); ++i) {
    ASSERT_TRUE(got[i].utc_us == want[i].utc_us && got[i].axis == want[i].axis &&
                got[i].dir == want[i].dir)
        << what << ": step " << i << " is " << got[i].utc_us << " " << got[i].axis << " "
        << got[i].dir << ", the words say " << want[i].utc_us << " " << want[i].axis << " "
        << want[i].dir;
  }
}

// ---- (a) the host doubles against the firmware app on the simulated clock ---------------------
struct Session {
  std::vector<std::uint8_t> eeprom;
  std::size_t board_bytes = 0;
  std::uint32_t early_words = 0;
  bool ended = false;
  std::int64_t sim_us = 0;  // simulated duration of the session
};

Session run_session(HostDouble& host, const std::string& what, std::uint32_t eeprom_bytes) {
  Session s;
  VirtualBoardOptions o;
  o.speed = 0;
  o.eeprom_bytes = eeprom_bytes;
  o.rtc_valid = false;  // a fresh board: stage 2 sets the clock
  VirtualBoard b(o);
  Tracker t(b, fw::TrackerConfig{});
  t.boot();
  std::deque<std::pair<std::int64_t, std::uint8_t>> wire;
  std::int64_t last_progress = 0;
  std::size_t last_pc_marker = 0;
  while (!host.done()) {
    const std::int64_t now = b.micros();
    while (!wire.empty() && wire.front().first <= now) {
      b.feed_input(&wire.front().second, 1);
      wire.pop_front();
    }
    t.poll();
    for (std::uint8_t x : b.take_output()) host.receive(x);
    host.run(b.micros(), wire);
    const std::size_t marker = wire.size() + host.received();
    if (marker != last_pc_marker) {
      last_pc_marker = marker;
      last_progress = b.micros();
    }
    if (b.micros() - last_progress > 20'000'000) {
      ADD_FAILURE() << what << ": the session is stuck at \"" << host.where()
                    << "\" (20 s without a byte either way)";
      return s;
    }
    std::int64_t until = t.next_deadline_us();
    if (!wire.empty()) until = std::min(until, wire.front().first);
    if (host.wake_us() >= 0) until = std::min(until, host.wake_us());
    // At most 200 us at a time (the app polls the EEPROM and the port that often at least):
    // VirtualBoard::idle moves 1 us a call while input waits unread, as the host's word does
    // during a block write.
    b.advance_to(std::max(b.micros() + 1, std::min(until, b.micros() + 200)));
  }
  // The board must send nothing after the final byte (a byte more would be read as the answer
  // to whatever the host does next).
  for (int i = 0; i < 2000; ++i) {
    t.poll();
    b.idle(t.next_deadline_us());
  }
  for (std::uint8_t x : b.take_output()) host.receive(x);
  s.sim_us = b.micros();
  s.board_bytes = host.received();
  s.early_words = t.legacy().early_words();
  s.ended = !t.legacy().active();
  s.eeprom = b.eeprom();
  return s;
}

void check_session(HostDouble& host, const Session& s, std::size_t pauses, const Plan& p,
                   const std::string& what) {
  EXPECT_TRUE(host.done()) << what;
  EXPECT_EQ(host.final_byte(), 0x01) << what << ": the final byte";
  EXPECT_TRUE(host.unexpected().empty())
      << what << ": " << (host.unexpected().empty() ? "" : host.unexpected().front());
  // 5 stage acknowledgements, one per pause, the final byte; nothing else.
  EXPECT_EQ(s.board_bytes, 5 + pauses + 1) << what;
  EXPECT_EQ(host.unread(), 0u) << what;
  EXPECT_TRUE(s.ended) << what;
  // The wire was paced: 11 + 4 n host bytes at 115200 baud, and the holds at the pauses.
  EXPECT_GE(s.sim_us, kByteUs * static_cast<std::int64_t>(21 + 4 * p.words.size()) +
                          static_cast<std::int64_t>(pauses) * fw::kLegacyHoldUs)
      << what;
  VirtualBoardOptions o;
  o.speed = 0;
  o.eeprom_bytes = static_cast<std::uint32_t>(s.eeprom.size());
  o.eeprom_initial = s.eeprom;
  VirtualBoard b(o);
  Plan got;
  ASSERT_TRUE(stored_plan(b, &got)) << what;
  expect_same_plan(got, p, what);
}

class Boundary : public ::testing::TestWithParam<std::size_t> {};

TEST_P(Boundary, TheReferenceHostStoresAndPlays) {
  const std::size_t n = GetParam();
  const Plan p = make_plan(n, static_cast<std::uint32_t>(kHostEpochUs / 1'000'000 + 120));
  std::size_t pauses = 0;
  HostDouble host(reference_host(p, &pauses));
  EXPECT_EQ(pauses, n / 1000) << n;  // after 999, 1999, ... words: one per 999 + 1000 k < n
  const std::string what = "reference host, " + std::to_string(n) + " words";
  const Session s = run_session(host, what, eeprom_for(n));
  check_session(host, s, pauses, p, what);
  if (::testing::Test::HasFatalFailure()) return;
  EXPECT_EQ(s.early_words, 0u) << what << ": the reference host never sends before the 01";
  expect_played(s.eeprom, p, what);
}

TEST_P(Boundary, AHostOfFullBlocksStoresEveryWordOnce) {
  const std::size_t n = GetParam();
  const Plan p = make_plan(n, static_cast<std::uint32_t>(kHostEpochUs / 1'000'000 + 120));
  std::size_t pauses = 0;
  HostDouble host(block_host(p, &pauses));
  const std::string what = "full-block host, " + std::to_string(n) + " words";
  const Session s = run_session(host, what, eeprom_for(n));
  check_session(host, s, pauses, p, what);
  if (::testing::Test::HasFatalFailure()) return;
  // It sent its 1000th, 2000th, ... word without waiting; the board saw that at every boundary.
  EXPECT_EQ(s.early_words, n / 1000) << what;
  expect_played(s.eeprom, p, what);
}

INSTANTIATE_TEST_SUITE_P(Words, Boundary, ::testing::ValuesIn(kSizes),
                         [](const ::testing::TestParamInfo<std::size_t>& i) {
                           return std::to_string(i.param);
                         });

// The reference host's pauses, counted here independently: 999, then every 1000 further words.
TEST(BoundaryHost, TheReferenceHostPausesAfter999ThenEvery1000) {
  for (std::size_t n : kSizes) {
    const Plan p = make_plan(n, 2'000'000'000u);
    std::size_t pauses = 0;
    const std::vector<Op> ops = reference_host(p, &pauses);
    std::vector<std::size_t> sent_before_pause;
    std::size_t words = 0;
    for (const Op& op : ops) {
      if (op.kind == Op::kSend && op.what.rfind("point ", 0) == 0) ++words;
      if (op.kind == Op::kWaitAck && op.what.rfind("before point", 0) == 0)
        sent_before_pause.push_back(words);
    }
    std::vector<std::size_t> want;
    for (std::size_t k = 999; k < n; k += 1000) want.push_back(k);
    EXPECT_EQ(sent_before_pause, want) << n;
  }
}

// A host that does not wait but pauses longer than the board's hold before the last word of a
// block is taken for the reference host at that boundary (docs/protocol.md 3): every word is
// still stored exactly once and the session ends with 01 (plans of 1001 and 2474 words: its
// blocks end before the plan's last word).
TEST(BoundaryHost, ASlowHostOfFullBlocksStillStoresEveryWordOnce) {
  for (std::size_t n : {std::size_t{1001}, std::size_t{2474}}) {
    const Plan p = make_plan(n, static_cast<std::uint32_t>(kHostEpochUs / 1'000'000 + 120));
    std::size_t pauses = 0;
    HostDouble host(block_host(p, &pauses, 400'000));
    const std::string what = "slow full-block host, " + std::to_string(n) + " words";
    const Session s = run_session(host, what, eeprom_for(n));
    EXPECT_TRUE(host.done()) << what;
    EXPECT_EQ(host.final_byte(), 0x01) << what;
    VirtualBoardOptions o;
    o.speed = 0;
    o.eeprom_initial = s.eeprom;
    VirtualBoard b(o);
    Plan got;
    ASSERT_TRUE(stored_plan(b, &got)) << what;
    expect_same_plan(got, p, what);
  }
}

// A plan the board cannot store (32768 words on 4 x AT24C256: more than a slot) is received to
// its end and answered 02 at stage 7: the reference host, which waits for 01 at every stage and
// reads one byte at the end, learns of the failure instead of waiting for ever.
TEST(BoundaryHost, APlanTheBoardCannotStoreEndsWith02) {
  const Plan p = make_plan(32768, static_cast<std::uint32_t>(kHostEpochUs / 1'000'000 + 120));
  std::size_t pauses = 0;
  HostDouble host(reference_host(p, &pauses));
  const Session s = run_session(host, "32768 words, 4 chips", 4 * 32768);
  EXPECT_TRUE(host.done());
  EXPECT_EQ(host.final_byte(), 0x02);
  EXPECT_TRUE(host.unexpected().empty()) << host.unexpected().front();
  EXPECT_EQ(s.board_bytes, 5 + pauses + 1);
  EXPECT_TRUE(s.ended);
  VirtualBoardOptions o;
  o.speed = 0;
  o.eeprom_initial = s.eeprom;
  VirtualBoard b(o);
  Plan got;
  EXPECT_FALSE(stored_plan(b, &got));
}

// A host that goes silent mid-session gets a 02 after the board's 5 s idle time (not a
// session dropped without a word: the host must learn the upload failed).
TEST(BoundaryHost, AHostThatGoesSilentGets02) {
  const Plan p = make_plan(2474, static_cast<std::uint32_t>(kHostEpochUs / 1'000'000 + 120));
  std::size_t pauses = 0;
  std::vector<Op> ops = reference_host(p, &pauses);
  // Cut the script after 1500 words, then only read one byte.
  std::vector<Op> cut;
  std::size_t words = 0;
  for (const Op& op : ops) {
    if (op.kind == Op::kSend && op.what.rfind("point ", 0) == 0 && ++words > 1500) break;
    cut.push_back(op);
  }
  cut.push_back(Op{Op::kReadFinal, {}, "the board's answer"});
  HostDouble host(cut);
  const Session s = run_session(host, "silent host", 4 * 32768);
  EXPECT_TRUE(host.done());
  EXPECT_EQ(host.final_byte(), 0x02);
  EXPECT_TRUE(s.ended);
}

// Stages 4-5 that do not parse (here: 40000 words, more than the format has) are no plan: 02
// right after stage 5 and the session is over (the port takes native frames again at once).
TEST(BoundaryHost, AHeaderThatDoesNotParseGets02AtStage5) {
  Plan p = make_plan(10, static_cast<std::uint32_t>(kHostEpochUs / 1'000'000 + 120));
  p.count = 40000;
  std::vector<Op> ops = stages_1_to_5(p);
  ops.back() = Op{Op::kReadFinal, {}, "the answer to stage 5"};
  HostDouble host(ops);
  const Session s = run_session(host, "bad header", 4 * 32768);
  EXPECT_TRUE(host.done());
  EXPECT_EQ(host.final_byte(), 0x02);
  EXPECT_EQ(s.board_bytes, 5u);
  EXPECT_TRUE(s.ended);
}

// ---- (b) `lazo upload --protocol labosat-v1` into the firmware app on a pty -------------------
// The board runs in this process (real time, as lazo-board does), so the test can read what its
// labosat-v1 session saw: lazo's host must send no word before the board's 01 (the board counts
// words that came early), i.e. it pauses where the reference host pauses.
class UploadBoundary : public ::testing::TestWithParam<std::size_t> {};

TEST_P(UploadBoundary, LazoUploadStoresAndPlays) {
  const std::size_t n = GetParam();
  const std::int64_t now_s = static_cast<std::int64_t>(std::time(nullptr));
  const Plan p = make_plan(n, static_cast<std::uint32_t>(now_s + 3600));
  host::LabosatFile f;
  f.header.reference_time_s = p.ref_s;
  f.header.word_count = p.count;
  f.header.start_el_steps = static_cast<std::int32_t>(p.start_el);
  f.header.culmination_ms = p.culm;
  f.header.az_direction = static_cast<std::int8_t>(p.dir);
  f.header.start_az_steps = p.start_az;
  f.dt_ms = 5;
  f.norad_id = 25544;
  f.words = p.words;
  const std::vector<std::uint8_t> bytes = host::encode_labosat_file(f);
  const std::string path = test::write_temp("boundary_" + std::to_string(n) + ".labosat",
                                            std::string(bytes.begin(), bytes.end()));

  VirtualBoardOptions o;
  o.speed = 1;
  o.rtc_valid = false;
  o.eeprom_write_us = 1000;  // a faster EEPROM than the AT24C256 (5 ms): the test's time
  o.eeprom_bytes = eeprom_for(n);
  VirtualBoard b(o);
  const std::string pty = b.open_pty();
  Tracker t(b, fw::TrackerConfig{});
  t.boot();
  std::atomic<bool> stop{false};
  std::thread loop([&] {
    while (!stop.load()) {
      t.poll();
      b.idle(std::min(t.next_deadline_us(), b.micros() + 20'000));
    }
  });
  const test::CliResult up = test::run_lazo("upload " + path + " --protocol labosat-v1 --port " +
                                            pty);
  // Let the board finish (it has answered already; nothing must follow).
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  stop = true;
  loop.join();
  std::remove(path.c_str());
  const std::string what = "lazo upload, " + std::to_string(n) + " words";
  ASSERT_EQ(up.rc, 0) << what << ": " << up.err;
  EXPECT_NE(up.out.find("stored      labosat-v1, " + std::to_string(n) + " words"),
            std::string::npos)
      << up.out;
  EXPECT_EQ(t.legacy().early_words(), 0u)
      << what << ": lazo's host sent a word before the board's 01";
  EXPECT_FALSE(t.legacy().active()) << what;
  EXPECT_EQ(t.state(), fw::TrackerState::kArmed) << what;
  Plan got;
  ASSERT_TRUE(stored_plan(b, &got)) << what;
  expect_same_plan(got, p, what);
  if (::testing::Test::HasFatalFailure()) return;
  expect_played(b.eeprom(), p, what);
}

INSTANTIATE_TEST_SUITE_P(Words, UploadBoundary, ::testing::ValuesIn(kSizes),
                         [](const ::testing::TestParamInfo<std::size_t>& i) {
                           return std::to_string(i.param);
                         });

}  // namespace
}  // namespace lazo
