#include "pass_output.hpp"

#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "cli.hpp"
#include "lazo/host/app/satellite.hpp"
#include "lazo/host/io/errors.hpp"
#include "options.hpp"

namespace lazo::cli {
namespace {

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

double age_days(const PassRow& r) { return element_age_days(*r.sat, r.pass.aos.t); }

double shown_el(const PassEvent& e, bool apparent) {
  return apparent ? e.el_apparent_deg : e.el_geometric_deg;
}

// visible_start_utc .. mag: empty fields when the pass has no visible interval / no magnitude.
std::string visible_csv(const PassLighting& l, bool apparent) {
  std::string out;
  if (l.visible) {
    const VisibleInterval& v = *l.visible;
    out = fmt::format("{},{:.3f},{},{:.4f},{:.3f},{},{:.3f}", iso(v.start.t, 3), v.start.az_deg,
                      iso(v.max.t, 3), shown_el(v.max, apparent), v.max.az_deg, iso(v.end.t, 3),
                      v.end.az_deg);
  } else {
    out = ",,,,,,";
  }
  out += ",";
  if (l.magnitude) out += fmt::format("{:.2f}", *l.magnitude);
  return out;
}

}  // namespace

std::string pass_flags(const PassRow& r, bool apparent) {
  std::string f;
  const auto add = [&](const char* s) { f += (f.empty() ? "" : ";") + std::string(s); };
  if (r.always_above) add("always_above");
  if (r.pass.starts_before_window) add("in_progress_at_start");
  if (r.pass.ends_after_window) add("in_progress_at_end");
  if (r.pass.culmination_at_window_edge) add("culmination_outside_window");
  const PassLighting& l = r.light;
  if (!l.sunlit_some_time) {
    add("in_shadow");
  } else {
    bool enters = false, leaves = false;
    for (const LitSpan& s : l.shadow) {
      enters = enters || !s.at_aos;
      leaves = leaves || !s.at_los;
    }
    if (enters) add("enters_shadow");
    if (leaves) add("leaves_shadow");
  }
  if (apparent) add("apparent_el");
  return f;
}

namespace {

void print_passes_csv(const std::vector<PassRow>& rows, bool apparent) {
  fmt::print("{}\n", kPassCsvHeader);
  for (const PassRow& r : rows) {
    const Pass& p = r.pass;
    fmt::print("{},{},{},{:.3f},{},{:.4f},{:.3f},{},{:.3f},{:.3f},{},{:.3f},{},{:.3f},{}\n",
               r.sat->norad_id, csv_field(r.sat->name), iso(p.aos.t, 3), p.aos.az_deg,
               iso(p.tca.t, 3), shown_el(p.tca, apparent), p.tca.az_deg, iso(p.los.t, 3),
               p.los.az_deg, p.duration_s, r.light.sunlit_at_tca ? "true" : "false",
               p.sun_elevation_at_tca_deg, pass_flags(r, apparent), age_days(r),
               visible_csv(r.light, apparent));
  }
}

void print_passes_json(const std::vector<PassRow>& rows, bool apparent) {
  nlohmann::ordered_json out = nlohmann::ordered_json::array();
  const auto event = [&](const PassEvent& e) {
    nlohmann::ordered_json j;
    j["utc"] = iso(e.t, 3);
    j["az_deg"] = e.az_deg;
    j["el_geometric_deg"] = e.el_geometric_deg;
    j["el_apparent_deg"] = e.el_apparent_deg;
    j["range_km"] = e.range_km;
    return j;
  };
  for (const PassRow& r : rows) {
    const Pass& p = r.pass;
    nlohmann::ordered_json j;
    j["norad"] = r.sat->norad_id;
    j["name"] = r.sat->name;
    j["aos"] = event(p.aos);
    j["tca"] = event(p.tca);
    j["los"] = event(p.los);
    j["duration_s"] = p.duration_s;
    j["sunlit_at_tca"] = r.light.sunlit_at_tca;
    j["sunlit_fraction_at_tca"] = p.sunlit_fraction_at_tca;
    j["station_sun_el_deg_at_tca"] = p.sun_elevation_at_tca_deg;
    nlohmann::ordered_json sh = nlohmann::ordered_json::array();
    for (const LitSpan& s : r.light.shadow) {
      nlohmann::ordered_json o;
      o["enter_utc"] = iso(s.from, 3);
      o["exit_utc"] = iso(s.to, 3);
      o["starts_at_aos"] = s.at_aos;
      o["ends_at_los"] = s.at_los;
      sh.push_back(o);
    }
    j["shadow"] = sh;
    nlohmann::ordered_json pen = nlohmann::ordered_json::array();
    for (std::size_t k = 0; k < p.shadow_count; ++k) {
      const ShadowInterval& s = p.shadow[k];
      nlohmann::ordered_json o;
      o["enter_utc"] = iso(s.enter, 3);
      o["exit_utc"] = iso(s.exit, 3);
      o["starts_at_aos"] = s.starts_at_aos;
      o["ends_at_los"] = s.ends_at_los;
      if (s.has_umbra) {
        o["umbra_enter_utc"] = iso(s.umbra_enter, 3);
        o["umbra_exit_utc"] = iso(s.umbra_exit, 3);
      }
      pen.push_back(o);
    }
    j["penumbra"] = pen;
    if (r.light.visible) {
      const VisibleInterval& v = *r.light.visible;
      nlohmann::ordered_json o;
      o["start"] = event(v.start);
      o["max"] = event(v.max);
      o["end"] = event(v.end);
      o["duration_s"] = v.duration_s;
      o["intervals"] = r.light.visible_intervals;
      j["visible"] = o;
    } else {
      j["visible"] = nullptr;
    }
    if (r.light.magnitude) j["magnitude"] = *r.light.magnitude;
    else j["magnitude"] = nullptr;
    j["flags"] = pass_flags(r, apparent);
    j["elements_age_days"] = age_days(r);
    out.push_back(std::move(j));
  }
  fmt::print("{}\n", out.dump(2));
}

void print_passes_table(const std::vector<PassRow>& rows, bool apparent, bool visible_columns) {
  // Times in the output zone (--tz; "...Z" is 24 characters, "...+02:00" 29; to the second 20
  // and 25), the pass length for people ("10 min 26 s"; CSV and JSON keep duration_s). The
  // visible interval's columns (and the magnitude at its top) only with --visible: the table
  // stays readable on a terminal; CSV and JSON always carry them.
  const std::size_t tw = output_zone().is_utc() ? 24 : 29;
  const std::size_t vw = tw - 4;
  std::string head = fmt::format(
      "{:>9}  {:<20}  {:<{}} {:>6}  {:<{}} {:>7} {:>6}  {:<{}} {:>6}  {:>12}  {:<7} {:>7}  ",
      "norad", "name", time_heading("aos"), tw, "az", time_heading("tca"), tw,
      apparent ? "max_el*" : "max_el", "az", time_heading("los"), tw, "az", "duration", "sunlit",
      "sun_el");
  if (visible_columns)
    head += fmt::format("{:<{}} {:>6} {:>7} {:>6}  {:<{}} {:>6} {:>5}  ", time_heading("vis_start"),
                        vw, "az", "vis_el", "az", time_heading("vis_end"), vw, "az", "mag");
  fmt::print("{}{:>5}  {}\n", head, "age_d", "flags");
  for (const PassRow& r : rows) {
    const Pass& p = r.pass;
    std::string line = fmt::format(
        "{:>9}  {:<20}  {:<{}} {:>6.1f}  {:<{}} {:>7.2f} {:>6.1f}  {:<{}} {:>6.1f}  {:>12}  {:<7} "
        "{:>7.1f}  ",
        r.sat->norad_id, std::string(r.sat->name).substr(0, 20), shown(p.aos.t, 3), tw,
        p.aos.az_deg, shown(p.tca.t, 3), tw, shown_el(p.tca, apparent), p.tca.az_deg,
        shown(p.los.t, 3), tw, p.los.az_deg, host::format_duration(p.duration_s),
        r.light.sunlit_at_tca ? "true" : "false", p.sun_elevation_at_tca_deg);
    if (visible_columns) {
      const std::optional<VisibleInterval>& v = r.light.visible;
      const auto vtime = [&](Instant t) { return v ? shown(t, 0) : std::string("-"); };
      const auto vnum = [&](double x, int prec) {
        return v ? fmt::format("{:.{}f}", x, prec) : std::string("-");
      };
      line += fmt::format(
          "{:<{}} {:>6} {:>7} {:>6}  {:<{}} {:>6} {:>5}  ", vtime(v ? v->start.t : p.aos.t), vw,
          vnum(v ? v->start.az_deg : 0, 1), vnum(v ? shown_el(v->max, apparent) : 0, 2),
          vnum(v ? v->max.az_deg : 0, 1), vtime(v ? v->end.t : p.los.t), vw,
          vnum(v ? v->end.az_deg : 0, 1),
          r.light.magnitude ? fmt::format("{:.1f}", *r.light.magnitude) : std::string("-"));
    }
    fmt::print("{}{:>5.2f}  {}\n", line, age_days(r), pass_flags(r, apparent));
  }
}

}  // namespace

void print_passes(const std::vector<PassRow>& rows, const std::string& format, bool apparent,
                  const std::string& footer, bool visible_columns) {
  if (format == "csv") return print_passes_csv(rows, apparent);
  if (format == "json") return print_passes_json(rows, apparent);
  print_passes_table(rows, apparent, visible_columns);
  if (rows.empty()) fmt::print("(no passes)\n");
  if (!footer.empty()) fmt::print("{}\n", footer);
}

}  // namespace lazo::cli
