// lazo align --sightings end to end: a synthetic night of 12 star sightings by a truth mount with
// the injected terms and 0.01 deg of noise (tools/align_sightings.hpp) is fitted by the real
// command; every truth term is recovered within 3 standard errors, no spurious term appears,
// the RMS is of the noise's size, and --write stores the model in the mount's TOML where
// `lazo` reads it back.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "lazo/host/io/mount_config.hpp"
#include "lazo/host/io/pointing_model_io.hpp"
#include "tools/align_sightings.hpp"
#include "tools/cli_runner.hpp"

namespace fs = std::filesystem;
using lazo::test::run_lazo;

namespace {

const std::string kSrc = LAZO_SOURCE_DIR;
const std::string kMounts = kSrc + "/data/mounts.toml";
const char* kTruth = "IA=1.3,IE=-0.4,AN=0.2,AW=-0.15,CA=0.05,NPAE=0.03,TF=0.02";

struct Term {
  double value, se;
};
// The "NAME  +value deg  se deg" lines of the fit table.
std::map<std::string, Term> terms_of(const std::string& out) {
  std::map<std::string, Term> t;
  const std::regex line(R"(\n([A-Z]+)\s+([+-][0-9.]+)\s*(?:deg)?\s+([0-9.]+))");
  for (std::sregex_iterator i(out.begin(), out.end(), line), e; i != e; ++i)
    t[(*i)[1]] = Term{std::stod((*i)[2]), std::stod((*i)[3])};
  return t;
}

class AlignCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = ::testing::TempDir() + "lazo_align_" + std::to_string(::getpid());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) {
    const std::string p = dir_ + "/" + name;
    std::ofstream(p) << text;
    return p;
  }
  std::string dir_;
};

TEST_F(AlignCli, RecoversTheTruthTermsOfASyntheticNight) {
  lazo::test::SyntheticNight n;
  n.truth = kTruth;
  int worst_pass = 0;
  for (std::uint32_t seed = 1; seed <= 3; ++seed) {
    n.seed = seed;
    const std::string csv = write("night.csv", lazo::test::synthetic_sightings_csv(n));
    const auto r = run_lazo("align --sightings " + csv + " --mount " + kMounts + " --station " +
                            n.station);
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_NE(r.out.find("sightings   12 from"), std::string::npos) << r.out;
    const std::map<std::string, Term> t = terms_of(r.out);
    const auto truth = lazo::host::split_term_list(kTruth, "truth");
    EXPECT_EQ(t.size(), truth.size()) << r.out;  // nothing spurious, nothing missing
    for (const auto& [name, value] : truth) {
      ASSERT_TRUE(t.count(name)) << name << "\n" << r.out;
      const Term& f = t.at(name);
      EXPECT_LE(std::fabs(f.value - value), 3 * f.se) << name << " seed " << seed << "\n" << r.out;
      worst_pass += std::fabs(f.value - value) <= 3 * f.se ? 0 : 1;
    }
    std::smatch m;
    ASSERT_TRUE(std::regex_search(r.out, m, std::regex(R"(rms\s+([0-9.]+) deg)"))) << r.out;
    // The radial RMS of 2-D noise of 0.01 deg per axis is 0.014 deg; fitting 7 terms to 24
    // equations leaves sqrt(17/24) of it.
    EXPECT_GT(std::stod(m[1]), 0.006) << r.out;
    EXPECT_LT(std::stod(m[1]), 0.016) << r.out;
    // One residual line per sighting.
    const std::regex residual(R"(\n\s+[0-9]+  20[0-9-]+T)");
    EXPECT_EQ(std::distance(std::sregex_iterator(r.out.begin(), r.out.end(), residual),
                            std::sregex_iterator()),
              12)
        << r.out;
  }
  EXPECT_EQ(worst_pass, 0);
}

