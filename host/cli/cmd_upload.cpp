// lazo upload PLAN (--port DEV [--baud 115200] | --tcp HOST:PORT) [--protocol lazo|labosat-v1]
//                  [--no-time-sync] [--lead-s S] [--battery-mah C] [--force]
// lazo board (status|sync|abort|park|start) (--port DEV [--baud B] | --tcp HOST:PORT) [--format
// table|json]
//            [--watch [--count N] [--interval-s S]] (status)
// docs/protocol.md specifies both protocols; docs/board.md the board and its states.
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>

#include "cli.hpp"
#include "config_defaults.hpp"
#include "lazo/executor/energy.hpp"
#include "lazo/host/io/board_link.hpp"
#include "lazo/host/io/element_record_io.hpp"
#include "lazo/host/io/elements_io.hpp"
#include "lazo/host/io/errors.hpp"
#include "lazo/host/io/mount_config.hpp"
#include "lazo/host/io/transport.hpp"
#include "lazo/onboard/onboard.hpp"
#include "lazo/wire/element_record.hpp"
#include "options.hpp"
#include "progress.hpp"

namespace lazo::cli {
namespace {

// --battery-mah: a charge capacity (0: no warning).
constexpr Range kCapacityRange{0, kInfinity, false, true, "", "{0}: a capacity >= 0"};

struct LinkArgs {
  std::string port;
  int baud = 115200;
  std::string tcp;
};

void add_link_options(CLI::App* sub, LinkArgs& a) {
  sub->add_option("--port", a.port, "Serial device of the board (e.g. /dev/ttyUSB0)");
  sub->add_option("--baud", a.baud, "Serial speed (default 115200)");
  sub->add_option("--tcp", a.tcp, "HOST:PORT of the board (a Wi-Fi bridge or lazo-board --tcp)");
}

std::unique_ptr<host::Transport> open_link(const LinkArgs& a) {
  if (a.port.empty() == a.tcp.empty())
    throw host::InputError("give exactly one of --port DEV and --tcp HOST:PORT");
  host::validate_baud(a.baud);
  return a.port.empty() ? host::open_tcp(a.tcp) : host::open_serial(a.port, a.baud);
}

std::string fw_version(std::uint32_t v) {
  return fmt::format("{}.{}.{}", v >> 16, (v >> 8) & 0xFF, v & 0xFF);
}

// HELLO, and the board line of upload's report.
LinkHello hello_and_print(host::BoardSession& s) {
  const LinkHello h = s.hello();
  std::printf("board       id %08X, firmware %s, storage %u bytes\n", h.board_id,
              fw_version(h.firmware_version).c_str(), h.storage_bytes);
  return h;
}

void print_clock_sync(const host::ClockSync& c) {
  std::printf("clock       offset %+.3f ms -> %+.3f ms after sync (RTT %.3f ms)\n",
              static_cast<double>(c.offset_before_us) * 1e-3,
              static_cast<double>(c.offset_after_us) * 1e-3, static_cast<double>(c.rtt_us) * 1e-3);
}

// The GPS block of STATUS (docs/protocol.md 2.5; boards without it: null / no line).
const char* gps_state_name(std::uint8_t v) {
  static const char* const kNames[] = {"none", "no-data", "no-fix", "fix", "disciplined"};
  return v < 5 ? kNames[v] : "unknown";
}
nlohmann::ordered_json gps_json(const std::optional<LinkGpsStatus>& g) {
  if (!g) return nullptr;
  nlohmann::ordered_json j;
  j["state"] = gps_state_name(g->state);
  j["quality"] = g->quality;
  j["satellites"] = g->satellites;
  j["pps_age_ms"] = g->pps_age_ms == 0xFFFFFFFFu ? nlohmann::ordered_json(nullptr)
                                                 : nlohmann::ordered_json(g->pps_age_ms);
  j["pps_edges"] = g->pps_edges;
  j["rtc_ppm"] = g->rtc_ppm_milli == INT32_MIN ? nlohmann::ordered_json(nullptr)
                                               : nlohmann::ordered_json(g->rtc_ppm_milli * 1e-3);
  j["last_error_us"] = g->last_error_us;
  j["rtc_from_gps"] = (g->flags & kGpsFlagRtcFromGps) != 0;
  j["station_from_gps"] = (g->flags & kGpsFlagStationFromGps) != 0;
  j["position"] = (g->flags & kGpsFlagPosition) != 0
                      ? nlohmann::ordered_json{{"lat_deg", g->lat_e7_deg * 1e-7},
                                               {"lon_deg", g->lon_e7_deg * 1e-7},
                                               {"height_m", g->height_mm * 1e-3}}
                      : nlohmann::ordered_json(nullptr);
  return j;
}
void print_gps(const std::optional<LinkGpsStatus>& g) {
  if (!g || g->state == 0) return;
  std::printf("gps         %s, quality %u, %u satellites", gps_state_name(g->state), g->quality,
              g->satellites);
  if (g->pps_age_ms != 0xFFFFFFFFu)
    std::printf(", PPS %.1f s ago (%u edges)", g->pps_age_ms * 1e-3, g->pps_edges);
  if (g->rtc_ppm_milli != INT32_MIN)
    std::printf(", RTC %+.3f ppm, last error %+d us", g->rtc_ppm_milli * 1e-3, g->last_error_us);
  std::printf("\n");
  if ((g->flags & kGpsFlagPosition) != 0)
    std::printf("gps fix     %.7f, %.7f, %.3f m (ellipsoid)%s\n", g->lat_e7_deg * 1e-7,
                g->lon_e7_deg * 1e-7, g->height_mm * 1e-3,
                (g->flags & kGpsFlagStationFromGps) != 0 ? ", the board's station" : "");
}

const char* state_name(std::uint8_t s) {
  static const char* const names[] = {"no-plan", "armed", "homing",  "tracking", "done",
                                      "parking", "error", "aborted", "slewing"};
  return s < 9 ? names[s] : "unknown";
}
const char* error_name(std::uint8_t e) {
  static const char* const names[] = {"none",          "home-timeout",
                                      "storage",       "bad-stored-plan",
                                      "clock-not-set", "executor",
                                      "pass-missed",   "elements-plan"};
  return e < 8 ? names[e] : "unknown";
}

void check_battery(double charge_mah, double capacity_mah) {
  if (capacity_mah > 0 && charge_mah > capacity_mah)
    std::fprintf(stderr,
                 "lazo: warning: the pass needs %.0f mAh, more than the battery's %.0f mAh\n",
                 charge_mah, capacity_mah);
}

// ---- can the board make the pass? ---------------------------------------------------------------
// From its alarm the board homes the elevation down to the switch at the firmware's homing rate
// (TrackerConfig::home_rate_deg_s), then its executor moves both axes to the plan's first point
// at 80 % of the mount's rate and acceleration (ExecutorConfig); a labosat-v1 plan moves there at
// the homing rate. An upper bound of that time: the board cannot know its elevation before it
// homes (it counts from its boot), so the homing is taken from the top of the elevation range.
constexpr double kBoardHomeRateDegS = 5.0;
constexpr double kPrepositionFraction = 0.8;

double trapezoid_s(double dist_deg, double rate, double accel) {
  const double d = std::fabs(dist_deg);
  if (!(rate > 0)) return 0.0;
  if (!(accel > 0)) return d / rate;
  return d <= rate * rate / accel ? 2.0 * std::sqrt(d / accel) : d / rate + rate / accel;
}

double board_ready_s(const host::PlanFile& pf, const LinkBoardStatus& st) {
  if (pf.mount) {
    // The board counts its position in the stored plan's microsteps; the new plan reads them as its
    // own.
    const AxisConfig& az = pf.mount->axis[0];
    const AxisConfig& el = pf.mount->axis[1];
    const double az_now = deg_from_usteps(az, st.position_usteps[0]);
    const double homing = std::max(0.0, el.max_deg - el.home_deg) / kBoardHomeRateDegS;
    return homing +
           std::max(trapezoid_s(pf.first_deg[0] - az_now, kPrepositionFraction * az.max_rate_deg_s,
                                kPrepositionFraction * az.max_accel_deg_s2),
                    trapezoid_s(pf.first_deg[1] - el.home_deg,
                                kPrepositionFraction * el.max_rate_deg_s,
                                kPrepositionFraction * el.max_accel_deg_s2));
  }
  const double az_now = st.position_usteps[0] * kLabosatDefaultDegPerStep;
  return (90.0 + std::max(std::fabs(pf.first_deg[0] - az_now), std::fabs(pf.first_deg[1]))) /
         kBoardHomeRateDegS;
}

// A pass that is over, or that ends before the board can wake, home and get to it, is refused
// (InputError: exit 2) unless `force`; one the board reaches after its start is played from there,
// and this says so. `now`: the clock the board will run on; `lead_s`: its alarm before the start.
void check_pass_timing(const std::string& what, Instant start, Instant end, Instant now,
                       double lead_s, double ready_s, bool force) {
  const std::string hint =
      "plan the next pass (lazo plan --next; lazo passes lists them) and upload that, or give "
      "--force to store this one anyway";
  std::string refuse;
  const Instant wake = std::max(now, start - static_cast<std::int64_t>(std::llround(lead_s * 1e6)));
  const Instant ready = wake + static_cast<std::int64_t>(std::llround(ready_s * 1e6));
  if (!(now < end)) {
    refuse = fmt::format("{}: the pass ended {}, {} before the board's clock ({}): {}", what,
                         shown(end, 0), human_span(static_cast<double>(now - end) * 1e-6),
                         shown(now, 0), hint);
  } else if (!(ready < end)) {
    refuse = fmt::format(
        "{}: the pass ends {}, {} after the board's clock ({}), before the board can home and "
        "reach it (~{:.0f} s): {}",
        what, shown(end, 0), human_span(static_cast<double>(end - now) * 1e-6), shown(now, 0),
        ready_s, hint);
  }
  if (!refuse.empty()) {
    if (!force) throw host::InputError(refuse);
    std::fprintf(stderr, "lazo: warning (--force): %s\n",
                 refuse.substr(0, refuse.find(": plan the next")).c_str());
    return;
  }
  if (!(ready > start)) return;
  if (now >= start)
    std::printf(
        "late        the pass is in progress (it began %s, %s ago by the board's clock): the board "
        "plays it from now, on the track"
        " within ~%.0f s (homing and reaching it)\n",
        shown(start, 0).c_str(), human_span(static_cast<double>(now - start) * 1e-6).c_str(),
        ready_s);
  else
    std::printf(
        "late        the pass starts in %s but the board may need ~%.0f s to home and reach its "
        "first point%s: it may join up to"
        " %.0f s into the pass and plays it from there\n",
        human_span(static_cast<double>(start - now) * 1e-6).c_str(), ready_s,
        now < start - static_cast<std::int64_t>(std::llround(lead_s * 1e6)) ? " (raise --lead-s)"
                                                                            : "",
        static_cast<double>(ready - start) * 1e-6);
}

// ---- upload -----------------------------------------------------------------------------------

struct UploadArgs {
  std::string plan;
  LinkArgs link;
  std::string protocol = "lazo";
  bool no_sync = false;
  std::uint32_t lead_s = 0;
  double battery_mah = 0;
  // elements mode: the board plans the pass itself
  std::string elements;
  std::string sat;
  std::string mount;
  ObserverArgs observer;
  double min_el_deg = 0.0;
  double sun_exclusion_deg = 30.0;
  bool force = false;
  bool strict = false;  // --strict: a malformed set anywhere in --elements refuses the file
};

// The mount's record (version 2 with its pointing model). A RECORD is one link frame, so a
// model of more than this many terms (float32 each after the model's fixed bytes) does not fit.
constexpr std::size_t kMaxModelTermsInAFrame =
    (kLinkMaxPayload - kMountRecordBytes - kPointingModelFixedBytes) / sizeof(float);
std::vector<std::uint8_t> mount_record_for_link(const host::NamedMount& mount) {
  std::vector<std::uint8_t> mr(kMountRecordMaxBytes);
  char why[160];
  const auto r = encode_mount_record(mount.config, mr.data(), mr.size());
  if (!r) {
    describe(r.error(), why, sizeof why);
    throw host::InputError(fmt::format("mount {}: {}", mount.name, why));
  }
  mr.resize(*r);
  if (mr.size() > kLinkMaxPayload) {
    throw host::InputError(fmt::format(
        "mount {}: its pointing model has too many terms for elements mode (the mount record is "
        "{} bytes, a link frame carries {}: at most {} terms)",
        mount.name, mr.size(), kLinkMaxPayload, kMaxModelTermsInAFrame));
  }
  return mr;
}

// lazo upload --elements F --sat SEL --station S --mount M: the element, station and mount
// records go to the board (RECORD), which finds the next pass after its clock and stores the
// plan it makes (PLAN_ELEMENTS) through the same two-slot commit as an uploaded plan.
int run_upload_elements(const UploadArgs& a) {
  if (!a.plan.empty()) throw host::InputError("give either a plan file or --elements, not both");
  if (a.sat.empty() || a.mount.empty() || a.observer.station.empty())
    throw host::InputError("--elements needs --sat SEL, --station S and --mount M");
  if (a.protocol != "lazo") throw host::InputError("--elements goes over the lazo protocol only");
  const Observer obs(a.observer);
  const host::NamedMount mount = host::resolve_mount(
      a.mount, a.observer.config.empty() ? std::nullopt
                                         : std::optional<std::filesystem::path>(a.observer.config));
  std::vector<host::SkippedSet>
      skipped;  // a bad set of another object is skipped (--strict: refused)
  const std::vector<ElementSet> sets = read_element_file(a.elements, false, a.strict, &skipped);
  const ElementSet& e = select_satellite(sets, skipped, a.sat);
  StationRecord sr;
  sr.station = obs.station().geodetic;
  sr.dut1_s = obs.dut1_at(Instant{host::host_utc_us()});
  sr.refraction = obs.refraction();
  sr.min_elevation_deg = a.min_el_deg;
  sr.sun_exclusion_deg = a.sun_exclusion_deg;
  std::vector<std::uint8_t> er = host::element_record_bytes(e);
  std::vector<std::uint8_t> st(kStationRecordBytes);
  char why[160];
  if (const auto r = encode_station_record(sr, st.data(), st.size()); !r) {
    describe(r.error(), why, sizeof why);
    throw host::InputError(fmt::format("station {}: {}", obs.station().name, why));
  }
  std::vector<std::uint8_t> mr = mount_record_for_link(mount);

  const auto t = open_link(a.link);
  // The board does not read the link while it plans (2.2 to 2.9 s on the STM32 at 72 MHz,
  // docs/board-stm32f103.md): 30 tries of 0.4 s instead of 8 before giving up.
  host::BoardSession s(*t, LinkClientConfig{400000, 30});
  const LinkHello h = hello_and_print(s);
  if ((h.capabilities & kCapElements) == 0)
    throw host::RuntimeError("the board does not plan passes from elements (no elements mode)");
  if (!a.no_sync) print_clock_sync(s.sync_clock());
  // The elements' age where the board will plan: at its clock (this host's after a sync, its
  // own with --no-time-sync; this host's when it has none), before anything is stored.
  {
    const LinkBoardStatus clock = s.status();
    const Instant board_now{clock.clock_valid != 0 ? clock.clock_utc_us : host::host_utc_us()};
    obs.check_elements(e, board_now, board_now);
  }
  if (a.lead_s != 0) s.set_lead(a.lead_s);
  for (const std::vector<std::uint8_t>* rec : {&er, &st, &mr}) {
    const host::BoardResponse r = s.request(LinkType::kRecord, *rec);
    if (r.status != LinkStatus::kOk) {
      const char* what = r.body.size() >= 1 ? to_string(static_cast<RecordErrorCode>(r.body[0]))
                                            : "";
      throw host::RuntimeError(fmt::format("board refused the {} record: {} {}",
                                           static_cast<char>((*rec)[3]), to_string(r.status),
                                           what));
    }
  }
  std::printf(
      "records     %s (%u), epoch %s; station %.6f, %.6f, %.0f m, min el %.1f deg; mount %s\n",
      e.name, e.norad_id, shown(e.epoch, 0).c_str(), sr.station.lat_deg, sr.station.lon_deg,
      sr.station.height_m, sr.min_elevation_deg, mount.name.c_str());
  const host::BoardResponse r = s.request(LinkType::kPlanElements, {});
  if (r.status == LinkStatus::kNoPass)
    throw host::RuntimeError(
        "the board found no pass within its search window (2 days after its clock)");
  if (r.status == LinkStatus::kPlanFailed)
    throw host::RuntimeError(
        fmt::format("the board cannot plan the next pass: {}",
                    r.body.empty() ? "?" : to_string(static_cast<OnboardErrorCode>(r.body[0]))));
  if (r.status != LinkStatus::kOk)
    throw host::RuntimeError(fmt::format("board refused PLAN_ELEMENTS: {}", to_string(r.status)));
  if (r.body.size() < kLinkPlanElementsBytes)
    throw host::RuntimeError("short PLAN_ELEMENTS answer");
  const std::uint8_t* b = r.body.data();
  const Instant aos{link_get_i64(b + 8)}, tca{link_get_i64(b + 16)}, los{link_get_i64(b + 24)};
  const double max_el = static_cast<std::int32_t>(link_get_u32(b + 32)) * 1e-3;
  std::printf("stored      plan %08X (planned on the board), slot sequence %u\n", link_get_u32(b),
              link_get_u32(b + 4));
  std::printf("pass        AOS %s, TCA %s, LOS %s, max el %.3f deg\n", shown(aos, 3).c_str(),
              shown(tca, 3).c_str(), shown(los, 3).c_str(), max_el);
  const LinkBoardStatus bs = s.status();
  std::printf("board       %s, alarm %s\n", state_name(bs.state),
              bs.alarm_utc_us != 0 ? shown(Instant{bs.alarm_utc_us}, 0).c_str() : "none");
  if (bs.clock_valid != 0 && bs.state != 0 && bs.state != 6 &&
      bs.plan_kind == static_cast<std::uint8_t>(PlanKind::kElements)) {
    // The board planned the next pass after its clock: it cannot be over, but it may start
    // sooner than the board can home and reach its first point.
    const Instant start{bs.pass_start_utc_us}, now{bs.clock_utc_us};
    const double lead_s = bs.lead_s;
    const double home_s = std::max(0.0,
                                   mount.config.axis[1].max_deg - mount.config.axis[1].home_deg) /
                          kBoardHomeRateDegS;
    const Instant wake = std::max(now, start - static_cast<std::int64_t>(lead_s * 1e6));
    if (wake + static_cast<std::int64_t>(home_s * 1e6) > start)
      std::printf(
          "late        the pass starts in %s, the board may need ~%.0f s to home: it may join the "
          "pass late and plays it from there\n",
          human_span(static_cast<double>(start - now) * 1e-6).c_str(), home_s);
  }
  if (bs.state == 0 || bs.state == 6)
    throw host::RuntimeError(
        fmt::format("the board planned the pass but will not run it: state {}, last error {}",
                    state_name(bs.state), error_name(bs.last_error)));
  return 0;
}

int run_upload(const UploadArgs& a) {
  if (!a.elements.empty()) return run_upload_elements(a);
  if (a.plan.empty())
    throw host::InputError(
        "give a plan file (from lazo plan) or --elements F --sat SEL --station S --mount M");
  const host::PlanFile pf = host::read_plan_file(a.plan);
  const double lead = a.lead_s != 0 ? a.lead_s : kDefaultLeadS;
  const EnergyEstimate e =
      estimate_pass_energy(static_cast<double>(pf.pass_end - pf.pass_start) * 1e-6, lead);
  if (a.protocol == "labosat-v1") {
    if (pf.kind != PlanKind::kLabosat)
      throw host::InputError(
          a.plan +
          ": --protocol labosat-v1 sends labosat-v1 plans only (lazo plan --format labosat-v1)");
    // The upload sets the board clock from this host; labosat-v1 reports no position (az 0
    // assumed).
    check_pass_timing(a.plan, pf.pass_start, pf.pass_end, Instant{host::host_utc_us()},
                      kDefaultLeadS, board_ready_s(pf, LinkBoardStatus{}), a.force);
    const auto t = open_link(a.link);
    Progress bar("upload", pf.words.size());
    std::size_t shown = 0;
    host::labosat_upload(*t, pf.labosat, pf.words, {}, [&](std::size_t done, std::size_t) {
      bar.add(done - shown);
      shown = done;
    });
    bar.finish();
    std::printf("stored      labosat-v1, %u words, reference %s (board clock set from this host)\n",
                pf.labosat.word_count, cli::shown(pf.pass_start, 0).c_str());
    std::printf("energy      motors on %.0f s, %.0f mAh at %d x %.1f A\n", e.motor_on_s,
                e.charge_mah, kMotorCount, kMotorCurrentA);
    check_battery(e.charge_mah, a.battery_mah);
    return 0;
  }
  const auto t = open_link(a.link);
  host::BoardSession s(*t);
  const LinkHello h = hello_and_print(s);
  if (pf.kind == PlanKind::kLabosat && (h.capabilities & kCapLabosatPlan) == 0)
    throw host::RuntimeError("the board does not take labosat-v1 plans over the lazo protocol");
  if (pf.bytes.size() > h.storage_bytes)
    throw host::InputError(fmt::format("{}: {} bytes, the board stores at most {}", a.plan,
                                       pf.bytes.size(), h.storage_bytes));
  if (!a.no_sync) print_clock_sync(s.sync_clock());
  if (a.lead_s != 0) s.set_lead(a.lead_s);
  const LinkBoardStatus before = s.status();
  if (before.clock_valid == 0) {
    const std::string why =
        "the board clock is not set, so it cannot arm the pass: leave out --no-time-sync (or run "
        "lazo board sync)";
    if (!a.force)
      throw host::InputError(
          fmt::format("{}: {}, or give --force to store it anyway", a.plan, why));
    std::fprintf(stderr, "lazo: warning (--force): %s\n", why.c_str());
  } else {
    check_pass_timing(a.plan, pf.pass_start, pf.pass_end, Instant{before.clock_utc_us},
                      a.lead_s != 0 ? a.lead_s : before.lead_s, board_ready_s(pf, before), a.force);
  }
  Progress bar("upload", pf.bytes.size());
  std::size_t shown = 0;
  const host::UploadResult r = s.upload(pf.bytes, pf.kind, [&](std::size_t done, std::size_t) {
    if (done > shown) bar.add(done - shown);
    shown = done;
  });
  bar.finish();
  if (r.resumed_at > 0)
    std::printf("resumed     at byte %u of %zu\n", r.resumed_at, pf.bytes.size());
  std::printf(
      "stored      plan %08X (%s, %zu bytes), slot sequence %u; %u retransmissions, %u NAKs\n",
      r.plan_id, pf.kind == PlanKind::kNative ? "lazo native" : "labosat-v1", pf.bytes.size(),
      r.seq, r.retransmissions, r.naks);
  const LinkBoardStatus st = s.status();
  std::printf("pass        %s .. %s; board %s, alarm %s\n", cli::shown(pf.pass_start, 3).c_str(),
              cli::shown(pf.pass_end, 3).c_str(), state_name(st.state),
              st.alarm_utc_us != 0 ? cli::shown(Instant{st.alarm_utc_us}, 0).c_str() : "none");
  std::printf("energy      motors on %.0f s, %.0f mAh at %d x %.1f A\n", st.motor_on_ms * 1e-3,
              st.motor_on_ms * 1e-3 / 3600.0 * kMotorCount * kMotorCurrentA * 1000.0, kMotorCount,
              kMotorCurrentA);
  check_battery(st.motor_on_ms * 1e-3 / 3600.0 * kMotorCount * kMotorCurrentA * 1000.0,
                a.battery_mah);
  // Stored but not going to run (a clock the board reads differently, a refusal): never a quiet 0.
  if (!a.force && (st.state == 0 || st.state == 6))
    throw host::RuntimeError(
        fmt::format("the board stored the plan but will not run it: state {}, last error {}",
                    state_name(st.state), error_name(st.last_error)));
  return 0;
}

// ---- board ------------------------------------------------------------------------------------

struct BoardArgs {
  std::string action;
  LinkArgs link;
  std::string format = "table";
  double battery_mah = 0;
  bool watch = false;
  int count = 0;  // --watch: this many lines, then exit (0: until Ctrl-C)
  double interval_s = 1.0;
};

volatile std::sig_atomic_t g_watch_stop = 0;
void on_watch_signal(int) { g_watch_stop = 1; }

// The board clock against this host's, as a person reads it (STATUS is taken between t0 and t1).
std::string clock_text(const LinkBoardStatus& st, double offset_ms) {
  if (st.clock_valid == 0) return "board clock not set";
  if (std::fabs(offset_ms) < 0.05) return "board clock within 0.1 ms of this host";
  return fmt::format("board clock {} {} this host", human_span(offset_ms * 1e-3),
                     offset_ms < 0 ? "behind" : "ahead of");
}
std::optional<double> udeg(std::int32_t v) {
  if (v == kLinkNoAngle) return std::nullopt;
  return v * 1e-6;
}

// One STATUS as the --watch line: time, state, position (deg and microsteps), target when tracking.
std::string watch_line(const LinkBoardStatus& st, const std::optional<LinkMotionStatus>& m,
                       double offset_ms) {
  std::string line = fmt::format("{} {:<9}", shown(Instant{st.clock_utc_us}, 3).substr(11),
                                 state_name(st.state));
  for (int i = 0; i < 2; ++i) {
    const char* name = i == 0 ? "az" : "el";
    if (m)
      line += fmt::format("  {} {:8.3f} deg ({})", name, m->position_udeg[i] * 1e-6,
                          st.position_usteps[i]);
    else line += fmt::format("  {} ({} usteps)", name, st.position_usteps[i]);
  }
  if (m && udeg(m->target_udeg[0]) && udeg(m->target_udeg[1]))
    line += fmt::format("  target {:8.3f} {:7.3f}  error {:+.3f} {:+.3f} deg",
                        *udeg(m->target_udeg[0]), *udeg(m->target_udeg[1]),
                        m->position_udeg[0] * 1e-6 - *udeg(m->target_udeg[0]),
                        m->position_udeg[1] * 1e-6 - *udeg(m->target_udeg[1]));
  line += "  " + clock_text(st, offset_ms);
  return line;
}

nlohmann::ordered_json motion_json(const std::optional<LinkMotionStatus>& m) {
  if (!m) return nullptr;
  const auto pair = [](const std::int32_t(&v)[2]) {
    return udeg(v[0]) && udeg(v[1]) ? nlohmann::ordered_json{*udeg(v[0]), *udeg(v[1])}
                                    : nlohmann::ordered_json(nullptr);
  };
  return nlohmann::ordered_json{{"position_deg", pair(m->position_udeg)},
                                {"target_deg", pair(m->target_udeg)}};
}

// The STATUS of the board and its clock's offset from this host (the middle of the exchange), ms.
LinkBoardStatus take_status(host::BoardSession& s, double* offset_ms) {
  const std::int64_t t0 = host::host_utc_us();
  const LinkBoardStatus st = s.status();
  const std::int64_t t1 = host::host_utc_us();
  *offset_ms = static_cast<double>(st.clock_utc_us - (t0 + t1) / 2) * 1e-3;
  return st;
}

// lazo board sync.
void board_sync(const BoardArgs& a, host::BoardSession& s) {
  const host::ClockSync c = s.sync_clock(8, 500, true);
  if (a.format == "json") {
    nlohmann::ordered_json j;
    j["offset_before_ms"] = static_cast<double>(c.offset_before_us) * 1e-3;
    j["offset_after_ms"] = static_cast<double>(c.offset_after_us) * 1e-3;
    j["rtt_ms"] = static_cast<double>(c.rtt_us) * 1e-3;
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    print_clock_sync(c);
  }
}

// lazo board status --watch.
void board_watch(const BoardArgs& a, host::BoardSession& s) {
  // A live line: one STATUS every --interval-s until Ctrl-C (or --count lines). On a terminal
  // the line is rewritten in place; otherwise (a pipe, a log) one line per status.
  struct sigaction sa {};
  sa.sa_handler = on_watch_signal;
  sigemptyset(&sa.sa_mask);
  struct sigaction old_int {
  }, old_term{};
  sigaction(SIGINT, &sa, &old_int);
  sigaction(SIGTERM, &sa, &old_term);
  const bool tty = ::isatty(STDOUT_FILENO) != 0 && a.format != "json";
  auto next = std::chrono::steady_clock::now();
  const auto interval = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(a.interval_s));
  for (int n = 0; !g_watch_stop && (a.count == 0 || n < a.count); ++n) {
    if (n > 0) {
      next += interval;
      while (!g_watch_stop && std::chrono::steady_clock::now() < next)
        std::this_thread::sleep_for(std::min<std::chrono::steady_clock::duration>(
            next - std::chrono::steady_clock::now(), std::chrono::milliseconds(50)));
      if (g_watch_stop) break;
    }
    double offset_ms = 0;
    const LinkBoardStatus st = take_status(s, &offset_ms);
    if (a.format == "json") {
      nlohmann::ordered_json j;
      j["clock_utc"] = iso(Instant{st.clock_utc_us}, 3);
      j["clock_offset_ms"] = st.clock_valid != 0 ? nlohmann::ordered_json(offset_ms)
                                                 : nlohmann::ordered_json(nullptr);
      j["state"] = state_name(st.state);
      j["position_usteps"] = {st.position_usteps[0], st.position_usteps[1]};
      const nlohmann::ordered_json mj = motion_json(s.last_motion_status());
      j["position_deg"] = mj.is_null() ? nlohmann::ordered_json(nullptr) : mj["position_deg"];
      j["target_deg"] = mj.is_null() ? nlohmann::ordered_json(nullptr) : mj["target_deg"];
      std::printf("%s\n", j.dump().c_str());
    } else if (tty) {
      std::printf("\r%s\x1b[K", watch_line(st, s.last_motion_status(), offset_ms).c_str());
    } else {
      std::printf("%s\n", watch_line(st, s.last_motion_status(), offset_ms).c_str());
    }
    std::fflush(stdout);
  }
  if (tty) std::printf("\n");
  sigaction(SIGINT, &old_int, nullptr);
  sigaction(SIGTERM, &old_term, nullptr);
}

// The charge a stored pass needs: the motors' on time at the board's current, mAh.
double charge_mah(const LinkBoardStatus& st) {
  return st.motor_on_ms * 1e-3 / 3600.0 * kMotorCount * kMotorCurrentA * 1000.0;
}

void board_status_json(host::BoardSession& s, const LinkHello& h, const LinkBoardStatus& st,
                       double offset_ms) {
  nlohmann::ordered_json j;
  j["board_id"] = fmt::format("{:08X}", st.board_id);
  j["firmware"] = fw_version(st.firmware_version);
  j["protocol"] = h.protocol_version;
  j["storage_bytes"] = st.storage_bytes;
  j["clock_utc"] = iso(Instant{st.clock_utc_us}, 3);
  j["clock_valid"] = st.clock_valid != 0;
  j["clock_offset_ms"] = st.clock_valid != 0 ? nlohmann::ordered_json(offset_ms)
                                             : nlohmann::ordered_json(nullptr);
  j["state"] = state_name(st.state);
  j["last_error"] = error_name(st.last_error);
  j["plan"] =
      st.plan_kind != 0
          ? nlohmann::ordered_json{{"kind", st.plan_kind == 1   ? "lazo"
                                            : st.plan_kind == 3 ? "elements"
                                                                : "labosat-v1"},
                                   {"id", fmt::format("{:08X}", st.plan_id)},
                                   {"seq", st.plan_seq},
                                   {"pass_start_utc", iso(Instant{st.pass_start_utc_us}, 3)},
                                   {"pass_end_utc", iso(Instant{st.pass_end_utc_us}, 3)}}
          : nlohmann::ordered_json(nullptr);
  j["alarm_utc"] = st.alarm_utc_us != 0 ? nlohmann::ordered_json(iso(Instant{st.alarm_utc_us}, 0))
                                        : nlohmann::ordered_json(nullptr);
  j["lead_s"] = st.lead_s;
  j["motor_on_s"] = st.motor_on_ms * 1e-3;
  j["charge_mah"] = charge_mah(st);
  j["position_usteps"] = {st.position_usteps[0], st.position_usteps[1]};
  const nlohmann::ordered_json mj = motion_json(s.last_motion_status());
  j["position_deg"] = mj.is_null() ? nlohmann::ordered_json(nullptr) : mj["position_deg"];
  j["target_deg"] = mj.is_null() ? nlohmann::ordered_json(nullptr) : mj["target_deg"];
  j["gps"] = gps_json(s.last_gps_status());
  std::printf("%s\n", j.dump(2).c_str());
}

void board_status_text(host::BoardSession& s, const LinkHello& h, const LinkBoardStatus& st,
                       double offset_ms) {
  const std::optional<LinkMotionStatus>& motion = s.last_motion_status();
  const double on_s = st.motor_on_ms * 1e-3;
  const double mah = charge_mah(st);
  const bool plan = st.plan_kind != 0;
  std::printf("board       id %08X, firmware %s, protocol %u, storage %u bytes per slot\n",
              st.board_id, fw_version(st.firmware_version).c_str(), h.protocol_version,
              st.storage_bytes);
  if (st.clock_valid != 0)
    std::printf("clock       %s, %s\n", shown(Instant{st.clock_utc_us}, 3).c_str(),
                clock_text(st, offset_ms).c_str());
  else
    std::printf(
        "clock       board clock not set (lazo board sync, or an upload without --no-time-sync, "
        "sets it)\n");
  std::printf("state       %s, last error %s\n", state_name(st.state), error_name(st.last_error));
  if (plan) {
    std::printf("plan        %08X (%s), sequence %u, pass %s .. %s\n", st.plan_id,
                st.plan_kind == 1   ? "lazo native"
                : st.plan_kind == 3 ? "planned on the board from elements"
                                    : "labosat-v1",
                st.plan_seq, shown(Instant{st.pass_start_utc_us}, 3).c_str(),
                shown(Instant{st.pass_end_utc_us}, 3).c_str());
    std::printf("alarm       %s (lead %u s)\n",
                st.alarm_utc_us != 0 ? shown(Instant{st.alarm_utc_us}, 0).c_str() : "none",
                st.lead_s);
    std::printf("energy      motors on %.0f s, %.0f mAh at %d x %.1f A\n", on_s, mah, kMotorCount,
                kMotorCurrentA);
  } else {
    std::printf("plan        none\n");
  }
  if (motion) {
    std::printf("position    az %.3f deg (%d microsteps), el %.3f deg (%d microsteps)\n",
                motion->position_udeg[0] * 1e-6, st.position_usteps[0],
                motion->position_udeg[1] * 1e-6, st.position_usteps[1]);
    if (udeg(motion->target_udeg[0]) && udeg(motion->target_udeg[1]))
      std::printf(
          "target      az %.3f deg, el %.3f deg (the plan now); actual - target %+.3f, %+.3f deg\n",
          *udeg(motion->target_udeg[0]), *udeg(motion->target_udeg[1]),
          motion->position_udeg[0] * 1e-6 - *udeg(motion->target_udeg[0]),
          motion->position_udeg[1] * 1e-6 - *udeg(motion->target_udeg[1]));
  } else {
    std::printf("position    %d, %d microsteps (the board does not report degrees)\n",
                st.position_usteps[0], st.position_usteps[1]);
  }
  print_gps(s.last_gps_status());
}

int run_board(const BoardArgs& a) {
  if (a.action != "status" && a.watch)
    throw host::InputError("--watch goes with lazo board status");
  const auto t = open_link(a.link);
  host::BoardSession s(*t);
  const LinkHello h = s.hello();
  if (a.action == "sync") {
    board_sync(a, s);
    return 0;
  }
  if (a.action == "abort" || a.action == "park" || a.action == "start") {
    const LinkType type = a.action == "abort"  ? LinkType::kAbort
                          : a.action == "park" ? LinkType::kPark
                                               : LinkType::kStart;
    s.request_ok(type, {});
    std::printf("%s: ok\n", a.action.c_str());
    return 0;
  }
  if (a.watch) {
    board_watch(a, s);
    return 0;
  }
  double offset_ms = 0;
  const LinkBoardStatus st = take_status(s, &offset_ms);
  if (a.format == "json") board_status_json(s, h, st, offset_ms);
  else board_status_text(s, h, st, offset_ms);
  if (st.plan_kind != 0) check_battery(charge_mah(st), a.battery_mah);
  return 0;
}

}  // namespace

