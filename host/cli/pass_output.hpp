// Pass tables shared by `lazo passes` and `lazo next`: table, CSV (the documented columns) and
// JSON, and the search window / filter options.
#pragma once

#include <CLI/CLI.hpp>

#include <optional>
#include <string>
#include <vector>

#include "lazo/elements/elements.hpp"
#include "lazo/host/app/pass_select.hpp"
#include "lazo/passes/passes.hpp"
#include "options.hpp"

namespace lazo::cli {

struct PassRow {
  const ElementSet* sat;
  Pass pass;
  bool always_above;
  PassLighting light;  // pass_lighting (pass_select.hpp)
};

// CSV header, exactly as documented. elements_age_days: AOS - epoch in days (negative: a pass
// before the epoch), as the table's age_d and JSON's elements_age_days.
inline constexpr const char* kPassCsvHeader =
    "norad,name,aos_utc,aos_az_deg,tca_utc,max_el_deg,tca_az_deg,los_utc,los_az_deg,duration_s,"
    "sunlit_at_tca,station_sun_el_deg_at_tca,flags,elements_age_days,visible_start_utc,visible_"
    "start_az_deg,"
    "visible_max_utc,visible_max_el_deg,visible_max_az_deg,visible_end_utc,visible_end_az_deg,mag";

// Semicolon-separated flags: always_above, in_progress_at_start, in_progress_at_end,
// culmination_outside_window, in_shadow (never sunlit above the threshold), enters_shadow /
// leaves_shadow (sunlit -> shadow / shadow -> sunlit inside the pass), apparent_el.
std::string pass_flags(const PassRow& r, bool apparent);

// visible_columns (--visible): the table also shows the visible interval and the magnitude
// (CSV and JSON always carry them).
void print_passes(const std::vector<PassRow>& rows, const std::string& format, bool apparent,
                  const std::string& footer, bool visible_columns = false);

}  // namespace lazo::cli