TEST_F(AlignCli, WriteStoresTheModelInTheMountsToml) {
  lazo::test::SyntheticNight n;
  n.truth = kTruth;
  const std::string csv = write("night.csv", lazo::test::synthetic_sightings_csv(n));
  const std::string toml = write("mount.toml", lazo::test::slurp(kMounts));
  const auto r = run_lazo("align --sightings " + csv + " --mount " + toml + " --station " +
                          n.station + " --write");
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("written     [mount.labosat.model] written to " + toml), std::string::npos)
      << r.out;
  const lazo::host::NamedMount m = lazo::host::resolve_mount(toml, std::nullopt);
  EXPECT_TRUE(m.model.table);
  ASSERT_TRUE(m.model.sightings.has_value());
  EXPECT_EQ(*m.model.sightings, 12U);
  EXPECT_NEAR(m.config.model.get(lazo::PointingTerm::kIndex0), 1.3, 0.05);
  EXPECT_NEAR(m.config.model.get(lazo::PointingTerm::kIndex1), -0.4, 0.05);
  // The same fit again, now with the mount's model on file: the fit replaces it (no drift).
  const auto again = run_lazo("align --sightings " + csv + " --mount " + toml + " --station " +
                              n.station);
  ASSERT_EQ(again.rc, 0) << again.err;
  EXPECT_EQ(terms_of(again.out).size(), 7U) << again.out;
  // --sync: only the index terms are refitted, the rest held from the file.
  const auto sync = run_lazo("align --sightings " + csv + " --mount " + toml + " --station " +
                             n.station + " --sync");
  ASSERT_EQ(sync.rc, 0) << sync.err;
  const auto st = terms_of(sync.out);
  EXPECT_EQ(st.size(), 2U) << sync.out;
  EXPECT_TRUE(st.count("IA") && st.count("IE")) << sync.out;
  // which terms a power cycle keeps: no azimuth home switch on this mount, so not IA
  EXPECT_NE(sync.out.find("holds       every term but IA across power cycles (no home switch on "
                          "the az axis: lazo align --sync after a power-up)"),
            std::string::npos)
      << sync.out;
  // with the switch (primary_home_switch = true in the model table) every term holds
  const std::string sw = write("switch.toml",
                               lazo::test::slurp(kMounts) +
                                   "\n[mount.labosat.model]\nprimary_home_switch = true\n");
  const auto s2 = run_lazo("align --sightings " + csv + " --mount " + sw + " --station " +
                           n.station);
  ASSERT_EQ(s2.rc, 0) << s2.err;
  EXPECT_NE(s2.out.find("holds       every term across power cycles (home switch on the az axis)"),
            std::string::npos)
      << s2.out;
}

// The paths of an SVG whose stroke is `rgb` ("rgb(84%,37%,0%)"; cairo writes it as an attribute
// or in the style, with or without spaces), each as its first segment's tail and head (page
// units).
struct SvgSegment {
  double x0, y0, x1, y1;
};
std::vector<SvgSegment> stroked_segments(const std::string& svg, const std::string& rgb) {
  std::vector<SvgSegment> out;
  const std::regex first(R"(d="\s*M\s*([-0-9.e]+)\s+([-0-9.e]+)\s+L\s*([-0-9.e]+)\s+([-0-9.e]+))");
  for (std::size_t p = svg.find("<path"); p != std::string::npos; p = svg.find("<path", p + 1)) {
    const std::string el = svg.substr(p, svg.find('>', p) - p);
    std::string packed = el;
    packed.erase(std::remove(packed.begin(), packed.end(), ' '), packed.end());
    if (packed.find("stroke:" + rgb) == std::string::npos &&
        packed.find("stroke=\"" + rgb + "\"") == std::string::npos)
      continue;
    std::smatch m;
    if (!std::regex_search(el, m, first)) {
      out.push_back({NAN, NAN, NAN, NAN});
      continue;
    }
    out.push_back({std::stod(m[1]), std::stod(m[2]), std::stod(m[3]), std::stod(m[4])});
  }
  return out;
}

// --plot: the residual figure of the fit, one arrow per sighting in the residual colour (after
// the legend's sample), each as long as its printed residual times one scale.
TEST_F(AlignCli, PlotDrawsOneArrowPerSightingToScale) {
  lazo::test::SyntheticNight n;
  n.truth = kTruth;
  const std::string csv = write("night.csv", lazo::test::synthetic_sightings_csv(n));
  const std::string svg = dir_ + "/residuals.svg";
  const auto r = run_lazo("align --sightings " + csv + " --mount " + kMounts + " --station " +
                          n.station + " --plot " + svg);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("plot        " + svg + "\n"), std::string::npos) << r.out;
  const std::string text = lazo::test::slurp(svg);
  ASSERT_NE(text.find("<svg"), std::string::npos);
  // The printed residuals (arcsec), in the order of the rows.
  std::vector<double> printed;
  const std::regex row(R"(^\s+[0-9]+  20[0-9-]+T.*\s([-+0-9.]+)\s+([-+0-9.]+)\s*$)");
  std::istringstream lines(r.out);
  for (std::string l; std::getline(lines, l);) {
    std::smatch m;
    if (std::regex_match(l, m, row))
      printed.push_back(std::hypot(std::stod(m[1]), std::stod(m[2])));
  }
  ASSERT_EQ(printed.size(), 12U) << r.out;
  const std::vector<SvgSegment> seg = stroked_segments(text, "rgb(84%,37%,0%)");
  ASSERT_EQ(seg.size(), 13U) << "the legend's sample and one arrow per sighting";
  EXPECT_NEAR(std::hypot(seg[0].x1 - seg[0].x0, seg[0].y1 - seg[0].y0), 26.0, 1e-3);
  std::vector<double> ratio;
  for (std::size_t i = 0; i < 12; ++i) {
    const double len = std::hypot(seg[i + 1].x1 - seg[i + 1].x0, seg[i + 1].y1 - seg[i + 1].y0);
    EXPECT_GT(len, 0.5) << i;
    EXPECT_LE(len, 70.0 + 1e-3) << i;
    if (printed[i] > 5) ratio.push_back(len / printed[i]);
  }
  ASSERT_GE(ratio.size(), 8U);
  const double lo = *std::min_element(ratio.begin(), ratio.end()),
               hi = *std::max_element(ratio.begin(), ratio.end());
  EXPECT_LT(hi / lo, 1.02) << "arrow lengths are proportional to the residuals";

  // PNG by the extension; with --write, an unwritable --plot leaves the TOML as it was.
  const std::string png = dir_ + "/residuals.png";
  const auto rp = run_lazo("align --sightings " + csv + " --mount " + kMounts + " --station " +
                           n.station + " --plot " + png);
  ASSERT_EQ(rp.rc, 0) << rp.err;
  const std::string bytes = lazo::test::slurp(png);
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  const std::string toml = write("mount.toml", lazo::test::slurp(kMounts));
  const auto bad = run_lazo("align --sightings " + csv + " --mount " + toml + " --station " +
                            n.station + " --write --plot " + dir_ + "/nodir/x.png");
  EXPECT_EQ(bad.rc, 2) << bad.err;
  EXPECT_NE(bad.err.find(dir_ + "/nodir/x.png"), std::string::npos) << bad.err;
  EXPECT_EQ(lazo::test::slurp(toml), lazo::test::slurp(kMounts));
}

