// lazo-board: the tracker firmware (firmware/app) on the virtual board, as a host program.
//   lazo-board [--tcp PORT] [--eeprom FILE] [--speed X] [--start-time ISO|now] [--rtc-invalid]
//              [--step-log FILE] [--el-above-switch-steps N] [--lead-s S] [--board-id N]
//              [--exit-after-passes N] [--exit-after-s S] [--power-cut-after-writes N]
//              [--memory host|c8|cb]
//              [--gps FILE | --gps-pty] [--gps-ppm P] [--gps-log FILE] [--station-from-gps]
// Prints "serial /dev/pts/N" (or "tcp PORT") on stdout, then runs until stopped or an exit
// condition; its state changes go to stderr. docs/board.md describes every option.
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <string>
#include <vector>

#include "lazo/fw/memory_configs.hpp"
#include "lazo/fw/tracker.hpp"
#include "virtual_board.hpp"

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

// Large enough for any plan a slot holds (64 KiB): the host build has RAM to spare.
using HostMemory = lazo::fw::TrackerMemory<65536, 16384, 256, true>;

[[noreturn]] void usage(const char* msg) {
  std::fprintf(
      stderr,
      "lazo-board: %s (see the header of firmware/boards/virtual/main.cpp or docs/board.md)\n",
      msg);
  std::exit(2);
}

long long parse_int(const char* opt, const char* v, long long lo, long long hi) {
  char* end = nullptr;
  const long long x = std::strtoll(v, &end, 10);
  if (end == v || *end != '\0' || x < lo || x > hi)
    usage((std::string(opt) + ": not an integer in range").c_str());
  return x;
}
double parse_double(const char* opt, const char* v) {
  char* end = nullptr;
  const double x = std::strtod(v, &end);
  if (end == v || *end != '\0' || !(x >= 0))
    usage((std::string(opt) + ": not a non-negative number").c_str());
  return x;
}

struct RunLimits {
  long long exit_after_passes = -1;
  double exit_after_s = -1;
};

// The tracker with memory configuration Mem on the board until stopped; the exit status.
template <class Mem>
int run_tracker(lazo::vboard::VirtualBoard& board, const lazo::fw::TrackerConfig& tc,
                const lazo::fw::GpsConfig& gc, const RunLimits& lim) {
  static lazo::fw::Tracker<lazo::vboard::VirtualBoard, Mem> tracker(board, tc, gc);
  tracker.boot();
  lazo::fw::TrackerState last = tracker.state();
  std::fprintf(stderr, "lazo-board: state %s\n", lazo::fw::to_string(last));
  while (g_stop == 0 && board.powered()) {
    tracker.poll();
    if (tracker.state() != last) {
      last = tracker.state();
      char t[40];
      lazo::format_iso8601(board.rtc_now(), 3, t, sizeof t);
      std::fprintf(stderr, "lazo-board: %s state %s (error %s)\n", t, lazo::fw::to_string(last),
                   lazo::fw::to_string(tracker.last_error()));
    }
    if (lim.exit_after_passes > 0 &&
        tracker.passes_done() >= static_cast<std::uint64_t>(lim.exit_after_passes))
      break;
    if (lim.exit_after_s >= 0 && static_cast<double>(board.micros()) * 1e-6 >= lim.exit_after_s)
      break;
    board.idle(tracker.next_deadline_us());
  }
  if (!board.powered()) {
    std::fprintf(stderr, "lazo-board: simulated power cut after %lld page writes\n",
                 static_cast<long long>(board.page_writes()));
    return 3;
  }
  return tracker.state() == lazo::fw::TrackerState::kError ? 1 : 0;
}

std::vector<std::string> read_lines(const char* path) {
  std::ifstream f(path);
  if (!f) usage((std::string("--gps: cannot read ") + path).c_str());
  std::vector<std::string> out;
  for (std::string l; std::getline(f, l);) out.push_back(l);
  return out;
}

lazo::Instant real_now() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return lazo::Instant{static_cast<std::int64_t>(ts.tv_sec) * 1'000'000 + ts.tv_nsec / 1000};
}

// The command line (the header above); exits with status 2 and a message on a bad option.
struct Options {
  lazo::vboard::VirtualBoardOptions board;
  lazo::fw::TrackerConfig tracker;
  lazo::fw::GpsConfig gps;
  int tcp = -1;
  RunLimits limits;
  std::string memory = "host";
  bool help = false;
};

