// lazo-board: the tracker firmware (firmware/app) on the virtual board, as a host program.
//   lazo-board [--tcp PORT] [--eeprom FILE] [--speed X] [--start-time ISO|now] [--rtc-invalid]
//              [--step-log FILE] [--el-above-switch-steps N] [--lead-s S] [--board-id N]
//              [--az-switch-steps N] [--az-start-steps N]
//              [--exit-after-passes N] [--exit-after-s S] [--power-cut-after-writes N]
//              [--memory host|c8|cb]
//              [--gps FILE | --gps-pty] [--gps-ppm P] [--gps-log FILE] [--station-from-gps]
//              [--truth-model LIST] [--truth-lat DEG] [--eyepiece-file PATH]
// Prints "serial /dev/pts/N" (or "tcp PORT") on stdout, then runs until stopped or an exit
// condition; its state changes go to stderr. SIGUSR1 stops the pacing (--speed 0 from then on):
// a test that has finished talking to the board lets the rest of a pass run at full speed.
// docs/board.md describes every option.
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <string>
#include <vector>

#include <cmath>
#include <utility>

#include "lazo/fw/memory_configs.hpp"
#include "lazo/fw/tracker.hpp"
#include "lazo/host/io/errors.hpp"
#include "lazo/host/io/pointing_model_io.hpp"
#include "lazo/mount/mount.hpp"
#include "lazo/sky/frames.hpp"
#include "virtual_board.hpp"

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }
volatile std::sig_atomic_t g_unpaced = 0;
void on_unpace(int) { g_unpaced = 1; }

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

// The test interface of the truth mount (docs/board.md, "Eyepiece file"): the physical mount is
// the board's mount (its axes, alignment) with the truth pointing model in place of its own;
// whenever the axes have stopped, PATH is rewritten (a temporary, then renamed) with one JSON
// line: where the beam points through that mount, and the step counts behind it.
struct Eyepiece {
  std::string path;                                   // empty: off
  std::vector<std::pair<std::string, double>> terms;  // --truth-model (names resolved per type)
  double lat_deg = 0;                                 // --truth-lat (an equatorial mount's pole)
  bool reported = false;
  std::int32_t at[2] = {0, 0};  // the motor positions of the last report

  // The board has been still this long after its last step: the axes stopped.
  static constexpr std::int64_t kStillUs = 200'000;

  // The instant by which poll() wants to run again (INT64_MAX: nothing pending).
  [[nodiscard]] std::int64_t due_us(const lazo::vboard::VirtualBoard& b) const {
    if (path.empty() || !b.step_queue_empty() ||
        (reported && b.motor_position(0) == at[0] && b.motor_position(1) == at[1]))
      return INT64_MAX;
    return b.last_step_us() + kStillUs;
  }

  void poll(const lazo::vboard::VirtualBoard& b, const lazo::MountConfig& mount) {
    const std::int64_t due = due_us(b);
    if (due == INT64_MAX || b.micros() < due) return;
    at[0] = b.motor_position(0);
    at[1] = b.motor_position(1);
    reported = true;
    write(b, mount);
  }