// The night of docs/pointing-model.md's figure (data/align-night.csv) is this generator's: the
// test fails when they differ, and LAZO_UPDATE_DOCS=1 rewrites the file.
TEST_F(AlignCli, DocsNightIsTheSyntheticGenerators) {
  lazo::test::SyntheticNight n;
  n.truth = kTruth;
  const std::string text =
      std::string(
          "# A synthetic night for docs/pointing-model.md, written by tests/tools/"
          "test_cli_align.cpp\n# (LAZO_UPDATE_DOCS=1 tools_test_cli_align "
          "--gtest_filter='*DocsNight*'): 12 catalog stars seen\n# from the reference "
          "station 3 min apart from 2026-12-31T00:00:00Z by the reference mount with\n# ") +
      kTruth + " deg, 0.01 deg Gaussian noise per axis (seed 1).\n" +
      lazo::test::synthetic_sightings_csv(n);
  const std::string path = kSrc + "/data/align-night.csv";
  if (const char* u = std::getenv("LAZO_UPDATE_DOCS"); u != nullptr && std::string(u) == "1") {
    std::ofstream(path, std::ios::binary) << text;
    GTEST_SKIP() << "rewrote " << path;
  }
  EXPECT_EQ(lazo::test::slurp(path), text) << "regenerate with LAZO_UPDATE_DOCS=1";
}

TEST_F(AlignCli, BadSightingsNameTheLine) {
  const std::string toml = kMounts;
  const std::string unknown = write(
      "u.csv", std::string(lazo::host::kSightingsHeader) +
                   "\n2026-12-31T00:00:00Z,Sirius,,,1,2\n2026-12-31T00:03:00Z,Nostar,,,3,4\n");
  auto r = run_lazo("align --sightings " + unknown + " --mount " + toml + " --station -34.6,-58.5");
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find(unknown + ":3: target: 'Nostar' is not a catalog star"), std::string::npos)
      << r.err;
  // Polaris never rises at -34.6: a wrong station or time, named.
  const std::string below = write("b.csv", std::string(lazo::host::kSightingsHeader) +
                                               "\n2026-12-31T00:00:00Z,Polaris,,,1,2\n");
  r = run_lazo("align --sightings " + below + " --mount " + toml + " --station -34.6,-58.5");
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find(below + ":2: Polaris is below the horizon at 2026-12-31T00:00:00Z"),
            std::string::npos)
      << r.err;
  // Two sightings cannot determine a model.
  lazo::test::SyntheticNight n;
  n.truth = kTruth;
  n.count = 1;
  const std::string one = write("one.csv", lazo::test::synthetic_sightings_csv(n));
  r = run_lazo("align --sightings " + one + " --mount " + toml + " --station " + n.station);
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("lazo: fit: too few sightings"), std::string::npos) << r.err;
  // --rotator with --sightings, --write without.
  r = run_lazo("align --sightings " + one + " --mount " + toml + " --station " + n.station +
               " --rotator hamlib:1");
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("--sightings excludes --rotator"), std::string::npos) << r.err;
  r = run_lazo("align --mount " + toml + " --station " + n.station + " --rotator hamlib:1 --write");
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("--write excludes --rotator"), std::string::npos) << r.err;
}

}  // namespace