Command add_upload(CLI::App& app) {
  auto args = std::make_shared<UploadArgs>();
  CLI::App* sub = app.add_subcommand(
      "upload", "Send a plan to the tracker board (lazo native protocol or labosat-v1)");
  sub->add_option("plan", args->plan,
                  "Plan file (lazo native or labosat-v1, from lazo plan); or --elements");
  sub->add_option("--elements", args->elements,
                  "Elements mode: TLE/OMM file; the board plans the next pass itself");
  sub->add_option("--sat", args->sat,
                  "Elements mode: satellite (name, catalog number or COSPAR id; default: "
                  "[defaults] satellites when it lists one)")
      ->multi_option_policy(CLI::MultiOptionPolicy::Join);
  sub->add_option("--mount", args->mount, "Elements mode: mount name or TOML file");
  add_number(sub, "--min-el", args->min_el_deg,
             "Elements mode: pass threshold and minimum emission elevation, deg (default 0)",
             Range{-5, 90, false, true, "", "{0}: {2} .. {3} deg"});
  add_number(sub, "--sun-exclusion-deg", args->sun_exclusion_deg,
             "Elements mode: Sun cone half-angle, deg (default 30; 0 disables)",
             Range{0, 90, false, false, "", "{0}: {1} is outside {2} .. {3} deg"});
  // The observer options of lazo plan, optional here (only elements mode needs a station).
  sub->add_option("--station", args->observer.station,
                  "Elements mode: LAT,LON[,ALT_M] or a station name from the config");
  sub->add_option("--config", args->observer.config,
                  "Elements mode: TOML config (default $XDG_CONFIG_HOME/lazo/lazo.toml)");
  auto* dut1 = sub->add_option("--dut1", args->observer.dut1_s,
                               "Elements mode: UT1-UTC in seconds (|dUT1| < 0.9 s)");
  auto* eop = sub->add_option("--eop", args->observer.eop,
                              "Elements mode: IERS finals2000A file for UT1-UTC");
  dut1->excludes(eop);
  sub->add_option("--refraction", args->observer.refraction,
                  "Elements mode: none, standard, station or P_HPA,T_C");
  sub->add_flag("--allow-old-elements", args->observer.allow_old_elements,
                "Elements mode: send elements past the age limit");
  // Elements mode (--elements given) takes --station, --sat and --min-el from [defaults].
  need_option(sub, "--station");
  satellite_defaults(sub, SatCount::kOne, true);
  defaults_when(sub, [args] { return !args->elements.empty(); });
  add_link_options(sub, args->link);
  sub->add_option("--protocol", args->protocol,
                  "lazo (default) or labosat-v1 (the reference design's upload)")
      ->check(CLI::IsMember({"lazo", "labosat-v1"}));
  sub->add_flag("--no-time-sync", args->no_sync,
                "lazo protocol: do not set the board clock from this host");
  add_number(sub, "--lead-s", args->lead_s,
             "lazo protocol: wake-up lead before the pass, s (board default 60)",
             Range{5, 3600, false, false, "", "{0}: {2} .. {3} s", true});
  add_number(sub, "--battery-mah", args->battery_mah,
             "Warn when the pass needs more charge than this", kCapacityRange);
  sub->add_flag("--force", args->force,
                "Store a plan whose pass is over or cannot be reached in time (refused otherwise)");
  sub->add_flag("--strict", args->strict,
                "Refuse the whole element file when one set in it is malformed (default: skip it "
                "with a warning)");
  return {sub, [args] { return run_upload(*args); }};
}

Command add_board(CLI::App& app) {
  auto args = std::make_shared<BoardArgs>();
  CLI::App* sub = app.add_subcommand(
      "board", "Talk to the tracker board: status, sync (clock), start, abort, park");
  sub->add_option("action", args->action, "status, sync, start, abort or park")
      ->required()
      ->check(CLI::IsMember({"status", "sync", "start", "abort", "park"}));
  add_link_options(sub, args->link);
  sub->add_option("--format", args->format, "table or json")
      ->check(CLI::IsMember({"table", "json"}));
  add_number(sub, "--battery-mah", args->battery_mah,
             "Warn when the stored pass needs more charge than this", kCapacityRange);
  sub->add_flag("--watch", args->watch,
                "status: a live line, one status every --interval-s until Ctrl-C");
  add_number(sub, "--count", args->count,
             "--watch: stop after this many lines (default: until Ctrl-C)",
             Range{0, kInfinity, false, false, "", "{0}: {1} is not >= 0"});
  add_number(sub, "--interval-s", args->interval_s, "--watch: seconds between lines (default 1)",
             Range{0.05, 3600});
  return {sub, [args] { return run_board(*args); }};
}

}  // namespace lazo::cli
