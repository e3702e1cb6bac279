// lazo_numerics: one program, built for the host and for Cortex-M3 (run on qemu-system-arm
// with semihosting), whose outputs tests/qemu/compare.cpp compares. Every double is written
// exactly (its IEEE-754 bits), so the comparison sees the real difference between the two
// builds (soft-float + newlib libm against x86-64 + glibc libm).
//
//   lazo_numerics sgp4  SGP4-VER.TLE OUT   Vallado's verification cases, run like his
//                                          driver (epoch, then start..stop by step, stopping at
//                                          the first error): status, r (km), v (km/s)
//   lazo_numerics azel  TLE_FILE OUT       the ISS reference pass over San Martin (first set of
//                                          the file): az, el (deg), range (km) every second,
//                                          2022-08-22T19:39:00Z .. 19:51:00Z, dUT1 -0.0214 s
//   lazo_numerics onboard TLE_FILE OUT     on-board planning (onboard.hpp) of the reference pass
//                                          from 2022-08-22T19:20:00Z (unsam, labosat, 1 Hz, 5 deg,
//                                          standard refraction), the inputs through the element /
//                                          station / mount records: pass instants, every keyframe,
//                                          windows and the plan bytes (all exact)
//   lazo_numerics exec  PLAN OUT           the executor on a lazo native plan: every step event
//                                          (clock us, axis, direction) and the final status
//   lazo_numerics count TLE_FILE OUT       instructions per SGP4 propagation and per az/el
//                                          sample (only where the back end counts them)
//   lazo_numerics profile TLE_FILE OUT     20 near-earth propagations and nothing else, for an
//                                          instruction trace (scripts/qemu-profile-sgp4)
//   lazo_numerics exit  N                  exits with status N (the exit-status check)
//
// Freestanding like core: no heap, no exceptions, static buffers.
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "io.hpp"
#include "lazo/base/text.hpp"
#include "lazo/elements/tle.hpp"
#include "lazo/executor/executor.hpp"
#include "lazo/mount/mount.hpp"
#include "lazo/onboard/onboard.hpp"
#include "lazo/sgp4/sgp4.hpp"
#include "lazo/sky/frames.hpp"
#include "lazo/time/instant.hpp"
#include "lazo/wire/element_record.hpp"
#include "lazo/wire/plan_format.hpp"

