// dP(age) bands from data/dp-age.csv (dp_age.hpp).
#include "lazo/host/app/dp_age.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <memory>

#include "lazo/host/io/errors.hpp"
#include "lazo/host/io/read_file.hpp"

namespace lazo::host {
namespace {

// Splits a CSV row with "quoted" fields (no escaped quotes needed here).
std::vector<std::string> split_row(std::string_view l) {
  std::vector<std::string> out;
  std::string cur;
  bool quoted = false;
  for (char c : l) {
    if (c == '"') quoted = !quoted;
    else if (c == ',' && !quoted) {
      out.push_back(cur);
      cur.clear();
    } else if (c != '\r') cur.push_back(c);
  }
  out.push_back(cur);
  return out;
}

double num(const std::string& s, const std::string& where, const char* what) {
  double v = 0;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || ec != std::errc() || p != s.data() + s.size() || !std::isfinite(v))
    throw InputError(fmt::format("{}: {}: expected a number, got \"{}\"", where, what, s));
  return v;
}

}  // namespace

double DpAgeBand::growth_km(double age_h) const { return k_km * std::pow(std::fabs(age_h), p); }

std::vector<DpAgeBand> parse_dp_age_csv(std::string_view text, const std::string& name) {
  std::vector<DpAgeBand> out;
  std::size_t pos = 0, line = 0;
  bool header = false;
  while (pos < text.size()) {
    const std::size_t nl = text.find('\n', pos);
    const std::string_view l =
        text.substr(pos, nl == std::string_view::npos ? std::string_view::npos : nl - pos);
    pos = nl == std::string_view::npos ? text.size() : nl + 1;
    ++line;
    if (l.empty() || l.front() == '#' || l == "\r") continue;
    if (!header) {
      if (!l.starts_with("band,from_km,to_km,dp0_km,k_km,p"))
        throw InputError(fmt::format(
            "{}:{}: expected the header band,from_km,to_km,dp0_km,k_km,p,...", name, line));
      header = true;
      continue;
    }
    const auto f = split_row(l);
    const std::string where = fmt::format("{}:{}", name, line);
    if (f.size() < 6) throw InputError(where + ": expected at least 6 fields");
    DpAgeBand b;
    b.name = f[0];
    b.from_km = num(f[1], where, "from_km");
    b.to_km = num(f[2], where, "to_km");
    b.dp0_km = num(f[3], where, "dp0_km");
    b.k_km = num(f[4], where, "k_km");
    b.p = num(f[5], where, "p");
    b.source = f.size() > 10 ? f[10] : "";
    if (b.to_km <= b.from_km || b.k_km < 0 || b.dp0_km < 0 || b.p <= 0 || b.p > 5)
      throw InputError(where + ": band limits or model out of range");
    out.push_back(b);
  }
  if (out.empty()) throw InputError(name + ": no dP(age) band");
  return out;
}

std::vector<DpAgeBand> load_dp_age_csv(const std::filesystem::path& path) {
  const std::string text = read_file_text(path, "a dP(age) table");
  return parse_dp_age_csv(text, path.string());
}

const std::vector<DpAgeBand>& builtin_dp_age_bands() {
  static const std::vector<DpAgeBand> bands = parse_dp_age_csv(builtin_dp_age_csv(),
                                                               "data/dp-age.csv");
  return bands;
}

const DpAgeBand& dp_age_band(const std::vector<DpAgeBand>& bands, double apogee_alt_km,
                             bool* outside) {
  const DpAgeBand* best = &bands.front();
  double best_d = HUGE_VAL;
  for (const DpAgeBand& b : bands) {
    if (apogee_alt_km >= b.from_km && apogee_alt_km < b.to_km) {
      if (outside != nullptr) *outside = false;
      return b;
    }
    const double d = std::min(std::fabs(apogee_alt_km - b.from_km),
                              std::fabs(apogee_alt_km - b.to_km));
    if (d < best_d) {
      best_d = d;
      best = &b;
    }
  }
  if (outside != nullptr) *outside = true;
  return *best;
}

}  // namespace lazo::host
