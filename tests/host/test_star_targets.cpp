// Stars as alignment targets: the catalog by name and the stars above an elevation
// (host/app star_targets.hpp).
#include <gtest/gtest.h>

#include <cmath>

#include <string>

#include "lazo/host/app/star_targets.hpp"
#include "lazo/host/io/errors.hpp"

using namespace lazo;

namespace {
Instant at(const char* iso) {
  const std::string s = iso;
  return *parse_iso8601(s.data(), s.size());
}
}  // namespace

TEST(StarTargets, FindsByNameBayerAndHip) {
  const CatalogStar* vega = app::find_star("Vega");
  ASSERT_NE(vega, nullptr);
  EXPECT_EQ(vega->hip, 91262);
  for (const char* n : {"vega", "VEGA", "  Vega ", "alpha Lyr", "ALPHA_LYR", "alpha  lyr",
                        "HIP 91262", "hip91262", "alf Lyr", "ALF_lyr"})
    EXPECT_EQ(app::find_star(n), vega) << n;
  const CatalogStar* rigil = app::find_star("rigil   kentaurus");
  ASSERT_NE(rigil, nullptr);
  EXPECT_STREQ(rigil->bayer, "alpha1 Cen");
  EXPECT_EQ(app::find_star("Gamma1 And"), app::find_star("Almach"));
  EXPECT_NE(app::find_star("gamma1 and"), nullptr);
  EXPECT_EQ(app::find_star("gam1 And"), app::find_star("Almach"));
  EXPECT_EQ(app::find_star("alf1 Cen"), rigil);
  for (const char* n :
       {"", "   ", "Vulcan", "alpha", "HIP", "HIP 0", "HIP 12x", "Veg", "alf", "alfa Lyr"})
    EXPECT_EQ(app::find_star(n), nullptr) << n;
}

TEST(StarTargets, StarsAboveAreAboveAndBrightestFirst) {
  const StationFrame st = *make_station_frame({48.15, 11.58, 520.0});
  const Instant t = at("2026-12-24T21:00:00Z");
  const RefractionSettings r = refraction_standard();
  const auto above = app::stars_above(t, 0.1, st, r, 20.0);
  ASSERT_GT(above.size(), 20u);
  EXPECT_LT(above.size(), bright_star_count() / 2);
  for (std::size_t i = 0; i < above.size(); ++i) {
    EXPECT_GE(above[i].place.el_deg, 20.0);
    if (i > 0) {
      EXPECT_GE(above[i].star->v_mag, above[i - 1].star->v_mag);
    }
  }
  // Every star left out is below 20 deg.
  const AstroEpoch ep = *astro_epoch(t, 0.1);
  std::size_t n_above = 0;
  for (std::size_t i = 0; i < bright_star_count(); ++i)
    if (observe_star(bright_stars()[i], ep, st, r)->el_deg >= 20.0) ++n_above;
  EXPECT_EQ(n_above, above.size());
  // Polaris is always up from 48 N, never from 34 S.
  bool polaris = false;
  for (const auto& s : above) polaris = polaris || std::string(s.star->name) == "Polaris";
  EXPECT_TRUE(polaris);
  const StationFrame south = *make_station_frame({-33.93, 18.42, 10.0});
  for (const auto& s : app::stars_above(t, 0.1, south, r, 0.0))
    EXPECT_STRNE(s.star->name, "Polaris");
}

// The astro module's UT1 - UTC bound (apparent.hpp kMaxDut1S: tens of seconds are real for dates
// decades ahead, after leap seconds end) reaches the host as a one-line input error.
TEST(StarTargets, BadDut1IsAnInputError) {
  const StationFrame st = *make_station_frame({48.15, 11.58, 520.0});
  const Instant t = at("2026-12-24T21:00:00Z");
  EXPECT_THROW(app::stars_above(t, kMaxDut1S + 1.0, st, refraction_none(), 0.0), host::InputError);
  EXPECT_THROW(app::stars_above(t, std::nan(""), st, refraction_none(), 0.0), host::InputError);
  EXPECT_FALSE(app::stars_above(t, 2.0, st, refraction_none(), 0.0).empty());
}