namespace {

using lazo::qemu::Output;
namespace sgp4 = lazo::sgp4;

constexpr std::size_t kFileCap = 64 * 1024;
std::uint8_t g_file[kFileCap];
constexpr std::size_t kKeyframeCap = 4096;
lazo::Keyframe g_keyframes[kKeyframeCap];
lazo::EmissionWindow g_windows[64];
lazo::Executor g_exec;
constexpr std::size_t kPlanCap = 32 * 1024;
std::uint8_t g_plan[kPlanCap];
lazo::qemu::Output g_out;

int fail(const char* what) {
  lazo::qemu::log("lazo_numerics: ");
  lazo::qemu::log(what);
  lazo::qemu::log("\n");
  return 1;
}

bool load(const char* path, std::size_t* size) {
  return lazo::qemu::read_file(path, g_file, kFileCap, size);
}

// Next line of text[pos, size): [begin, begin + len), without the line end.
bool next_line(const char* text, std::size_t size, std::size_t* pos, const char** begin,
               std::size_t* len) {
  if (*pos >= size) return false;
  const std::size_t start = *pos;
  std::size_t end = start;
  while (end < size && text[end] != '\n') ++end;
  *begin = text + start;
  *len = end - start;
  if (*len > 0 && (*begin)[*len - 1] == '\r') --*len;
  *pos = end + 1;
  return true;
}

// The three blank-separated numbers after column 69 of a SGP4-VER.TLE line 2.
bool parse_range(const char* s, std::size_t n, double* v) {
  std::size_t i = 0;
  for (int k = 0; k < 3; ++k) {
    while (i < n && s[i] == ' ') ++i;
    const std::size_t b = i;
    while (i < n && s[i] != ' ') ++i;
    if (i == b) return false;
    const auto got = lazo::parse_decimal(s + b, i - b, 0);
    if (!got) return false;
    v[k] = *got;
  }
  return true;
}

void put_state(Output& o, double t_min, sgp4::Status st, const sgp4::StateTeme& s) {
  o.put("sv ");
  o.put_double(t_min);
  o.put(' ');
  o.put_uint(static_cast<std::uint8_t>(st));
  for (double r : s.r_km) {
    o.put(' ');
    o.put_double(r);
  }
  for (double v : s.v_km_s) {
    o.put(' ');
    o.put_double(v);
  }
  o.put('\n');
}

int run_sgp4(const char* path, Output& o) {
  std::size_t size = 0;
  if (!load(path, &size)) return fail("cannot read the verification TLE file");
  const char* text = reinterpret_cast<const char*>(g_file);
  std::size_t pos = 0;
  const char* l1 = nullptr;
  std::size_t n1 = 0;
  int cases = 0;
  while (next_line(text, size, &pos, &l1, &n1)) {
    if (n1 == 0 || l1[0] != '1') continue;
    const char* l2 = nullptr;
    std::size_t n2 = 0;
    if (!next_line(text, size, &pos, &l2, &n2) || n2 < 69 || l2[0] != '2') {
      return fail("line 2 missing after a line 1");
    }
    double range[3] = {};
    if (!parse_range(l2 + 69, n2 - 69, range)) return fail("bad start/stop/step");
    lazo::TleOptions opt;
    opt.verify_checksum = false;
    opt.allow_trailing_text = true;
    const auto el = lazo::parse_tle(l1, n1, l2, n2, opt);
    if (!el) return fail("parse_tle failed");
    o.put("sat ");
    o.put_uint(el->norad_id);
    o.put('\n');
    const auto prop = sgp4::Propagator::create(*el, sgp4::OpsMode::kImproved);
    if (!prop) {
      o.put("init ");
      o.put_uint(static_cast<std::uint8_t>(prop.error().code));
      o.put('\n');
      continue;
    }
    ++cases;
    sgp4::ResonanceState cache{};
    // A failed propagation still has a state to print: the decayed one, or NaNs.
    const auto state_of = [](const auto& r) { return r ? *r : r.error().state; };
    const auto status_of = [](const auto& r) { return r ? sgp4::Status::kOk : r.error().code; };
    auto r = prop->propagate(0.0, &cache);
    sgp4::Status st = status_of(r);
    put_state(o, 0.0, st, state_of(r));
    double t = range[0];
    if (t > 1.0e-8 || t < -1.0e-8) t -= range[2];
    while (t < range[1] && st == sgp4::Status::kOk) {
      t += range[2];
      if (t > range[1]) t = range[1];
      r = prop->propagate(t, &cache);
      st = status_of(r);
      put_state(o, t, st, state_of(r));
    }
  }
  return cases > 0 ? 0 : fail("no verification case found");
}

bool first_element_set(const char* path, lazo::ElementSet* out) {
  std::size_t size = 0;
  if (!load(path, &size)) return false;
  lazo::TleReader reader(reinterpret_cast<const char*>(g_file), size);
  const auto first = reader.next();
  if (!first) return false;
  *out = *first;
  return true;
}

// The reference pass of docs/error-budget.md.
constexpr lazo::Geodetic kStation{-34.587353, -58.520116, 25.0};
constexpr double kDut1S = -0.0214;
constexpr std::int64_t kPassFromUnixS = 1661197140;  // 2022-08-22T19:39:00Z
constexpr std::int64_t kPassToUnixS = 1661197860;    // 2022-08-22T19:51:00Z

int run_azel(const char* path, Output& o) {
  lazo::ElementSet el{};
  if (!first_element_set(path, &el)) return fail("cannot read an element set");
  const auto prop = sgp4::Propagator::create(el);
  if (!prop) return fail("propagator init failed");
  const auto station = lazo::make_station_frame(kStation);
  if (!station) return fail("bad station");
  for (std::int64_t ts = kPassFromUnixS; ts <= kPassToUnixS; ++ts) {
    const lazo::Instant t = lazo::Instant::from_unix_s(ts);
    const auto s = prop->propagate_at(t);
    if (!s) return fail("propagation failed on the pass");
    const lazo::EarthRotation rot = lazo::earth_rotation_at(t, kDut1S);
    const lazo::AzEl ae = lazo::az_el(*station, rot, lazo::vec3_from(s->r_km));
    o.put("ae ");
    o.put_int(ts);
    o.put(' ');
    o.put_double(ae.az_deg);
    o.put(' ');
    o.put_double(ae.el_geometric_deg);
    o.put(' ');
    o.put_double(ae.range_km);
    o.put('\n');
  }
  return 0;
}

// The on-board planner's inputs as the board receives them: element, station and mount records
// encoded and decoded (so the records' code runs on the target too).
struct OnboardInputs {
  lazo::ElementSet elements;
  lazo::StationRecord station;
  lazo::MountConfig mount;
};
bool onboard_inputs(const char* path, OnboardInputs* in) {
  lazo::ElementSet el{};
  if (!first_element_set(path, &el)) return false;
  lazo::StationRecord st{};
  st.station = kStation;
  st.dut1_s = kDut1S;
  st.refraction = lazo::refraction_standard();
  st.min_elevation_deg = 5.0;
  st.sun_exclusion_deg = 30.0;
  std::uint8_t rec[lazo::kMountRecordBytes];
  if (!lazo::encode_element_record(el, rec, sizeof rec) ||
      !lazo::decode_element_record(rec, sizeof rec, &in->elements)) {
    return false;
  }
  if (!lazo::encode_station_record(st, rec, sizeof rec) ||
      !lazo::decode_station_record(rec, sizeof rec, &in->station)) {
    return false;
  }
  return lazo::encode_mount_record(lazo::reference_mount_config(), rec, sizeof rec) &&
         lazo::decode_mount_record(rec, sizeof rec, &in->mount);
}
constexpr std::int64_t kOnboardNowUnixS = 1661196000;  // 2022-08-22T19:20:00Z

lazo::Result<lazo::OnboardResult, lazo::OnboardError> plan_reference(const OnboardInputs& in) {
  const lazo::OnboardBuffers b{g_keyframes, kKeyframeCap,
                               g_windows,   sizeof g_windows / sizeof g_windows[0],
                               g_plan,      kPlanCap};
  return lazo::plan_onboard(in.elements, in.station, in.mount,
                            lazo::Instant::from_unix_s(kOnboardNowUnixS), lazo::OnboardSettings{},
                            b);
}

int run_onboard(const char* path, Output& o) {
  OnboardInputs in{};
  if (!onboard_inputs(path, &in)) return fail("cannot build the on-board inputs");
  const auto r = plan_reference(in);
  if (!r) return fail("plan_onboard failed");
  o.put("pass ");
  o.put_int(r->pass.aos.utc_us);
  o.put(' ');
  o.put_int(r->pass.tca.utc_us);
  o.put(' ');
  o.put_int(r->pass.los.utc_us);
  o.put(' ');
  o.put_uint(r->evaluations);
  o.put('\n');
  for (std::size_t k = 0; k < r->keyframe_count; ++k) {
    const lazo::Keyframe& f = g_keyframes[k];
    o.put("kf ");
    o.put_int(f.t_us);
    for (int a = 0; a < 2; ++a) {
      o.put(' ');
      o.put_double(f.pos_usteps[a]);  // sub-microstep since plan format v2
    }
    for (int a = 0; a < 2; ++a) {
      std::uint32_t bits = 0;
      std::memcpy(&bits, &f.rate_usteps_s[a], sizeof bits);
      o.put(' ');
      o.put_uint(bits);
    }
    o.put('\n');
  }
  for (std::size_t w = 0; w < r->window_count; ++w) {
    o.put("win ");
    o.put_int(g_windows[w].start_us);
    o.put(' ');
    o.put_int(g_windows[w].end_us);
    o.put('\n');
  }
  static const char kHex[] = "0123456789abcdef";
  for (std::size_t i = 0; i < r->plan_bytes; i += 32) {
    o.put("pb ");
    o.put_uint(i);
    o.put(' ');
    for (std::size_t j = i; j < i + 32 && j < r->plan_bytes; ++j) {
      o.put(kHex[g_plan[j] >> 4]);
      o.put(kHex[g_plan[j] & 15]);
    }
    o.put('\n');
  }
  return 0;
}

int run_exec(const char* path, Output& o) {
  std::size_t size = 0;
  if (!load(path, &size)) return fail("cannot read the plan");
  const auto plan = lazo::decode_plan(g_file, size, g_keyframes, kKeyframeCap, g_windows,
                                      sizeof g_windows / sizeof g_windows[0]);
  if (!plan) return fail("decode_plan failed");
  const std::int32_t start[2] = {0, 0};
  const std::int64_t start_t_us = plan->keyframes[0].t_us - 60'000'000;
  const auto r = g_exec.reset(*plan, start, start_t_us);
  if (!r) return fail("executor reset failed");
  lazo::StepEvent ev[256];
  std::int64_t until = start_t_us;
  std::uint64_t events = 0;
  while (!g_exec.done()) {
    until += 100'000;
    std::size_t n = 0;
    while ((n = g_exec.run_until(until, ev, 256)) > 0) {
      for (std::size_t k = 0; k < n; ++k) {
        o.put("ev ");
        o.put_int(ev[k].t_us);
        o.put(' ');
        o.put_uint(ev[k].axis);
        o.put(' ');
        o.put_int(ev[k].dir);
        o.put('\n');
      }
      events += n;
    }
    if (until > g_exec.end_time_us() + 1'000'000) return fail("executor did not finish");
  }
  const lazo::ExecutorStatus& st = g_exec.status();
  for (int a = 0; a < 2; ++a) {
    o.put("axis ");
    o.put_int(a);
    o.put(' ');
    o.put_int(st.axis[a].position_usteps);
    o.put(' ');
    o.put_uint(st.axis[a].steps);
    o.put(' ');
    o.put_uint(st.axis[a].delayed_steps);
    o.put(' ');
    o.put_uint(st.axis[a].lag_ticks);
    o.put(' ');
    o.put_double(st.axis[a].max_lag_usteps);
    o.put('\n');
  }
  o.put("events ");
  o.put_uint(events);
  o.put('\n');
  return events > 0 ? 0 : fail("no step event");
}

// Instructions per call, averaged over n calls of f(k).
template <class F>
double per_call(int n, F&& f) {
  const std::uint64_t c0 = lazo::qemu::counter_now();
  for (int k = 0; k < n; ++k) f(k);
  const std::uint64_t c1 = lazo::qemu::counter_now();
  return static_cast<double>(c1 - c0) * lazo::qemu::counter_instructions_per_tick() / n;
}

void put_count(Output& o, const char* what, double v) {
  o.put(what);
  o.put(' ');
  o.put_uint(static_cast<std::uint64_t>(v + 0.5));
  o.put('\n');
  lazo::qemu::log(what);
  lazo::qemu::log(" ");
  char buf[24];
  lazo::TextWriter w(buf, sizeof buf);
  w.put_uint(static_cast<std::uint64_t>(v + 0.5));
  lazo::qemu::log(buf);
  lazo::qemu::log("\n");
}

volatile double g_sink = 0;

int run_count(const char* path, Output& o) {
  if (!lazo::qemu::counter_available()) return fail("no instruction counter in this build");
  lazo::ElementSet el{};
  if (!first_element_set(path, &el)) return fail("cannot read an element set");
  const auto prop = sgp4::Propagator::create(el);
  if (!prop || prop->regime() != sgp4::Regime::kNearEarth) return fail("need a near-earth set");
  const auto station = lazo::make_station_frame(kStation);
  if (!station) return fail("bad station");
  constexpr int kN = 2000;
  // Times spread over a day and a half so that every branch of the Kepler solver is typical.
  const double per_prop = per_call(kN, [&](int k) {
    const auto s = prop->propagate(0.731 * k);
    g_sink = s ? s->r_km[0] : s.error().state.r_km[0];
  });
  const double per_create = per_call(200, [&](int) {
    const auto p = sgp4::Propagator::create(el);
    g_sink = p->period_min();
  });
  const lazo::Instant t0 = lazo::Instant::from_unix_s(kPassFromUnixS);
  const double per_azel = per_call(kN, [&](int k) {
    const lazo::Instant t = t0 + static_cast<std::int64_t>(k) * 350'000;
    const auto s = prop->propagate_at(t);
    const lazo::EarthRotation rot = lazo::earth_rotation_at(t, kDut1S);
    const lazo::AzEl ae = lazo::az_el(*station, rot,
                                      lazo::vec3_from(s ? s->r_km : s.error().state.r_km));
    g_sink = ae.az_deg;
  });
  put_count(o, "instructions_per_tick_x1000", 1000.0 * lazo::qemu::counter_instructions_per_tick());
  put_count(o, "sgp4_propagate", per_prop);
  put_count(o, "sgp4_create", per_create);
  put_count(o, "sgp4_plus_frames_azel", per_azel);
  // On-board planning of the reference pass (search from 19:20Z + 1 Hz keyframes + windows +
  // encoding): one call.
  OnboardInputs in{};
  if (!onboard_inputs(path, &in)) return fail("cannot build the on-board inputs");
  std::uint32_t evaluations = 0;
  const std::uint32_t stack_before = lazo::qemu::stack_high_water_bytes();
  lazo::qemu::stack_repaint();
  const double per_plan = per_call(1, [&](int) {
    const auto r = plan_reference(in);
    evaluations = r ? r->evaluations : 0;
  });
  if (evaluations == 0) return fail("plan_onboard failed");
  put_count(o, "onboard_plan_pass", per_plan);
  put_count(o, "onboard_plan_pass_sgp4_calls", evaluations);
  // Stack from the top down to the deepest frame of plan_onboard (harness frames included).
  const std::uint32_t stack_onboard = lazo::qemu::stack_high_water_bytes();
  put_count(o, "onboard_plan_pass_stack_bytes", stack_onboard);
  // The whole program's deepest stack (harness + TLE parse + create + propagate + az/el +
  // on-board planning).
  put_count(o, "stack_high_water_bytes",
            stack_before > stack_onboard ? stack_before : stack_onboard);
  return 0;
}

// For an instruction trace: the first entry into Propagator::propagate starts the count, so
// nothing but these propagations (and the loop around them) runs after it.
int run_profile(const char* path, Output& o) {
  lazo::ElementSet el{};
  if (!first_element_set(path, &el)) return fail("cannot read an element set");
  const auto prop = sgp4::Propagator::create(el);
  if (!prop || prop->regime() != sgp4::Regime::kNearEarth) return fail("need a near-earth set");
  constexpr int kN = 20;
  for (int k = 0; k < kN; ++k) {
    const auto s = prop->propagate(0.731 * 100 * k);
    g_sink = s ? s->r_km[0] : s.error().state.r_km[0];
  }
  o.put("propagations ");
  o.put_uint(kN);
  o.put('\n');
  return 0;
}

}  // namespace

