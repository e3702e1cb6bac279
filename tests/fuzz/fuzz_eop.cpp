// IERS finals2000A reader (host EopTable::parse). Properties: rows come out in file order with
// strictly increasing whole-day MJDs and finite values; at each row's own 0h UTC (an exact
// Instant: the reader keeps MJDs in 1972..9999) the interpolation returns the row's xp and yp
// bit for bit and its UT1-UTC to two roundings; outside the table it is an InputError.
#include <algorithm>
#include <cmath>

#include "fuzz.hpp"
#include "lazo/host/io/eop.hpp"

using namespace lazo;
using namespace lazo::host;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  EopTable t;
  if (!fuzz::accepts([&] { t = EopTable::parse(fuzz::as_text(data, size), "fuzz.finals"); }))
    return 0;
  const auto& rows = t.rows();
  FUZZ_CHECK(rows.size() >= 2);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const EopRow& r = rows[i];
    FUZZ_CHECK(std::isfinite(r.mjd_utc) && std::isfinite(r.xp_arcsec) &&
               std::isfinite(r.yp_arcsec) && std::isfinite(r.ut1_minus_utc_s));
    FUZZ_CHECK(r.mjd_utc == std::floor(r.mjd_utc));
    if (i > 0) FUZZ_CHECK(rows[i - 1].mjd_utc < r.mjd_utc);
  }
  for (std::size_t i = 0; i < rows.size() && i < 64; ++i) {
    const Instant at = instant_from_mjd_utc(rows[i].mjd_utc);
    FUZZ_CHECK(mjd_utc(at) == rows[i].mjd_utc);
    FUZZ_CHECK(t.covers(at));
    EopSample s{};
    FUZZ_CHECK(fuzz::accepts([&] { s = t.at(at); }));
    // xp, yp: linear interpolation exact at both ends of its interval (std::lerp), so the row.
    FUZZ_CHECK(s.xp_arcsec == rows[i].xp_arcsec && s.yp_arcsec == rows[i].yp_arcsec);
    // UT1-UTC goes through UT1-TAI = fl(UT1-UTC - (TAI-UTC)) and back with + (TAI-UTC): two
    // roundings, each at most 2^-53 of a number below |UT1-UTC| + TAI-UTC <= 1 + TAI-UTC.
    const double tai = tai_minus_utc_s(at);
    FUZZ_CHECK(std::fabs(s.ut1_minus_utc_s - rows[i].ut1_minus_utc_s) <=
               4 * 0x1p-53 * (1.0 + std::fabs(tai)));
  }
  // A second outside the table (mjd_utc is a double of days: at MJD 2973483 its ulp is 40 us).
  for (const Instant out : {instant_from_mjd_utc(rows.front().mjd_utc) - kMicrosPerSecond,
                            instant_from_mjd_utc(rows.back().mjd_utc) + kMicrosPerSecond}) {
    FUZZ_CHECK(!t.covers(out));
    FUZZ_CHECK(!fuzz::accepts([&] { (void)t.at(out); }));
  }
  return 0;
}
