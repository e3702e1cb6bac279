// Synthetic sightings for the tests of lazo align: a truth mount (a model given as a term list)
// sighting catalog stars spread over the sky, its axis readings where the truth model puts each
// star, plus Gaussian noise of a given size on the sky per axis. The sky is the one lazo align
// uses (CatalogSky: the bundled catalog, refraction as asked), so a perfect fit recovers the
// truth terms up to the noise.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "lazo/host/app/align_sky.hpp"
#include "lazo/host/app/observer.hpp"
#include "lazo/host/io/pointing_model_io.hpp"
#include "lazo/host/io/sightings.hpp"
#include "lazo/mount/mount.hpp"

namespace lazo::test {

struct SyntheticNight {
  std::string station = "-34.587353,-58.520116,25";
  std::string refraction = "standard";
  std::string truth;                               // "IA=1.3,IE=-0.4,..."
  Instant start = Instant{1'798'675'200'000'000};  // 2026-12-31T00:00:00Z, a southern summer night
  std::int64_t step_us = 180'000'000;              // 3 min between sightings
  std::size_t count = 12;
  double noise_deg = 0.01;
  std::uint32_t seed = 1;
  double min_el_deg = 20;
  double max_el_deg = 80;
};

// The CSV text of the night (header and rows), on the reference mount (lazo's 6400-step az-el).
inline std::string synthetic_sightings_csv(const SyntheticNight& n) {
  app::ObserverArgs oa;
  oa.station = n.station;
  oa.refraction = n.refraction;
  const app::Observer obs(oa);
  const app::CatalogSky sky(obs, 2.5, false);
  MountConfig truth = reference_mount_config();
  truth.model = host::parse_term_list(n.truth, truth.type, "truth");
  const MountModel m = *MountModel::create(truth, obs.station().geodetic.lat_deg);
  std::mt19937 rng(n.seed);
  std::normal_distribution<double> noise(0.0, n.noise_deg);
  std::vector<host::Sighting> rows;
  std::vector<app::SkyPlace> done;
  for (std::size_t i = 0; i < n.count; ++i) {
    const Instant t{n.start.utc_us + static_cast<std::int64_t>(i) * n.step_us};
    // A spread of stars (align.hpp proposal_distance_deg): farthest from every one sighted so
    // far, the brightest first.
    double best = -1e9;
    app::SkyTarget pick;
    app::SkyPlace place;
    for (const app::SkyTarget& c : sky.targets()) {
      bool used = false;
      for (const host::Sighting& r : rows) used = used || r.target == c.name;
      const auto p = sky.observe(c, t);
      if (used || !p || p->el_deg < n.min_el_deg || p->el_deg > n.max_el_deg) continue;
      double spread = 360;
      for (const app::SkyPlace& d : done)
        spread = std::min(spread, app::proposal_distance_deg(*p, d));
      const double score = spread - 5.0 * c.mag;
      if (score > best) {
        best = score;
        pick = c;
        place = *p;
      }
    }
    const AxisAngles a = m.inverse(enu_unit_from_az_el(place.az_deg, place.el_deg));
    host::Sighting s;
    s.utc = t;
    s.target = pick.name;
    s.axis0_deg = a.deg[0] + noise(rng) / std::cos(place.el_deg * kDegToRad);
    s.axis1_deg = a.deg[1] + noise(rng);
    rows.push_back(s);
    done.push_back(place);
  }
  return host::format_sightings(rows);
}

}  // namespace lazo::test