int lazo_numerics_main(int argc, char** argv) {
  if (argc >= 3 && std::strcmp(argv[1], "exit") == 0) {
    const auto v = lazo::parse_decimal(argv[2], std::strlen(argv[2]), 0);
    if (!v) return fail("bad N");
    return static_cast<int>(*v);
  }
  if (argc != 4)
    return fail("usage: lazo_numerics sgp4|azel|onboard|exec|count|profile IN OUT | exit N");
  if (!g_out.open(argv[3])) return fail("cannot open the output file");
  int rc = 2;
  if (std::strcmp(argv[1], "sgp4") == 0) {
    rc = run_sgp4(argv[2], g_out);
  } else if (std::strcmp(argv[1], "azel") == 0) {
    rc = run_azel(argv[2], g_out);
  } else if (std::strcmp(argv[1], "onboard") == 0) {
    rc = run_onboard(argv[2], g_out);
  } else if (std::strcmp(argv[1], "exec") == 0) {
    rc = run_exec(argv[2], g_out);
  } else if (std::strcmp(argv[1], "count") == 0) {
    rc = run_count(argv[2], g_out);
  } else if (std::strcmp(argv[1], "profile") == 0) {
    rc = run_profile(argv[2], g_out);
  } else {
    rc = fail("unknown mode");
  }
  if (!g_out.close() && rc == 0) rc = fail("output write failed");
  return rc;
}
