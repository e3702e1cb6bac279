// dP(age) models per altitude band (data/dp-age.csv, written by scripts/accuracy from
// `lazo tle-age`): dP(age_h) = dp0_km + k_km |age_h|^p, the median growth of the SGP4 position
// difference with element age between successive element sets. For `lazo budget --dp-age-h`.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace lazo::host {

struct DpAgeBand {
  std::string name;
  double from_km = 0;  // apogee altitude band [from, to)
  double to_km = 0;
  double dp0_km = 0;
  double k_km = 0;
  double p = 1;
  std::string source;                                  // the command that produced it
  [[nodiscard]] double growth_km(double age_h) const;  // k |age|^p (the part that grows)
};

// Parses the CSV ('#' comment lines, a header row, then one band per row); InputError with
// file:line on a malformed row.
std::vector<DpAgeBand> parse_dp_age_csv(std::string_view text, const std::string& display_name);
std::vector<DpAgeBand> load_dp_age_csv(const std::filesystem::path& path);
// data/dp-age.csv as compiled in, and its bands (parsed once).
std::string_view builtin_dp_age_csv();
const std::vector<DpAgeBand>& builtin_dp_age_bands();
// The band holding the apogee altitude, else the nearest band (and *outside = true).
const DpAgeBand& dp_age_band(const std::vector<DpAgeBand>& bands, double apogee_alt_km,
                             bool* outside = nullptr);

}  // namespace lazo::host
