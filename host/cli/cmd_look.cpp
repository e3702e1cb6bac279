// lazo look --elements FILE --sat SEL --station S --from T --to T --step-ms N
//           [--refraction none|standard|station|P_HPA,T_C] [--dut1 S | --eop FILE] [--format
//           csv|json]
// Streams topocentric look angles. CSV columns exactly:
//   utc,unix_ms,az_deg,el_deg,range_km,range_rate_km_s
// el_deg is geometric unless --refraction asks for apparent (stderr says which).
#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cli.hpp"
#include "lazo/host/app/observer.hpp"
#include "lazo/host/app/satellite.hpp"
#include "lazo/host/io/decimal_format.hpp"
#include "lazo/host/io/elements_io.hpp"
#include "lazo/host/io/errors.hpp"
#include "lazo/sgp4/sgp4.hpp"
#include "options.hpp"

namespace lazo::cli {
namespace {

struct LookArgs {
  std::string elements;
  std::string sat;
  std::string from, to;
  std::int64_t step_ms = 0;
  std::string format = "csv";
  bool no_checksum = false;
  bool strict = false;
  ObserverArgs observer;
};

constexpr std::int64_t kChunkUs = 60 * kMicrosPerSecond;  // Earth orientation refreshed per minute

// The CSV rows of look, formatted straight into the writer's buffer (decimal_format.hpp: the
// same digits as fmt's "{:.6f}"). The time text is made once per second and its milliseconds
// patched per row.
class CsvRows {
 public:
  void write(host::FdWriter& out, Instant t, const LookAngles& la, double el) {
    // iso(t, 3): the text of t's whole second, then its milliseconds (truncated, as
    // format_iso8601 does) in the three digits before the 'Z'; unix_ms likewise.
    const std::int64_t us = t.utc_us;
    const std::int64_t second = us >= 0 ? us / 1'000'000 : -((-us + 999'999) / 1'000'000);
    if (!have_second || second != second_of_text) {
      second_len = format_iso8601(Instant{second * 1'000'000}, 3, second_text, sizeof second_text);
      unix_s_len = static_cast<std::size_t>(host::put_int(unix_s_text, second) - unix_s_text);
      second_of_text = second;
      have_second = true;
    }
    const auto ms = static_cast<unsigned>((us - second * 1'000'000) / 1000);
    second_text[second_len - 4] = static_cast<char>('0' + ms / 100);
    second_text[second_len - 3] = static_cast<char>('0' + (ms / 10) % 10);
    second_text[second_len - 2] = static_cast<char>('0' + ms % 10);
    char* p = out.reserve(second_len + 24 + 4 * host::kFixedMaxChars);
    std::memcpy(p, second_text, second_len);
    p += second_len;
    *p++ = ',';
    if (second > 0) {  // unix_ms = second * 1000 + ms: the second's digits, then ms in three
      std::memcpy(p, unix_s_text, unix_s_len);
      p += unix_s_len;
      std::memcpy(p, second_text + second_len - 4, 3);
      p += 3;
    } else {
      p = host::put_int(p, t.unix_ms_floor());
    }
    *p++ = ',';
    p = host::put_fixed(p, la.az_deg, 6);
    *p++ = ',';
    p = host::put_fixed(p, el, 6);
    *p++ = ',';
    p = host::put_fixed(p, la.range_km, 6);
    *p++ = ',';
    p = host::put_fixed(p, la.range_rate_km_s, 6);
    *p++ = '\n';
    out.commit(p);
  }

 private:
  char second_text[kIsoBufferSize];
  std::size_t second_len = 0;
  char unix_s_text[24];  // the whole second's unix_ms digits without the last three (second > 0)
  std::size_t unix_s_len = 0;
  std::int64_t second_of_text = 0;
  bool have_second = false;
};

int run(const LookArgs& a) {
  const Instant from = parse_time_arg("--from", a.from.empty() ? "now" : a.from);
  const Instant to = parse_time_arg("--to", a.to);
  if (to < from) throw host::InputError("--to is before --from");
  const Observer obs(a.observer);
  const Satellite sat = load_satellite(a.elements, a.sat, a.no_checksum, a.strict);
  const ElementSet& e = sat.elements;
  obs.check_elements(e, from, to);

  const bool apparent = obs.refraction().model != RefractionModel::kNone;
  std::fprintf(stderr, "lazo: %s (%u), elevation %s; %s\n", e.name, e.norad_id,
               apparent ? "APPARENT (refracted)" : "geometric (no refraction)",
               obs.ut1_note().c_str());

  const bool json = a.format == "json";
  // CSV: the rows are formatted straight into a large buffer (decimal_format.hpp: the same
  // digits as fmt's "{:.6f}") and written with write(2) in 1 MiB chunks; stdout's FILE is
  // not used. The time text is made once per second and its milliseconds patched per row.
  std::optional<host::FdWriter> out;
  if (json) {
    use_big_stdout_buffer();
    std::fputs("[", stdout);
  } else {
    std::fflush(stdout);
    out.emplace(1);
    static constexpr char kHeader[] = "utc,unix_ms,az_deg,el_deg,range_km,range_rate_km_s\n";
    char* p = out->reserve(sizeof kHeader);
    std::memcpy(p, kHeader, sizeof kHeader - 1);
    out->commit(p + sizeof kHeader - 1);
  }
  const std::int64_t step_us = a.step_ms * 1000;
  const std::int64_t n = (to - from) / step_us + 1;
  fmt::memory_buffer b;
  CsvRows rows;
  StationFrame frame{};
  SiderealClock clock{};
  // Per chunk (one Earth-orientation refresh): the chunk's states in one propagate_many call
  // (vector lanes, bit-identical to propagate() per sample), then the look angles row by row.
  const std::size_t per_chunk = static_cast<std::size_t>((kChunkUs + step_us - 1) /
                                                         step_us);  // >= 1
  std::vector<double> tsince(per_chunk), rx(per_chunk), ry(per_chunk), rz(per_chunk), vx(per_chunk),
      vy(per_chunk), vz(per_chunk);
  std::vector<sgp4::Status> status(per_chunk);
  std::int64_t chunk_first = 0;
  std::size_t chunk_len = 0;
  for (std::int64_t k = 0; k < n; ++k) {
    const Instant t = from + k * step_us;
    if (k == chunk_first + static_cast<std::int64_t>(chunk_len)) {
      frame = obs.frame_at(t);
      clock = sidereal_clock(t, obs.dut1_at(t));
      chunk_first = k;
      chunk_len = static_cast<std::size_t>(
          std::min<std::int64_t>(static_cast<std::int64_t>(per_chunk), n - k));
      for (std::size_t j = 0; j < chunk_len; ++j) {
        tsince[j] = minutes_since(e.epoch, t + static_cast<std::int64_t>(j) * step_us);
      }
      sat.prop.propagate_many(tsince.data(), chunk_len,
                              {rx.data(), ry.data(), rz.data(), vx.data(), vy.data(), vz.data()},
                              status.data());
    }
    const std::size_t j = static_cast<std::size_t>(k - chunk_first);
    const sgp4::Status st = status[j];
    if (st != sgp4::Status::kOk) {
      // The rows before it are out (JSON closed); the first failing instant to 1 ms between the
      // last good sample and this one; a runtime failure (exit 1).
      if (out) out->flush();
      if (json) std::fputs(k == 0 ? "]\n" : "\n]\n", stdout);
      throw_sgp4_failure(sat.prop, e, k == 0 ? t : t - step_us, t, st, "; no rows after it");
    }
    sgp4::StateTeme s{{rx[j], ry[j], rz[j]}, {vx[j], vy[j], vz[j]}};
    const StateVector sv{vec3_from(s.r_km), vec3_from(s.v_km_s)};
    const LookAngles la = look_angles(frame, earth_rotation(clock, t), sv);
    const double el = apparent ? apparent_from_geometric_deg(la.el_geometric_deg, obs.refraction())
                               : la.el_geometric_deg;
    if (json) {
      b.clear();
      fmt::format_to(std::back_inserter(b),
                     "{}\n{{\"utc\":\"{}\",\"unix_ms\":{},\"az_deg\":{:.6f},\"{}\":{:.6f},\"range_"
                     "km\":{:.6f},\"range_rate_km_s\":{:.6f}}}",
                     k == 0 ? "" : ",", iso(t, 3), t.unix_ms_floor(), la.az_deg,
                     apparent ? "el_apparent_deg" : "el_geometric_deg", el, la.range_km,
                     la.range_rate_km_s);
      if (std::fwrite(b.data(), 1, b.size(), stdout) != b.size())
        throw host::RuntimeError("cannot write to stdout");
      continue;
    }
    rows.write(*out, t, la, el);
  }
  if (out) out->flush();
  if (json) std::fputs("\n]\n", stdout);
  return 0;
}

}  // namespace

Command add_look(CLI::App& app) {
  auto args = std::make_shared<LookArgs>();
  CLI::App* sub = app.add_subcommand("look", "Topocentric az/el/range of one satellite, streamed");
  add_satellite_options(sub, args->elements, args->sat, true);
  sub->add_option(
      "--from", args->from,
      "Start instant: ISO-8601 with Z or an offset, now, +30m, tomorrow, ... (default now)");
  sub->add_option("--to", args->to, "End instant, inclusive")->required();
  add_number(sub, "--step-ms", args->step_ms, "Step in whole milliseconds",
             Range{1, 366.0 * 86'400'000, false, false, "", kWholeMillisecondsMessage})
      ->required();
  sub->add_option("--format", args->format, "csv or json")->check(CLI::IsMember({"csv", "json"}));
  add_element_file_flags(sub, args->no_checksum, args->strict);
  add_observer_options(sub, args->observer, true);
  return {sub, [args] { return run(*args); }};
}

}  // namespace lazo::cli
