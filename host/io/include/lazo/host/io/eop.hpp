// Earth orientation parameters from an IERS finals2000A file (Bulletin A, with Bulletin B
// values where present): polar motion xp, yp (arcsec) and UT1-UTC (s), interpolated linearly
// per day. UT1-UTC jumps by one second at each leap second, so it is interpolated as UT1-TAI
// (continuous) and converted back with the leap-second table.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "lazo/time/instant.hpp"

namespace lazo::host {

struct EopRow {
  double mjd_utc;  // 0h UTC of the day
  double xp_arcsec;
  double yp_arcsec;
  double ut1_minus_utc_s;
  bool predicted;  // Bulletin A prediction ('P' flag) rather than an observed value
};

struct EopSample {
  double ut1_minus_utc_s;
  double xp_arcsec;
  double yp_arcsec;
  bool predicted;  // either bracketing row is a prediction
};

class EopTable {
 public:
  EopTable() = default;
  explicit EopTable(std::vector<EopRow> rows, std::string source);
  // Parses finals2000A text (finals2000A.all / .data / .daily). Rows without a UT1-UTC value
  // (the far future) are skipped; a malformed row is an InputError naming file:line:columns,
  // and so is one outside what EOP can be: MJD not a whole day in 1972-01-01..9999-12-31,
  // |UT1-UTC| > 1 s, |xp| or |yp| > kMaxPolarMotionArcsec (frames.hpp); MJDs must increase.
  static EopTable parse(std::string_view text, std::string_view display_name);
  static EopTable load(const std::filesystem::path& path);

  // Interpolated values at t. InputError when t is outside the table (no extrapolation: an
  // EOP file is refreshed weekly and predictions reach a year ahead). At a row's own 0h UTC,
  // xp and yp are the row's exactly, UT1-UTC to the rounding of its trip through UT1-TAI.
  [[nodiscard]] EopSample at(Instant t) const;
  [[nodiscard]] bool covers(Instant t) const;
  [[nodiscard]] const std::vector<EopRow>& rows() const { return rows_; }
  [[nodiscard]] const std::string& source() const { return source_; }

 private:
  std::vector<EopRow> rows_;
  std::string source_;
};

// The modified Julian date of an instant in UTC, and back.
double mjd_utc(Instant t);
Instant instant_from_mjd_utc(double mjd);

}  // namespace lazo::host
