// The sky of lazo align: the bundled bright-star catalog (star_targets.hpp), the Moon and the
// planets (lazo/astro/planets.hpp), the Sun (lazo/sky/sun.hpp) and bare J2000 positions, observed
// from the station of an Observer (its UT1, polar motion and refraction).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "lazo/host/app/align.hpp"
#include "lazo/host/app/observer.hpp"
#include "lazo/host/io/sightings.hpp"

namespace lazo::app {

// The faintest star proposed by default: every star of the bundled catalog (V <= 3.15). The
// more stars, the more often the sky offers one where the model is least known (the high cap
// above 65 deg holds no star to V 2.5 on some evenings: docs/align.md "Which target").
inline constexpr double kAlignDefaultMaxMag = 3.2;

// The planets' magnitudes are typical values (the ordering of proposals only).
class CatalogSky : public AlignSky {
 public:
  // max_mag: the faintest star proposed; bodies: propose the Moon and the planets too.
  CatalogSky(const Observer& observer, double max_mag, bool bodies);
  [[nodiscard]] std::vector<SkyTarget> targets() const override;
  [[nodiscard]] std::optional<SkyTarget> find(const std::string& name) const override;
  [[nodiscard]] std::optional<SkyPlace> observe(const SkyTarget& target, Instant t) const override;
  [[nodiscard]] SkyPlace sun(Instant t) const override;

 private:
  const Observer& observer_;
  double max_mag_;
  bool bodies_;
};

// The target of a sightings-file row: its name looked up (InputError "FILE:LINE: target: ..."
// when the sky does not know it), else its J2000 position.
SkyTarget sighting_target(const AlignSky& sky, const host::Sighting& s, const std::string& file);

}  // namespace lazo::app
