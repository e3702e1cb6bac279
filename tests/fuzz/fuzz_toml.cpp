// lazo's TOML configuration: the station reader (host parse_config) and the mount reader
// (host parse_mounts) on the same document. Properties: every station read resolves by name to
// itself and lies within the documented ranges; every mount read is one the plan format
// accepts (validate_plan_header), so that `lazo plan` never fails late on a mount the config
// reader let through.
#include <cmath>
#include <string>

#include "fuzz.hpp"
#include "lazo/host/io/config.hpp"
#include "lazo/host/io/mount_config.hpp"
#include "lazo/wire/plan_format.hpp"

using namespace lazo;
using namespace lazo::host;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text = fuzz::as_text(data, size);
  Config config;
  if (fuzz::accepts([&] { config = parse_config(text, "fuzz.toml"); })) {
    for (const auto& [key, st] : config.stations) {
      const std::string name = key;  // (clang 14 lambdas cannot capture structured bindings)
      FUZZ_CHECK(std::isfinite(st.geodetic.lat_deg) && std::fabs(st.geodetic.lat_deg) <= 90.0);
      FUZZ_CHECK(std::isfinite(st.geodetic.lon_deg) && st.geodetic.lon_deg >= -180.0 &&
                 st.geodetic.lon_deg <= 360.0);
      FUZZ_CHECK(std::isfinite(st.geodetic.height_m));
      if (name.empty() || name.find(',') != std::string::npos) continue;  // not addressable by name
      StationConfig again;
      FUZZ_CHECK(fuzz::accepts([&] { again = resolve_station(name, config); }));
      FUZZ_CHECK(again.name == st.name && again.geodetic.lat_deg == st.geodetic.lat_deg);
    }
  }
  MountSet mounts;
  if (fuzz::accepts([&] { mounts = parse_mounts(text, "fuzz.toml"); })) {
    for (const auto& [name, m] : mounts.mounts) {
      FUZZ_CHECK(m.name == name);
      PlanHeader h{};
      h.start = Instant::from_unix_s(1'661'196'000);
      h.norad_id = 25544;
      h.elements_epoch = h.start;
      h.station = Geodetic{-34.6, -58.5, 25.0};
      h.mount = m.config;
      const auto ok = validate_plan_header(h);
      if (!ok) {
        char buf[300];
        describe(ok.error(), buf, sizeof buf);
        std::fprintf(stderr, "lazo fuzz: mount \"%s\" read but refused by the plan format: %s\n",
                     name.c_str(), buf);
        std::abort();
      }
    }
  }
  return 0;
}
