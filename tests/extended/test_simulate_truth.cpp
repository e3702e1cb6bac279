// `lazo simulate --truth` against the NASA ISS OEM (extended tier): a 2025-02-26 ISS pass over the
// reference station planned from the last CelesTrak element set before the OEM starts, simulated
// with the OEM as truth. The prediction term is what SGP4 + those elements miss (SOURCES.md: the
// 05:40:59 set is ~0.7 km off a day later); the chain terms are the same as with element truth.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "lazo/host/io/elements_io.hpp"
#include "tools/cli_runner.hpp"

using lazo::test::run_lazo;
using lazo::test::slurp;

TEST(simulate_truth, IssPassAgainstTheOem) {
  const std::string data = LAZO_DATA_DIR, src = LAZO_SOURCE_DIR;
  const auto sets = lazo::host::read_elements(data +
                                              "/tle-history-iss-omm-2024-09_2025-03/iss_tle.json");
  const char* cut = "2025-02-26T12:00:00Z";
  const lazo::Instant t_cut = *lazo::parse_iso8601(cut, 20);
  const lazo::ElementSet* last = nullptr;
  for (const auto& e : sets)
    if (e.epoch <= t_cut && (last == nullptr || e.epoch > last->epoch)) last = &e;
  ASSERT_NE(last, nullptr);
  const std::vector<lazo::ElementSet> one{*last};
  const std::string el = lazo::test::write_temp("iss_2025.json", lazo::host::format_omm_json(one));
  const std::string plan = ::testing::TempDir() + "iss_2025.lzp",
                    rep = ::testing::TempDir() + "iss_2025.json.report";
  auto r = run_lazo("plan --elements " + el + " --sat 25544 --station unsam --config " + src +
                    "/data/lazo.toml --next --from " + cut + " --mount " + src +
                    "/data/mounts.toml -o " + plan);
  ASSERT_EQ(r.rc, 0) << r.err;
  const std::string oem = data + "/truth-iss-nasa-oem-2025-02-26/ISS.OEM_J2K_EPH.xml";
  r = run_lazo("simulate " + plan + " --elements " + el + " --truth " + oem + " --report " + rep);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("OEM XML ephemeris"), std::string::npos) << r.out;
  const auto j = nlohmann::json::parse(slurp(rep));
  const double pred = j["contributions"]["prediction"]["max_deg"].get<double>();
  std::printf("  2025-02-26 pass vs OEM: prediction max %.4f deg, total max %.4f RMS %.4f deg\n",
              pred, j["error"]["total"]["max_deg"].get<double>(),
              j["error"]["total"]["rms_deg"].get<double>());
  // ~10 h old elements, ~1 km at 600-2000 km range: a few hundredths of a degree; without the
  // TEME->J2000 rotation it would be ~1 deg (23 km).
  EXPECT_GT(pred, 0.005);
  EXPECT_LT(pred, 0.15);
  // The chain's own terms are unchanged by the truth.
  EXPECT_LT(j["contributions"]["quantisation"]["max_deg"].get<double>(), 0.625 * 0.05625 * 1.4143);
  EXPECT_EQ(j["beam"]["inside_fraction"].get<double>(), 1.0);  // inside the budget's beam
}
