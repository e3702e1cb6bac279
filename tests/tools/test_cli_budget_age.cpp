// `lazo budget --dp-age-h H --dp-age-model FILE`: the dP(age) growth of the band (data/dp-age.csv
// format, lazo/host/app/dp_age.hpp) added to the at-epoch dP.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "lazo/host/app/dp_age.hpp"
#include "lazo/host/io/errors.hpp"
#include "tools/cli_runner.hpp"

using lazo::test::run_lazo;
using lazo::test::write_temp;

namespace {
const std::string kSrc = LAZO_SOURCE_DIR;
const std::string kBase =
    "budget --elements " + kSrc + "/data/reference.tle --sat iss --station unsam --config " + kSrc +
    "/data/lazo.toml --pass-at 2022-08-22T19:45:00Z --dut1 -0.0214 --format json";
const std::string kCsv =
    "# test bands\n"
    "band,from_km,to_km,dp0_km,k_km,p,fit_bins,rms_ln,element_sets,pairs,source\n"
    "\"low\",400,430,0.5,0.01,2.0,10,0.1,100,1000,\"lazo tle-age x.csv\"\n"
    "\"high\",780,830,0.01,0.001,1.5,10,0.1,100,1000,\"lazo tle-age y.csv\"\n";
}  // namespace

TEST(CliBudgetAge, AddsTheBandGrowth) {
  const std::string f = write_temp("bands.csv", kCsv);
  const auto r = run_lazo(kBase + " --dp-age-h -20 --dp-age-model " + f);
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["settings"]["dp_km"].get<double>(), 2.34 + 0.01 * 400.0,
              1e-9);  // ISS apogee ~420 km: "low"
  EXPECT_NE(j["settings"]["dp"].get<std::string>().find("low band"), std::string::npos);
  // The shipped file parses and has the three bands.
  const auto bands = lazo::host::load_dp_age_csv(kSrc + "/data/dp-age.csv");
  EXPECT_EQ(bands.size(), 3u);
  bool outside = false;
  EXPECT_EQ(lazo::host::dp_age_band(bands, 500, &outside).from_km, 430);
  EXPECT_FALSE(outside);
  lazo::host::dp_age_band(bands, 2000, &outside);
  EXPECT_TRUE(outside);
}

TEST(CliBudgetAge, Errors) {
  const std::string f = write_temp("bands2.csv", kCsv);
  EXPECT_EQ(run_lazo(kBase + " --dp-age-h 5").rc, 2);
  EXPECT_EQ(run_lazo(kBase + " --dp-age-h 5 --dp-age-model " + f + " --dp-rsw-km 1,1,1").rc, 2);
  const std::string bad = write_temp("bands3.csv",
                                     "band,from_km,to_km,dp0_km,k_km,p\n\"x\",400,300,0,1,1\n");
  const auto r = run_lazo(kBase + " --dp-age-h 5 --dp-age-model " + bad);
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("bands3.csv:2"), std::string::npos) << r.err;
  EXPECT_THROW(lazo::host::parse_dp_age_csv("nope\n", "n.csv"), lazo::host::InputError);
}
