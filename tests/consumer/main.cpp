// Computes one pass with an installed lazo: elements from text (lazo::host), SGP4 and the pass
// finder (lazo::core). Prints one line; cmake/test_package.cmake checks it.
#include <cstdio>
#include <vector>

#include "lazo/host/io/elements_io.hpp"
#include "lazo/host/io/version.hpp"
#include "lazo/passes/passes.hpp"
#include "lazo/sgp4/sgp4.hpp"
#include "lazo/sky/frames.hpp"

int main() {
  const char* tle =
      "ISS (ZARYA)\n"
      "1 25544U 98067A   22234.80516302  .00007508  00000+0  13799-3 0  9999\n"
      "2 25544  51.6443   6.5497 0005169 147.0432 333.3572 15.50290805355518\n";
  const std::vector<lazo::ElementSet> sets = lazo::host::read_elements_text(tle, "iss.tle");
  const auto prop = lazo::sgp4::Propagator::create(sets[0]);
  if (!prop) return 1;
  const auto station = lazo::make_station_frame(lazo::Geodetic{40.4, -3.7, 650.0});
  if (!station) return 1;
  const auto from = lazo::parse_iso8601("2022-08-23T07:00:00Z", 20);
  if (!from) return 1;
  lazo::Pass passes[4];
  lazo::PassSettings settings;
  settings.compute_lighting = false;
  const auto found = lazo::find_passes(
      *prop, *station, lazo::PassWindow{*from, *from + 3600 * lazo::kMicrosPerSecond}, settings,
      passes, 4);
  if (!found || found->count == 0) return 1;
  char aos[lazo::kIsoBufferSize];
  lazo::format_iso8601(passes[0].aos.t, 0, aos, sizeof aos);
  std::printf("%s: %s %u pass AOS %s max el %.2f deg\n", lazo::host::version_string(), sets[0].name,
              sets[0].norad_id, aos, passes[0].tca.el_geometric_deg);
  return 0;
}
