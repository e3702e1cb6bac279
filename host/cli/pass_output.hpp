// Pass tables shared by `lazo passes` and `lazo next`: table, CSV (the documented columns) and
// JSON, and the search window / filter options.
#pragma once

#include <CLI/CLI.hpp>

#include <optional>
#include <string>
#include <vector>

#include "lazo/elements.hpp"
#include "lazo/passes.hpp"

namespace lazo::cli {

struct PassRow {
  const ElementSet* sat;
  Pass pass;
  bool always_above;
};

// CSV header, exactly as documented. elements_age_days: AOS - epoch in days (negative: a pass
// before the epoch), as the table's age_d and JSON's elements_age_days.
inline constexpr const char* kPassCsvHeader =
    "norad,name,aos_utc,aos_az_deg,tca_utc,max_el_deg,tca_az_deg,los_utc,los_az_deg,duration_s,"
    "sunlit_at_tca,station_sun_el_deg_at_tca,flags,elements_age_days";

// Semicolon-separated flags: in_progress_at_start, in_progress_at_end, always_above,
// culmination_outside_window, shadow (enters Earth's shadow during the pass), apparent_el.
std::string pass_flags(const PassRow& r, bool apparent);

void print_passes(const std::vector<PassRow>& rows, const std::string& format, bool apparent,
                  const std::string& footer);

struct FilterArgs {
  double min_el_deg = 0.0;
  std::optional<double> dark_sun_el_deg;
  bool sunlit = false;
  bool eclipsed = false;
};
void add_filter_options(CLI::App* sub, FilterArgs& a);
PassSettings make_pass_settings(const FilterArgs& a, const RefractionSettings& refraction, double dut1_s);

}  // namespace lazo::cli