Options parse_options(int argc, char** argv) {
  Options opt;
  lazo::vboard::VirtualBoardOptions& o = opt.board;
  lazo::fw::TrackerConfig& tc = opt.tracker;
  RunLimits& lim = opt.limits;
  o.rtc_start = real_now();
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto val = [&]() -> const char* {
      if (i + 1 >= argc) usage((a + " needs a value").c_str());
      return argv[++i];
    };
    if (a == "--tcp") opt.tcp = static_cast<int>(parse_int("--tcp", val(), 0, 65535));
    else if (a == "--eeprom") o.eeprom_file = val();
    else if (a == "--speed") o.speed = parse_double("--speed", val());
    else if (a == "--start-time") {
      const std::string t = val();
      if (t != "now") {
        const auto r = lazo::parse_iso8601(t.c_str(), t.size());
        if (!r) usage("--start-time: not an ISO-8601 UTC time");
        o.rtc_start = *r;
      }
    } else if (a == "--rtc-invalid") o.rtc_valid = false;
    else if (a == "--step-log") o.step_log = val();
    else if (a == "--el-above-switch-steps")
      o.el_above_switch_steps = static_cast<std::int32_t>(
          parse_int(a.c_str(), val(), -100000000, 100000000));
    else if (a == "--lead-s")
      tc.lead_s = static_cast<std::uint32_t>(parse_int(a.c_str(), val(), 5, 3600));
    else if (a == "--board-id")
      o.board_id = static_cast<std::uint32_t>(parse_int(a.c_str(), val(), 0, 0xFFFFFFFFLL));
    else if (a == "--exit-after-passes")
      lim.exit_after_passes = parse_int(a.c_str(), val(), 1, 1000000);
    else if (a == "--exit-after-s") lim.exit_after_s = parse_double(a.c_str(), val());
    else if (a == "--power-cut-after-writes")
      o.power_cut_after_writes = parse_int(a.c_str(), val(), 0, 1LL << 40);
    else if (a == "--home-timeout-s")
      tc.home_timeout_us = static_cast<std::int64_t>(parse_double(a.c_str(), val()) * 1e6);
    else if (a == "--gps") {
      o.gps_lines = read_lines(val());
      if (o.gps_lines.empty()) usage("--gps: the file has no lines");
    } else if (a == "--gps-pty") o.gps_pty = true;
    else if (a == "--gps-ppm") {
      const char* v = val();
      char* end = nullptr;
      o.gps_ppm = std::strtod(v, &end);
      if (end == v || *end != '\0' || !(o.gps_ppm > -1000 && o.gps_ppm < 1000))
        usage("--gps-ppm: not a number in -1000..1000");
    } else if (a == "--gps-log") o.gps_log = val();
    else if (a == "--station-from-gps") opt.gps.station_from_gps = true;
    else if (a == "--memory") {
      opt.memory = val();
      if (opt.memory != "host" && opt.memory != "c8" && opt.memory != "cb")
        usage("--memory: host, c8 or cb");
    } else if (a == "-h" || a == "--help") {
      opt.help = true;
      return opt;
    } else usage(("unknown option " + a).c_str());
  }
  if (!o.gps_lines.empty() && o.gps_pty) usage("--gps and --gps-pty exclude each other");
  return opt;
}

}  // namespace

int main(int argc, char** argv) {
  const Options opt = parse_options(argc, argv);
  if (opt.help) {
    std::printf(
        "lazo-board [--tcp PORT] [--eeprom FILE] [--speed X] [--start-time ISO|now] "
        "[--rtc-invalid]\n"
        "           [--step-log FILE] [--el-above-switch-steps N] [--lead-s S] [--board-id N]\n"
        "           [--exit-after-passes N] [--exit-after-s S] [--power-cut-after-writes N] "
        "[--home-timeout-s S]\n"
        "           [--memory host|c8|cb] [--gps FILE | --gps-pty] [--gps-ppm P] [--gps-log FILE] "
        "[--station-from-gps]\n");
    return 0;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGPIPE, SIG_IGN);
  try {
    lazo::vboard::VirtualBoard board(opt.board);
    if (opt.tcp >= 0) {
      board.listen_tcp(opt.tcp);
      std::printf("tcp %d\n", board.tcp_port());
    } else {
      std::printf("serial %s\n", board.open_pty().c_str());
    }
    if (opt.board.gps_pty) std::printf("gps %s\n", board.gps_pty_path().c_str());
    std::fflush(stdout);
    // c8 / cb: the STM32F103C8 / CB images' capacities (c8: plan mode only).
    if (opt.memory == "c8")
      return run_tracker<lazo::fw::StmC8Memory>(board, opt.tracker, opt.gps, opt.limits);
    if (opt.memory == "cb")
      return run_tracker<lazo::fw::StmCbMemory>(board, opt.tracker, opt.gps, opt.limits);
    return run_tracker<HostMemory>(board, opt.tracker, opt.gps, opt.limits);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lazo-board: %s\n", e.what());
    return 1;
  }
  return 0;
}
