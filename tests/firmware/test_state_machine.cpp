// The tracker's state machine against its table (docs/board.md "State machine").
//
// The table in docs/board.md is parsed here (so that the document cannot drift from the
// firmware): for every state (column) and every request or event (row), a fresh tracker on the
// virtual board (in process, simulated clock) is brought into that state, the request is sent
// (native frame, Easycomm line or a whole labosat-v1 session) or the event is made to happen,
// and the next state and the answer are compared with the cell. A busy answer must also name
// the state the board is in. Then the regressions: ABORT then PARK does not resume
// the aborted pass; an aborted plan stays aborted across a power cycle; START while parking
// says "parking".
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "board_runner.hpp"
#include "lazo/base/crc32.hpp"
#include "lazo/fw/tracker.hpp"
#include "lazo/host/io/board_link.hpp"
#include "lazo/link/link.hpp"
#include "lazo/wire/element_record.hpp"
#include "link_rig.hpp"
#include "tools/cli_runner.hpp"
#include "virtual_board.hpp"

namespace lazo {
namespace {

using test::kBoot;
using test::make_plan;
using vboard::VirtualBoard;
using vboard::VirtualBoardOptions;
using MemE =
    fw::TrackerMemory<16384, 2048, 8, true>;  // elements mode: RECORD and PLAN_ELEMENTS too
using SmTracker = fw::Tracker<VirtualBoard, MemE>;
using fw::TrackerState;

constexpr std::int64_t kS = 1'000'000;
// Plan A: its first keyframe 60 s after boot, 120 s long; the alarm (lead 30 s) 30 s after boot.
const Instant kStartA = kBoot + 60 * kS;
constexpr std::uint32_t kLeadS = 30;
constexpr std::size_t kKeyframesA = 120;

std::string state_name(TrackerState s) { return fw::to_string(s); }

std::string status_token(LinkStatus s) {
  switch (s) {
    case LinkStatus::kOk: return "ok";
    case LinkStatus::kBadRequest: return "bad-request";
    case LinkStatus::kUnknownType: return "unknown-type";
    case LinkStatus::kBusy: return "busy";
    case LinkStatus::kTooLarge: return "too-large";
    case LinkStatus::kBadOffset: return "bad-offset";
    case LinkStatus::kNoTransfer: return "no-transfer";
    case LinkStatus::kCrcMismatch: return "crc-mismatch";
    case LinkStatus::kBadPlan: return "bad-plan";
    case LinkStatus::kStorageFailed: return "storage-failed";
    case LinkStatus::kNoPlan: return "no-plan";
    case LinkStatus::kClockNotSet: return "clock-not-set";
    case LinkStatus::kPlanInPast: return "plan-in-past";
    case LinkStatus::kIncomplete: return "incomplete";
    case LinkStatus::kBadRecord: return "bad-record";
    case LinkStatus::kNoRecords: return "no-records";
    case LinkStatus::kNoPass: return "no-pass";
    case LinkStatus::kPlanFailed: return "plan-failed";
    case LinkStatus::kOutsideLimits: return "outside-limits";
  }
  return "?";
}

struct SmOptions {
  std::int32_t el_above_switch_steps = 1000;  // homing takes 11.25 s (0.05625 deg at 5 deg/s)
  std::vector<std::uint8_t> eeprom;           // reboot: the image; empty: erased
  Instant rtc{};                              // reboot: the clock; 0: kBoot
};

// One tracker on one virtual board, driven in process.
struct Sm {
  using Options = SmOptions;
  Sm() : Sm(SmOptions{}) {}
  explicit Sm(const SmOptions& o) {
    VirtualBoardOptions v;
    v.speed = 0;
    v.rtc_start = o.rtc.utc_us != 0 ? o.rtc : kBoot;
    v.el_above_switch_steps = o.el_above_switch_steps;
    v.eeprom_initial = o.eeprom;
    board = std::make_unique<VirtualBoard>(v);
    fw::TrackerConfig cfg;
    cfg.lead_s = kLeadS;
    tracker = std::make_unique<SmTracker>(*board, cfg);
    tracker->boot();
  }
  // A power cycle: the same EEPROM, the RTC (battery backed) at its time, the axes where they are.
  void reboot() {
    Options o;
    o.eeprom = board->eeprom();
    o.rtc = board->rtc_now();
    o.el_above_switch_steps = board->motor_position(1);
    tracker.reset();
    board.reset();
    *this = Sm(o);  // NOLINT: a fresh board and tracker
  }
  Sm(Sm&&) = default;
  Sm& operator=(Sm&&) = default;

  TrackerState state() const { return tracker->state(); }