  void write(const lazo::vboard::VirtualBoard& b, const lazo::MountConfig& mount) const {
    lazo::MountConfig truth = mount;
    std::string model_text, problem;
    try {
      truth.model = lazo::host::terms_for_type(terms, mount.type, "--truth-model");
      model_text = lazo::host::format_term_list(truth.model, mount.type);
    } catch (const lazo::host::InputError& e) {
      problem = e.what();
    }
    // The axis readings the motor positions mean: the azimuth its motor count from where it
    // stood at the first boot (the truth mount's zero there; a board that homes it on a switch
    // counts from the switch, and the difference is an index the model fits), the elevation at
    // its home angle on the switch (motor position 0).
    const double pos[2] = {static_cast<double>(mount.axis[0].direction) * at[0],
                           static_cast<double>(lazo::home_usteps(mount.axis[1])) +
                               static_cast<double>(mount.axis[1].direction) * at[1]};
    const double a0 = lazo::deg_from_usteps(mount.axis[0], pos[0]);
    const double a1 = lazo::deg_from_usteps(mount.axis[1], pos[1]);
    double az = 0, el = 0;
    if (problem.empty()) {
      const auto model = lazo::MountModel::create(truth, lat_deg);
      if (model) lazo::az_el_of_enu(model->forward(a0, a1), &az, &el);
      else problem = "the truth mount is not valid";
    }
    char t[40];
    lazo::format_iso8601(lazo::Instant{b.rtc_now().utc_us - (b.micros() - b.last_step_us())}, 3, t,
                         sizeof t);
    std::string line;
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "{\"utc\":\"%s\",\"steps\":[%d,%d],\"axis_deg\":[%.9f,%.9f],\"mount\":\"%s\"", t,
                  at[0], at[1], a0, a1, lazo::to_string(mount.type));
    line = buf;
    if (problem.empty()) {
      std::snprintf(buf, sizeof buf,
                    ",\"beam_az_deg\":%.9f,\"beam_el_deg\":%.9f,\"truth_model\":\"%s\"}\n", az, el,
                    model_text.c_str());
    } else {
      std::string q;
      for (char c : problem) q += c == '"' || c == '\\' ? '\'' : c;
      std::snprintf(buf, sizeof buf, ",\"error\":\"%s\"}\n", q.c_str());
    }
    line += buf;
    const std::string tmp = path + ".tmp";
    std::FILE* f = std::fopen(tmp.c_str(), "w");
    bool ok = f != nullptr && std::fwrite(line.data(), 1, line.size(), f) == line.size();
    if (f != nullptr) ok = std::fclose(f) == 0 && ok;
    if (!ok || std::rename(tmp.c_str(), path.c_str()) != 0)
      std::fprintf(stderr, "lazo-board: cannot write the eyepiece file %s\n", path.c_str());
  }
};

// The tracker with memory configuration Mem on the board until stopped; the exit status.
template <class Mem>
int run_tracker(lazo::vboard::VirtualBoard& board, const lazo::fw::TrackerConfig& tc,
                const lazo::fw::GpsConfig& gc, const RunLimits& lim, Eyepiece eye) {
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
    eye.poll(board, tracker.mount());
    if (g_unpaced != 0 && board.speed() != 0) board.set_speed(0);
    board.idle(std::min(tracker.next_deadline_us(), eye.due_us(board)));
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
  Eyepiece eyepiece;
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
    else if (a == "--az-switch-steps") {
      o.az_switch = true;
      o.az_switch_steps = static_cast<std::int32_t>(
          parse_int(a.c_str(), val(), -100000000, 100000000));
    } else if (a == "--az-start-steps")
      o.az_start_steps = static_cast<std::int32_t>(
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
    else if (a == "--truth-model") {
      try {
        opt.eyepiece.terms = lazo::host::split_term_list(val(), "--truth-model");
      } catch (const lazo::host::InputError& e) {
        usage(e.what());
      }
    } else if (a == "--truth-lat") {
      const char* v = val();
      char* end = nullptr;
      opt.eyepiece.lat_deg = std::strtod(v, &end);
      if (end == v || *end != '\0' || !(std::fabs(opt.eyepiece.lat_deg) <= 90))
        usage("--truth-lat: not a latitude in -90..90 deg");
    } else if (a == "--eyepiece-file") opt.eyepiece.path = val();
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
  if (!opt.eyepiece.terms.empty() && opt.eyepiece.path.empty())
    usage("--truth-model goes with --eyepiece-file (where the truth mount's beam is reported)");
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
        "           [--az-switch-steps N] [--az-start-steps N]\n"
        "           [--exit-after-passes N] [--exit-after-s S] [--power-cut-after-writes N] "
        "[--home-timeout-s S]\n"
        "           [--memory host|c8|cb] [--gps FILE | --gps-pty] [--gps-ppm P] [--gps-log FILE] "
        "[--station-from-gps]\n"
        "           [--truth-model LIST] [--truth-lat DEG] [--eyepiece-file PATH]\n");
    return 0;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGUSR1, on_unpace);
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
      return run_tracker<lazo::fw::StmC8Memory>(board, opt.tracker, opt.gps, opt.limits,
                                                opt.eyepiece);
    if (opt.memory == "cb")
      return run_tracker<lazo::fw::StmCbMemory>(board, opt.tracker, opt.gps, opt.limits,
                                                opt.eyepiece);
    return run_tracker<HostMemory>(board, opt.tracker, opt.gps, opt.limits, opt.eyepiece);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lazo-board: %s\n", e.what());
    return 1;
  }
  return 0;
}
