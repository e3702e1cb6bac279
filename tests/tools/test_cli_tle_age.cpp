// `lazo tle-age` on a synthetic history the test writes (tools/tle_history.hpp: the reference ISS
// element set repeated at other epochs, the sets disagreeing only through SGP4's secular terms):
// the bookkeeping of pairs, signs and bins, and the --plot files.
#include <gtest/gtest.h>

#include <unistd.h>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "tools/cli_runner.hpp"
#include "tools/png_check.hpp"
#include "tools/tle_history.hpp"

using lazo::test::run_lazo;
using lazo::test::write_temp;

namespace {

std::string history(int count, double step_h) { return lazo::test::iss_history_csv(count, step_h); }

}  // namespace

TEST(CliTleAge, PairsBinsAndModel) {
  const std::string f = write_temp("hist.csv", history(13, 4.0));  // every 4 h over 2 days
  const auto r = run_lazo("tle-age " + f + " --format json --bins=-50,-10,0,10,50");
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["element_sets"], 13);
  EXPECT_EQ(j["pairs"], 13 * 12);  // every ordered pair (ages up to 48 h < 720 h)
  const auto& b = j["bins"];
  ASSERT_EQ(b.size(), 4u);
  // Symmetric: each forward pair has its backward twin.
  EXPECT_EQ(b[0]["count"], b[3]["count"]);
  EXPECT_EQ(b[1]["count"], b[2]["count"]);
  EXPECT_EQ(b[1]["count"].get<int>() + b[0]["count"].get<int>(), 13 * 12 / 2);
  // The sets differ (SGP4's secular drift of node/perigee is not in the copied elements):
  // the difference grows with the age and is mostly along-track.
  EXPECT_GT(b[3]["median_km"].get<double>(), b[2]["median_km"].get<double>());
  EXPECT_GT(b[2]["median_km"].get<double>(), 0.0);
  EXPECT_LT(b[2]["median_age_h"].get<double>(), 10.0);
  EXPECT_GT(b[2]["median_age_h"].get<double>(), 0.0);
  EXPECT_LT(b[1]["median_age_h"].get<double>(), 0.0);
  EXPECT_GE(j["model"]["bins"].get<int>(), 2);
  EXPECT_EQ(j["reference_design"].size(), 3u);
  EXPECT_EQ(j["reference_design"][2]["reference_km"], 8.1);
}

TEST(CliTleAge, CsvOutputsAndErrors) {
  const std::string f = write_temp("hist2.csv", history(5, 6.0));
  const std::string csv = ::testing::TempDir() + "age_bins.csv",
                    pairs = ::testing::TempDir() + "age_pairs.csv";
  const auto r = run_lazo("tle-age " + f + " --csv " + csv + " --pairs-csv " + pairs +
                          " --max-age-h 13");
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("model       dP(age)"), std::string::npos) << r.out;
  const std::string p = lazo::test::slurp(pairs);
  EXPECT_EQ(lazo::test::count_lines(p), 1 + 14);  // |age| <= 13 h: 4 + 3 pairs each way at 6 / 12 h
  // Radial/along/cross recombine into the total.
  const auto nl = p.find('\n');
  double age = 0, rad = 0, alo = 0, crs = 0, tot = 0;
  ASSERT_EQ(std::sscanf(p.c_str() + nl + 1, "%*[^,],%*[^,],%lf,%lf,%lf,%lf,%lf", &age, &rad, &alo,
                        &crs, &tot),
            5);
  EXPECT_NEAR(std::sqrt(rad * rad + alo * alo + crs * crs), tot, 2e-4);
  EXPECT_GT(lazo::test::count_lines(lazo::test::slurp(csv)), 5);
  const std::string one = write_temp("one.csv", history(1, 1.0));
  const auto e = run_lazo("tle-age " + one);
  EXPECT_EQ(e.rc, 2);
  EXPECT_NE(e.err.find("no pair"), std::string::npos) << e.err;
  EXPECT_EQ(run_lazo("tle-age " + f + " --bins 5,1").rc, 2);
}

// --plot: the file type follows the extension, the PNG has the figure's size and its data drawn
// (the pair dots and the bin-median line, counted by colour), the table names the plot; a
// history too short for pairs writes no plot.
TEST(CliTleAge, PlotFilesByExtension) {
  const std::string f = write_temp("hist_plot.csv", history(13, 4.0));
  const std::string base = ::testing::TempDir() + "tle_age_plot_" + std::to_string(::getpid());
  for (const char* ext : {"png", "svg", "pdf"}) {
    const std::string plot = base + "." + ext;
    std::remove(plot.c_str());
    const auto r = run_lazo("tle-age " + f + " --plot " + plot);
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_NE(r.out.find("plot        " + plot), std::string::npos) << r.out;
    const std::string d = lazo::test::slurp(plot);
    if (std::string(ext) == "png") {
      const auto png = lazo::test::bytes_of(d);
      lazo::test::expect_png(png, 1200, 760);
      using lazo::host::plot::palette;
      const std::size_t dots = lazo::test::count_colour(png, lazo::test::on_white(palette(4), 0.30),
                                                        6);
      const std::size_t median = lazo::test::count_colour(png, palette(0), 30);
      EXPECT_GT(dots, 100u);    // 78 forward pairs x 4 panels, dots of radius 1.3 (partly
                                // overlapping); none in an empty frame
      EXPECT_GT(median, 300u);  // the forward bins' median line across the panels
    } else if (std::string(ext) == "svg") {
      EXPECT_NE(d.find("<svg"), std::string::npos);
      EXPECT_NE(d.find("</svg>"), std::string::npos);
      EXPECT_GT(d.size(), 20000u) << "an SVG without its data";
    } else {
      EXPECT_EQ(d.rfind("%PDF-", 0), 0u);
      EXPECT_GT(d.size(), 5000u);
    }
    std::remove(plot.c_str());
  }
  const std::string one = write_temp("one_plot.csv", history(1, 1.0));
  const auto e = run_lazo("tle-age " + one + " --plot " + base + ".png");
  EXPECT_EQ(e.rc, 2);
  EXPECT_FALSE(std::ifstream(base + ".png").good());
}