  void step(std::int64_t until) {
    tracker->poll();
    const std::int64_t now = board->micros();
    std::int64_t next = std::min(tracker->next_deadline_us(), until);
    if (next <= now) next = now + 1;
    board->advance_to(next);
  }
  // Polls (the clock jumping to each deadline) until pred() or max_us of simulated time.
  bool run_until(const std::function<bool()>& pred, std::int64_t max_us) {
    const std::int64_t end = board->micros() + max_us;
    while (!pred()) {
      if (board->micros() >= end) return false;
      step(end);
    }
    return true;
  }
  void run_for(std::int64_t us) {
    const std::int64_t end = board->micros() + us;
    while (board->micros() < end) step(end);
  }

  std::optional<LinkStatus> request(LinkType type, const std::vector<std::uint8_t>& payload,
                                    std::vector<std::uint8_t>* body = nullptr) {
    native_session = true;
    EXPECT_TRUE(client.send(type, payload.data(), payload.size(), board->micros()));
    for (int it = 0; it < 400000; ++it) {
      if (client.tx_size() > 0) {
        board->feed_input(client.tx_data(), client.tx_size());
        client.consume_tx();
      }
      tracker->poll();
      for (std::uint8_t b : board->take_output()) {
        if (client.on_byte(b, board->micros()) == LinkClient::Event::kResponse) {
          const LinkFrame& f = client.response();
          if (body != nullptr) body->assign(f.payload + 1, f.payload + f.size);
          return static_cast<LinkStatus>(f.payload[0]);
        }
      }
      if (client.poll(board->micros()) == LinkClient::Event::kFailed) return std::nullopt;
      board->advance_to(board->micros() + 200);
    }
    return std::nullopt;
  }
  LinkStatus must(LinkType type, const std::vector<std::uint8_t>& payload = {},
                  std::vector<std::uint8_t>* body = nullptr) {
    const auto st = request(type, payload, body);
    EXPECT_TRUE(st.has_value()) << to_string(type);
    return st.value_or(LinkStatus::kBadRequest);
  }
  // The bytes the board writes in answer to `in` (Easycomm line, labosat-v1 bytes), within max_us.
  std::vector<std::uint8_t> exchange(const std::vector<std::uint8_t>& in, std::size_t want,
                                     std::int64_t max_us = 200'000) {
    board->feed_input(in.data(), in.size());
    std::vector<std::uint8_t> out;
    const std::int64_t end = board->micros() + max_us;
    while (board->micros() < end && out.size() < want) {
      tracker->poll();
      const auto o = board->take_output();
      out.insert(out.end(), o.begin(), o.end());
      if (out.size() >= want) break;
      board->advance_to(board->micros() + 100);
    }
    return out;
  }
  // An Easycomm line: after native frames the port is a native session until 2 s of silence
  // (docs/protocol-easycomm.md), so the line waits for that first.
  std::string say(const std::string& line) {
    if (native_session) {
      run_for(2'100'000);
      tracker->poll();  // the idle check runs after the serial input in poll(): one turn first
    }
    native_session = false;
    // a query or VE: until its reply; a command (no reply): a few main-loop turns (0.5 ms)
    const bool reply = line.rfind("AZ EL", 0) == 0 || line.rfind("VE", 0) == 0;
    const auto out = exchange(std::vector<std::uint8_t>(line.begin(), line.end()), 1,
                              reply ? 100'000 : 500);
    std::string s(out.begin(), out.end());
    // after a line the port is idle again; let a partial reply finish
    return s;
  }

  std::vector<std::uint8_t> begin_payload(const std::vector<std::uint8_t>& plan) {
    std::vector<std::uint8_t> b(9);
    link_put_u32(b.data(), static_cast<std::uint32_t>(plan.size()));
    link_put_u32(b.data() + 4, crc32(plan.data(), plan.size()));
    b[8] = static_cast<std::uint8_t>(PlanKind::kNative);
    return b;
  }
  std::vector<std::uint8_t> data_payload(const std::vector<std::uint8_t>& plan, std::uint32_t off) {
    const std::size_t n = std::min<std::size_t>(kLinkPlanChunk, plan.size() - off);
    std::vector<std::uint8_t> p(4 + n);
    link_put_u32(p.data(), off);
    std::copy(plan.begin() + off, plan.begin() + static_cast<std::ptrdiff_t>(off + n),
              p.begin() + 4);
    return p;
  }
  // PLAN_BEGIN and every PLAN_DATA (no commit): true when the board holds every byte.
  bool transfer(const std::vector<std::uint8_t>& plan) {
    std::vector<std::uint8_t> body;
    if (must(LinkType::kPlanBegin, begin_payload(plan), &body) != LinkStatus::kOk) return false;
    std::uint32_t off = link_get_u32(body.data());
    while (off < plan.size()) {
      if (must(LinkType::kPlanData, data_payload(plan, off), &body) != LinkStatus::kOk)
        return false;
      off = link_get_u32(body.data());
    }
    return true;
  }
  bool upload(const std::vector<std::uint8_t>& plan) {
    return transfer(plan) && must(LinkType::kPlanCommit) == LinkStatus::kOk;
  }

  std::unique_ptr<VirtualBoard> board;
  std::unique_ptr<SmTracker> tracker;
  LinkClient client{};
  bool native_session = false;
};

std::vector<std::uint8_t> plan_a() { return make_plan(kStartA, kKeyframesA, 0); }
// Plan B: another plan (its pass 300 s after boot), the one a request stores or transfers.
std::vector<std::uint8_t> plan_b() { return make_plan(kBoot + 300 * kS, 30, 7); }

void put_be32(std::uint32_t v, std::vector<std::uint8_t>* out) {
  for (int k = 3; k >= 0; --k) out->push_back(static_cast<std::uint8_t>(v >> (8 * k)));
}

// A whole labosat-v1 session of one word (docs/protocol.md section 3): the answer is the
// last byte the board sent ("-" when it sent nothing: the 01 did not open a session).
std::string labosat_session(Sm& m) {
  const auto first = m.exchange({0x01}, 1);
  if (first.empty()) {
    m.run_for(50'000);
    return "-";
  }
  if (first.back() != 0x01) return "bad-start";
  const std::uint32_t now_s = static_cast<std::uint32_t>(m.board->rtc_now().utc_us / kS);
  std::vector<std::vector<std::uint8_t>> stages(4);
  put_be32(now_s, &stages[0]);        // 2: the clock
  put_be32(now_s + 400, &stages[1]);  // 3: the reference time
  put_be32(1, &stages[2]);            // 4: words, start el, culmination
  put_be32(0, &stages[2]);
  put_be32(kLabosatNoCulmination, &stages[2]);
  for (char c : std::string("1\0\0\0"
                            "0\0\0\0\0\0\0",
                            11))
    stages[3].push_back(static_cast<std::uint8_t>(c));  // 5
  std::uint8_t last = 0;
  for (const auto& s : stages) {
    const auto r = m.exchange(s, 1);
    if (r.empty()) return "silent";
    last = r.back();
    if (last != 0x01) return last == 0x02 ? "02" : "bad";
  }
  std::vector<std::uint8_t> word;
  put_be32(1000u << 8, &word);  // one word at 1 s, no steps
  const auto r = m.exchange(word, 1, 2'000'000);
  if (r.empty()) return "silent";
  return r.back() == 0x01 ? "01" : r.back() == 0x02 ? "02" : "bad";
}

// ---- bringing a fresh tracker into each state ------------------------------------------------

struct Prep {
  bool stage_b = false;  // plan B transferred completely (not committed) first
  std::int32_t el_steps = 1000;
};

// Armed with plan A (and, with stage_b, plan B's bytes all held for a commit).
Sm armed(const Prep& s) {
  Sm::Options o;
  o.el_above_switch_steps = s.el_steps;
  Sm m(o);
  EXPECT_TRUE(m.upload(plan_a()));
  if (s.stage_b) {
    EXPECT_TRUE(m.transfer(plan_b()));
  }
  EXPECT_EQ(m.state(), TrackerState::kArmed);
  return m;
}

Sm reach(TrackerState want, const Prep& s = {}) {
  switch (want) {
    case TrackerState::kNoPlan: {
      Sm m;
      if (s.stage_b) {
        EXPECT_TRUE(m.transfer(plan_b()));
      }
      return m;
    }
    case TrackerState::kArmed: return armed(s);
    case TrackerState::kHoming: {
      Sm m = armed(s);
      EXPECT_TRUE(m.run_until([&] { return m.state() == TrackerState::kHoming; }, 40 * kS));
      m.run_for(1 * kS);  // well inside the 11 s of homing
      return m;
    }
    case TrackerState::kTracking: {
      Sm m = armed(s);
      EXPECT_TRUE(m.run_until([&] { return m.state() == TrackerState::kTracking; }, 60 * kS));
      EXPECT_TRUE(m.run_until([&] { return m.board->rtc_now() >= kStartA + 10 * kS; },
                              60 * kS));  // in the pass
      return m;
    }
    case TrackerState::kDone: {
      Sm m = armed(s);
      EXPECT_TRUE(m.run_until([&] { return m.state() == TrackerState::kDone; }, 200 * kS));
      return m;
    }
    case TrackerState::kParking: {
      // Armed, moved away by an Easycomm set point (back to armed), then PARK.
      Sm m = armed(s);
      m.say("AZ30 EL20\n");
      EXPECT_EQ(m.state(), TrackerState::kSlewing);
      EXPECT_TRUE(m.run_until([&] { return m.state() == TrackerState::kArmed; }, 20 * kS));
      EXPECT_EQ(m.must(LinkType::kPark), LinkStatus::kOk);
      m.run_for(100'000);
      return m;
    }
    case TrackerState::kError: {
      Prep far = s;
      far.el_steps = 1'000'000;  // the switch never closes: home timeout after 60 s
      Sm m = armed(far);
      EXPECT_TRUE(m.run_until([&] { return m.state() == TrackerState::kError; }, 120 * kS));
      EXPECT_EQ(m.tracker->last_error(), fw::TrackerError::kHomeTimeout);
      return m;
    }
    case TrackerState::kAborted: {
      Sm m = armed(s);
      EXPECT_EQ(m.must(LinkType::kAbort), LinkStatus::kOk);
      return m;
    }
    case TrackerState::kSlewing: {
      Sm m = armed(s);
      m.say("AZ30 EL20\n");
      m.run_for(100'000);
      return m;
    }
  }
  return Sm{};
}

// ---- the events --------------------------------------------------------------------------------

struct Outcome {
  TrackerState next;
  std::string answer;
};

Outcome native(Sm& m, LinkType type, const std::vector<std::uint8_t>& payload) {
  const TrackerState before = m.state();
  std::vector<std::uint8_t> body;
  const LinkStatus st = m.must(type, payload, &body);
  if (st == LinkStatus::kBusy) {
    // A busy answer names the state the board is in.
    const int named = link_busy_state(type, body.data(), body.size());
    EXPECT_EQ(named, static_cast<int>(before)) << to_string(type) << " in " << state_name(before);
  }
  return {m.state(), status_token(st)};
}

std::string easycomm_answer(const std::string& reply) {
  if (reply.empty()) return "-";
  if (reply.rfind("VE", 0) == 0) return "version";
  if (reply.rfind("AZ", 0) == 0) return "position";
  return "?" + reply;
}

using EventFn = std::function<std::optional<Outcome>(TrackerState from)>;

std::vector<std::uint8_t> station_record() {
  StationRecord r;
  r.station = Geodetic{-34.587353, -58.520116, 25};
  std::vector<std::uint8_t> out(256);
  const auto n = encode_station_record(r, out.data(), out.size());
  EXPECT_TRUE(n.has_value());
  out.resize(n ? *n : 0);
  return out;
}

// Every row of the table: how to make it happen in a tracker brought into state `from`.
// nullopt: the event cannot happen in that state (the cell must say n/a).
std::map<std::string, EventFn> events() {
  std::map<std::string, EventFn> e;
  auto simple = [](LinkType t, std::function<std::vector<std::uint8_t>(Sm&)> payload = nullptr) {
    return [t, payload](TrackerState from) -> std::optional<Outcome> {
      Sm m = reach(from);
      return native(m, t, payload ? payload(m) : std::vector<std::uint8_t>{});
    };
  };
  e["HELLO"] = simple(LinkType::kHello, [](Sm&) {
    std::vector<std::uint8_t> p(6);
    link_put_u16(p.data(), kLinkProtocolVersion);
    return p;
  });
  e["TIME_GET"] = simple(LinkType::kTimeGet);
  e["STATUS"] = simple(LinkType::kStatus);
  e["TIME_SET"] = simple(LinkType::kTimeSet, [](Sm& m) {
    std::vector<std::uint8_t> p(8);
    link_put_i64(p.data(), m.board->rtc_now().utc_us);
    return p;
  });
  e["CONFIG"] = simple(LinkType::kConfig, [](Sm&) {
    std::vector<std::uint8_t> p(4);
    link_put_u32(p.data(), kLeadS);
    return p;
  });
  e["PLAN_BEGIN"] = simple(LinkType::kPlanBegin, [](Sm& m) { return m.begin_payload(plan_b()); });
  e["PLAN_DATA"] = [](TrackerState from) -> std::optional<Outcome> {
    // a transfer of plan B begun before (PLAN_BEGIN answered 0): its first chunk
    Prep s;
    if (from == TrackerState::kHoming || from == TrackerState::kTracking ||
        from == TrackerState::kParking || from == TrackerState::kSlewing) {
      // PLAN_BEGIN is refused while moving: the transfer was begun before the move
      Sm pre = [&] {
        Sm a = armed(s);
        std::vector<std::uint8_t> body;
        EXPECT_EQ(a.must(LinkType::kPlanBegin, a.begin_payload(plan_b()), &body), LinkStatus::kOk);
        return a;
      }();
      // bring `pre` into the state the same way reach() does from armed
      if (from == TrackerState::kHoming || from == TrackerState::kTracking) {
        EXPECT_TRUE(pre.run_until([&] { return pre.state() == from; }, 60 * kS));
        if (from == TrackerState::kTracking)
          pre.run_until([&] { return pre.board->rtc_now() >= kStartA + 10 * kS; }, 60 * kS);
        else pre.run_for(1 * kS);
      } else if (from == TrackerState::kSlewing) {
        pre.say("AZ30 EL20\n");
      } else {
        pre.say("AZ30 EL20\n");
        EXPECT_TRUE(pre.run_until([&] { return pre.state() == TrackerState::kArmed; }, 20 * kS));
        EXPECT_EQ(pre.must(LinkType::kPark), LinkStatus::kOk);
      }
      EXPECT_EQ(pre.state(), from);
      return native(pre, LinkType::kPlanData, pre.data_payload(plan_b(), 0));
    }
    Sm m = reach(from, s);
    std::vector<std::uint8_t> body;
    EXPECT_EQ(m.must(LinkType::kPlanBegin, m.begin_payload(plan_b()), &body), LinkStatus::kOk);
    return native(m, LinkType::kPlanData, m.data_payload(plan_b(), 0));
  };
  e["PLAN_COMMIT"] = [](TrackerState from) -> std::optional<Outcome> {
    Prep s;
    s.stage_b = true;  // every byte of plan B held
    Sm m = reach(from, s);
    return native(m, LinkType::kPlanCommit, {});
  };
  e["START"] = simple(LinkType::kStart);
  e["ABORT"] = simple(LinkType::kAbort);
  e["PARK"] = simple(LinkType::kPark);
  e["POINT"] = simple(LinkType::kPoint, [](Sm&) {
    std::vector<std::uint8_t> p(kLinkPointBytes);
    link_encode_point(LinkPoint{{40'000'000, 25'000'000}}, p.data());  // reachable, as AZx ELy
    return p;
  });
  e["RECORD"] = simple(LinkType::kRecord, [](Sm&) { return station_record(); });
  e["PLAN_ELEMENTS"] = simple(LinkType::kPlanElements);
  auto line = [](const std::string& text) {
    return [text](TrackerState from) -> std::optional<Outcome> {
      Sm m = reach(from);
      const std::string reply = m.say(text);
      return Outcome{m.state(), easycomm_answer(reply)};
    };
  };
  e["Easycomm AZ EL"] = line("AZ EL\n");
  e["Easycomm AZx ELy"] = line("AZ40.0 EL25.0\n");
  e["Easycomm SA SE"] = line("SA SE\n");
  e["Easycomm PARK"] = line("PARK\n");
  e["Easycomm VE"] = line("VE\n");
  e["Easycomm MU"] = line("MU\n");
  e["Easycomm RESET"] = line("RESET\n");
  e["labosat-v1 session"] = [](TrackerState from) -> std::optional<Outcome> {
    Sm m = reach(from);
    const std::string a = labosat_session(m);
    return Outcome{m.state(), a};
  };
  // Board events.
  e["alarm"] = [](TrackerState from) -> std::optional<Outcome> {
    if (from != TrackerState::kArmed) return std::nullopt;
    Sm m = reach(from);
    EXPECT_TRUE(
        m.run_until([&] { return m.board->rtc_now() >= m.tracker->alarm_time(); }, 40 * kS));
    m.run_for(10'000);
    return Outcome{m.state(), "-"};
  };
  e["limit switch"] = [](TrackerState from) -> std::optional<Outcome> {
    if (from != TrackerState::kHoming) return std::nullopt;
    Sm m = reach(from);
    EXPECT_TRUE(m.run_until([&] { return m.board->home_switch(); }, 20 * kS));
    m.run_for(10'000);
    return Outcome{m.state(), "-"};
  };
  e["homing timeout"] = [](TrackerState from) -> std::optional<Outcome> {
    if (from != TrackerState::kHoming) return std::nullopt;
    Prep far;
    far.el_steps = 1'000'000;
    Sm m = reach(from, far);
    const std::int64_t t0 = m.board->micros();
    EXPECT_TRUE(m.run_until([&] { return m.state() != TrackerState::kHoming; }, 70 * kS));
    EXPECT_GE(m.board->micros() - t0, 55 * kS);
    return Outcome{m.state(), "-"};
  };
  e["pass end"] = [](TrackerState from) -> std::optional<Outcome> {
    if (from != TrackerState::kTracking) return std::nullopt;
    Sm m = reach(from);
    EXPECT_TRUE(m.run_until([&] { return m.state() != TrackerState::kTracking; }, 200 * kS));
    EXPECT_GE(m.board->rtc_now(), kStartA + static_cast<std::int64_t>(kKeyframesA - 1) * kS);
    return Outcome{m.state(), "-"};
  };
  e["move end"] = [](TrackerState from) -> std::optional<Outcome> {
    if (from != TrackerState::kParking && from != TrackerState::kSlewing) return std::nullopt;
    Sm m = reach(from);  // the move began in armed
    EXPECT_TRUE(m.run_until([&] { return m.state() != from; }, 30 * kS));
    return Outcome{m.state(), "-"};
  };
  e["boot"] = [](TrackerState from) -> std::optional<Outcome> {
    Sm m = reach(from);
    m.reboot();
    return Outcome{m.state(), "-"};
  };
  return e;
}

// ---- the table in docs/board.md
// ------------------------------------------------------------------

struct Table {
  std::vector<std::string> states;  // the columns
  std::vector<std::string> rows;    // the events, in order
  std::map<std::pair<std::string, std::string>, std::string>
      cell;  // (event, state) -> "next answer" | "n/a"
};

std::string trim(std::string s) {
  const auto a = s.find_first_not_of(" \t`");
  const auto b = s.find_last_not_of(" \t`");
  return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
}
std::vector<std::string> split_row(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  for (std::size_t i = 1; i < line.size(); ++i) {  // line[0] is the leading '|'
    if (line[i] == '|' && line[i - 1] != '\\') {
      out.push_back(trim(cur));
      cur.clear();
    } else {
      cur += line[i];
    }
  }
  return out;
}

// The table after the line "<!-- state-table -->" in docs/board.md.
Table read_doc_table() {
  std::ifstream in(std::string(LAZO_SOURCE_DIR) + "/docs/board.md");
  EXPECT_TRUE(in.good()) << "docs/board.md";
  Table t;
  std::string line;
  bool in_table = false;
  while (std::getline(in, line)) {
    if (line.find("<!-- state-table -->") != std::string::npos) {
      in_table = true;
      continue;
    }
    if (!in_table) continue;
    if (line.empty() || line[0] != '|') {
      if (!t.states.empty()) break;
      continue;
    }
    const auto cells = split_row(line);
    if (t.states.empty()) {
      t.states.assign(cells.begin() + 1, cells.end());
      continue;
    }
    if (cells.size() > 1 && cells[1].find("---") != std::string::npos) continue;
    std::string name = cells[0];
    name.erase(std::remove(name.begin(), name.end(), '*'), name.end());
    EXPECT_EQ(cells.size(), t.states.size() + 1) << "row " << name;
    t.rows.push_back(name);
    for (std::size_t i = 0; i + 1 < cells.size() && i < t.states.size(); ++i)
      t.cell[{name, t.states[i]}] = cells[i + 1];
  }
  return t;
}

TrackerState parse_state(const std::string& s, TrackerState same) {
  if (s == "=") return same;
  for (int v = 0; v <= 8; ++v) {
    const auto ts = static_cast<TrackerState>(v);
    if (s == fw::to_string(ts)) return ts;
  }
  ADD_FAILURE() << "not a state: " << s;
  return same;
}

TEST(StateMachine, TheDocTableNamesEveryStateAndEveryEventOnce) {
  const Table t = read_doc_table();
  std::vector<std::string> want_states;
  for (int v = 0; v <= 8; ++v)
    want_states.emplace_back(fw::to_string(static_cast<TrackerState>(v)));
  EXPECT_EQ(t.states, want_states);
  const auto ev = events();
  std::vector<std::string> names;
  for (const auto& [k, _] : ev) names.push_back(k);
  std::vector<std::string> rows = t.rows;
  std::sort(rows.begin(), rows.end());
  EXPECT_EQ(rows, names) << "the table's rows and the events this test can drive differ";
}

// Every (state, event) pair through the real tracker, against the cell in docs/board.md.
TEST(StateMachine, EveryStateAndEventAsTheDocTableSays) {
  const Table t = read_doc_table();
  ASSERT_EQ(t.states.size(), 9u);
  const auto ev = events();
  int checked = 0, na = 0;
  for (const std::string& row : t.rows) {
    const auto it = ev.find(row);
    if (it == ev.end()) {
      ADD_FAILURE() << "no driver for the row " << row;
      continue;
    }
    for (const std::string& col : t.states) {
      const TrackerState from = parse_state(col, TrackerState::kNoPlan);
      const std::string cell = t.cell.at({row, col});
      SCOPED_TRACE(row + " in " + col + " (doc: " + cell + ")");
      const std::optional<Outcome> got = it->second(from);
      if (cell == "n/a") {
        EXPECT_FALSE(got.has_value()) << "the event happens in this state: give its cell";
        ++na;
        continue;
      }
      if (!got) {
        ADD_FAILURE() << "the doc gives a cell for an event the test cannot make happen here";
        continue;
      }
      std::istringstream cs(cell);
      std::string next, answer, extra;
      cs >> next >> answer >> extra;
      EXPECT_TRUE(extra.empty()) << "a cell is 'next answer'";
      const std::string got_text = (got->next == from ? std::string("=") : state_name(got->next)) +
                                   " " + got->answer;
      EXPECT_EQ(parse_state(next, from), got->next) << "observed: " << got_text;
      EXPECT_EQ(answer, got->answer) << "observed: " << got_text;
      ++checked;
    }
  }
  std::printf("[ table ] %zu events x %zu states: %d pairs driven, %d n/a\n", t.rows.size(),
              t.states.size(), checked, na);
}

// ---- regressions -------------------------------------------------------------------------------

// ABORT during the pass, then PARK: the board parked and then re-armed the aborted plan,
// whose alarm had passed, so it homed and resumed the pass. Now it parks and stays aborted.
TEST(StateMachine, AbortThenParkDoesNotResumeThePass) {
  Sm m = reach(TrackerState::kTracking);
  ASSERT_EQ(m.state(), TrackerState::kTracking);
  ASSERT_EQ(m.must(LinkType::kAbort), LinkStatus::kOk);
  EXPECT_EQ(m.state(), TrackerState::kAborted);
  ASSERT_EQ(m.must(LinkType::kPark), LinkStatus::kOk);
  EXPECT_EQ(m.state(), TrackerState::kParking);
  ASSERT_TRUE(m.run_until([&] { return m.state() != TrackerState::kParking; }, 60 * kS));
  EXPECT_EQ(m.state(), TrackerState::kAborted);
  EXPECT_EQ(m.tracker->position()[0], 0);  // parked
  m.run_for(20 * kS);                      // the pass is still on: nothing re-arms it
  EXPECT_EQ(m.state(), TrackerState::kAborted);
  EXPECT_FALSE(m.board->drivers());
  // An Easycomm set point and its end do not re-arm it either.
  m.say("AZ10 EL10\n");
  EXPECT_EQ(m.state(), TrackerState::kSlewing);
  ASSERT_TRUE(m.run_until([&] { return m.state() != TrackerState::kSlewing; }, 30 * kS));
  EXPECT_EQ(m.state(), TrackerState::kAborted);
  // START does: the pass is still on, so the board homes at once and catches up.
  ASSERT_EQ(m.must(LinkType::kStart), LinkStatus::kOk);
  EXPECT_EQ(m.state(), TrackerState::kHoming);  // armed, and its alarm is past: at once
}

// A park or a slew ends in the state it began in: only an armed plan is re-armed.
TEST(StateMachine, AMoveEndsInTheStateItBeganIn) {
  for (TrackerState from : {TrackerState::kNoPlan, TrackerState::kArmed, TrackerState::kDone,
                            TrackerState::kError, TrackerState::kAborted}) {
    SCOPED_TRACE(state_name(from));
    Sm m = reach(from);
    ASSERT_EQ(m.state(), from);
    // (error: the elevation ran 60 s down without finding the switch, 300 deg outside its soft
    // limits, where the executor takes no set point; PARK brings it back)
    if (from != TrackerState::kError) {
      m.say("AZ20 EL15\n");
      EXPECT_EQ(m.state(), TrackerState::kSlewing);
      ASSERT_TRUE(m.run_until([&] { return m.state() != TrackerState::kSlewing; }, 30 * kS));
      EXPECT_EQ(m.state(), from) << "after the slew";
      // a jog (Hamlib M) that runs to the elevation's soft limit ends there, in the same state
      m.say("MU\n");
      EXPECT_EQ(m.state(), TrackerState::kSlewing);
      ASSERT_TRUE(m.run_until([&] { return m.state() != TrackerState::kSlewing; }, 60 * kS));
      EXPECT_EQ(m.state(), from) << "after the jog";
    }
    ASSERT_EQ(m.must(LinkType::kPark), LinkStatus::kOk);
    EXPECT_EQ(m.state(), TrackerState::kParking);
    ASSERT_TRUE(m.run_until([&] { return m.state() != TrackerState::kParking; }, 90 * kS));
    EXPECT_EQ(m.state(), from) << "after the park";
    EXPECT_EQ(m.tracker->position()[0], 0);
    EXPECT_FALSE(m.board->drivers());
  }
}

// A power cycle (or reset, or wake from standby) does not re-arm an aborted plan: the abort
// mark in the EEPROM holds it; START clears the mark; a new plan is never marked.
TEST(StateMachine, AnAbortedPlanStaysAbortedAcrossAPowerCycle) {
  Sm m = reach(TrackerState::kAborted);
  m.reboot();
  EXPECT_EQ(m.state(), TrackerState::kAborted);
  EXPECT_EQ(m.tracker->plan_kind(), PlanKind::kNative);
  m.run_for(45 * kS);  // past the alarm: nothing happens
  EXPECT_EQ(m.state(), TrackerState::kAborted);
  EXPECT_FALSE(m.board->drivers());
  // TIME_SET does not arm it either (it re-arms an armed or no-plan board only).
  std::vector<std::uint8_t> p(8);
  link_put_i64(p.data(), m.board->rtc_now().utc_us);
  EXPECT_EQ(m.must(LinkType::kTimeSet, p), LinkStatus::kOk);
  EXPECT_EQ(m.state(), TrackerState::kAborted);
  ASSERT_EQ(m.must(LinkType::kStart), LinkStatus::kOk);
  EXPECT_NE(m.state(), TrackerState::kAborted);
  m.reboot();
  EXPECT_NE(m.state(), TrackerState::kAborted) << "START cleared the mark";
  // Aborted again, then a new plan: armed, and still armed after a reboot.
  ASSERT_EQ(m.must(LinkType::kAbort), LinkStatus::kOk);
  m.reboot();
  ASSERT_EQ(m.state(), TrackerState::kAborted);
  ASSERT_TRUE(m.upload(plan_b()));
  EXPECT_EQ(m.state(), TrackerState::kArmed);
  m.reboot();
  EXPECT_EQ(m.state(), TrackerState::kArmed);
  // An Easycomm stop of a slew disarms too, across a reboot as well.
  m.say("AZ30 EL20\n");
  ASSERT_EQ(m.state(), TrackerState::kSlewing);
  m.run_for(200'000);
  m.say("SA SE\n");
  EXPECT_EQ(m.state(), TrackerState::kAborted);
  m.reboot();
  EXPECT_EQ(m.state(), TrackerState::kAborted);
}

// The abort mark is written into the other slot's header page, never the active plan's: a
// power cut in the middle of its write leaves the stored plan intact.
TEST(StateMachine, APowerCutWhileWritingTheAbortMarkKeepsTheStoredPlan) {
  Sm m = reach(TrackerState::kArmed);
  const std::vector<std::uint8_t> before = m.board->eeprom();
  ASSERT_EQ(m.must(LinkType::kAbort), LinkStatus::kOk);
  const std::vector<std::uint8_t>& after = m.board->eeprom();
  std::vector<std::size_t> changed;
  for (std::size_t i = 0; i < before.size(); ++i) {
    if (before[i] != after[i]) changed.push_back(i);
  }
  ASSERT_FALSE(changed.empty());
  const std::size_t slot = after.size() / 2;
  const int active = m.tracker->store().active();
  for (std::size_t i : changed) {
    EXPECT_EQ(static_cast<int>(i / slot), 1 - active)
        << "byte " << i << " is in the active plan's slot";
    EXPECT_LT(i % slot, 64u) << "outside the other slot's header page";
  }
  // Cut at every byte of the mark's write: the stored plan boots, aborted or (mark lost) armed.
  for (std::size_t keep = 0; keep <= changed.size(); ++keep) {
    std::vector<std::uint8_t> img = before;
    for (std::size_t k = 0; k < keep; ++k) img[changed[k]] = after[changed[k]];
    Sm::Options o;
    o.eeprom = img;
    o.rtc = m.board->rtc_now();
    Sm r(o);
    EXPECT_EQ(r.tracker->plan_kind(), PlanKind::kNative) << keep;
    EXPECT_EQ(r.state(), keep == changed.size() ? TrackerState::kAborted : TrackerState::kArmed)
        << keep;
  }
}

// START while parking answered "busy executing a pass (abort it first)": now the answer names
// the state, and the host says it.
TEST(StateMachine, StartWhileParkingSaysParking) {
  Sm m = reach(TrackerState::kParking);
  ASSERT_EQ(m.state(), TrackerState::kParking);
  std::vector<std::uint8_t> body;
  ASSERT_EQ(m.must(LinkType::kStart, {}, &body), LinkStatus::kBusy);
  ASSERT_EQ(body.size(), 1u);
  EXPECT_EQ(body[0], static_cast<std::uint8_t>(TrackerState::kParking));
  const std::string text = host::refusal_text(LinkType::kStart,
                                              host::BoardResponse{LinkStatus::kBusy, body, 0});
  EXPECT_EQ(text, "busy: the board is parking (ABORT stops it)");
  EXPECT_EQ(text.find("pass"), std::string::npos) << text;
  // PLAN_DATA's busy answer keeps its offset first.
  EXPECT_EQ(
      link_busy_state(LinkType::kPlanData, std::vector<std::uint8_t>{0, 0, 0, 0, 3}.data(), 5), 3);
  EXPECT_EQ(link_busy_state(LinkType::kStart, nullptr, 0), -1);  // a board of an older firmware
  EXPECT_EQ(host::refusal_text(LinkType::kStart, host::BoardResponse{LinkStatus::kBusy, {}, 0}),
            "busy");
}

// The same through the CLI: `lazo board start` while lazo-board parks prints what it does.
TEST(StateMachine, LazoBoardStartWhileParkingSaysParking) {
  test::BoardProcess board({"--tcp", "0", "--speed", "5"}, "sm_park");
  ASSERT_FALSE(board.endpoint().empty()) << board.log();
  const int port = std::stoi(board.endpoint());
  {  // an Easycomm set point 90 deg away (about 5.4 s of slew, 1.1 s at --speed 5)
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = htons(static_cast<std::uint16_t>(port));
    ASSERT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
    const std::string line = "AZ90.0 EL0.0\n";
    ASSERT_EQ(::write(fd, line.data(), line.size()), static_cast<ssize_t>(line.size()));
    std::this_thread::sleep_for(std::chrono::milliseconds(2500));
    ::close(fd);
  }
  const std::string link = " --tcp 127.0.0.1:" + board.endpoint();
  const auto park = test::run_lazo("board park" + link);
  ASSERT_EQ(park.rc, 0) << park.err;  // 90 deg at 5 deg/s: 18 s, 3.6 s at --speed 5
  const auto start = test::run_lazo("board start" + link);
  EXPECT_NE(start.rc, 0);
  EXPECT_NE(start.err.find("board refused START: busy: the board is parking (ABORT stops it)"),
            std::string::npos)
      << start.err;
  EXPECT_EQ(start.err.find("executing a pass"), std::string::npos) << start.err;
}

}  // namespace
}  // namespace lazo
