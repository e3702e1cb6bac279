// Element age (issue 15 section 1): every command that computes from elements checks their age
// at the requested times -- a warning past the soft limit, a refusal (exit 2) past the hard one
// unless --allow-old-elements -- and the pass outputs carry the age. data/reference.tle holds
// the ISS at epoch 2022-08-22T19:19:25.6Z and ARSAT-2 (geostationary) at 2022-07-23T11:25:42Z.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "tools/cli_runner.hpp"

using lazo::test::run_lazo;
using lazo::test::write_temp;

namespace {
const std::string kRef = std::string(LAZO_SOURCE_DIR) + "/data/reference.tle";
const std::string kToml = std::string(LAZO_SOURCE_DIR) + "/data/lazo.toml";
const std::string kMounts = std::string(LAZO_SOURCE_DIR) + "/data/mounts.toml";
const std::string kIss = "passes --elements " + kRef + " --sat iss --station -34.6,-58.5 --format csv";

bool has(const std::string& s, const std::string& what) { return s.find(what) != std::string::npos; }
}  // namespace

TEST(CliElementAge, FreshElementsSayNothing) {
  const auto r = run_lazo(kIss + " --from 2022-08-22T19:19:26Z --hours 24");
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_FALSE(has(r.err, "old at")) << r.err;
}

TEST(CliElementAge, PastTheSoftLimitAWarningWithTheExpectedError) {
  // 2022-08-26T00:00Z .. +1 d: 4.2 d at the end of the window, past the 3 d LEO soft limit.
  const auto r = run_lazo(kIss + " --from 2022-08-26T00:00:00Z --days 1");
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_TRUE(has(r.err, "lazo: warning: ISS (ZARYA) (25544): elements 4.19 d old at 2022-08-27T00:00:00Z (soft limit 3 d for LEO)"))
      << r.err;
  // dP(age) of data/dp-age.csv's ISS band: 0.5142 + 1.17992e-05 * (4.195 * 24)^3 = 12.6 km.
  EXPECT_TRUE(has(r.err, "expected position error ~13 km (dP(age), ISS band)")) << r.err;
  EXPECT_GT(lazo::test::count_lines(r.out), 5);
}

TEST(CliElementAge, PastTheHardLimitRefusedNamingTheWayOut) {
  const auto r = run_lazo(kIss + " --from 2024-01-01T00:00:00Z --days 1");
  EXPECT_EQ(r.rc, 2);
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_TRUE(has(r.err, "ISS (ZARYA) (25544): elements 497.2 d old at 2024-01-02T00:00:00Z, past the 30 d limit for LEO")) << r.err;
  EXPECT_TRUE(has(r.err, "expected position error > 4405 km")) << r.err;  // the model at its 30 d end
  EXPECT_TRUE(has(r.err, "lazo fetch --catnr 25544")) << r.err;
  EXPECT_TRUE(has(r.err, "--elements FILE")) << r.err;
  EXPECT_TRUE(has(r.err, "--allow-old-elements")) << r.err;
  // The age is |t - epoch|: a window long before the epoch is as old.
  const auto before = run_lazo(kIss + " --from 2022-06-01T00:00:00Z --days 1");
  EXPECT_EQ(before.rc, 2);
  EXPECT_TRUE(has(before.err, "elements -82.8 d old")) << before.err;

  const auto allowed = run_lazo(kIss + " --from 2024-01-01T00:00:00Z --days 1 --allow-old-elements");
  ASSERT_EQ(allowed.rc, 0) << allowed.err;
  EXPECT_TRUE(has(allowed.err, "lazo: warning: ISS (ZARYA) (25544): elements 497.2 d old at 2024-01-02T00:00:00Z (past the 30 d "
                               "limit for LEO, allowed by --allow-old-elements)"))
      << allowed.err;
}

TEST(CliElementAge, EveryCommandChecks) {
  const std::string st = " --station -34.6,-58.5 --dut1 0";
  const std::string out = ::testing::TempDir() + "element_age_plan.lzp";
  for (const std::string& cmd :
       {"look --elements " + kRef + " --sat iss" + st + " --from 2022-10-15T12:00:00Z --to 2022-10-15T12:01:00Z --step-ms 1000",
        // next: every set too old, refused for the oldest (ARSAT-2, past the 90 d deep-space limit)
        "next --elements " + kRef + st + " --from 2023-01-01T00:00:00Z",
        "plan --elements " + kRef + " --sat iss" + st + " --pass-at 2022-10-15T12:00:00Z --mount labosat --config " + kMounts +
            " -o " + out,
        "budget --elements " + kRef + " --sat iss" + st + " --pass-at 2022-10-15T12:00:00Z",
        "track --elements " + kRef + " --sat iss" + st + " --from 2022-10-15T12:00:00Z --rotator rotctld:127.0.0.1:1"}) {
    const auto r = run_lazo(cmd);
    EXPECT_EQ(r.rc, 2) << cmd << "\n" << r.err;
    EXPECT_TRUE(has(r.err, " d limit for ")) << cmd << "\n" << r.err;
    EXPECT_TRUE(has(r.err, "--allow-old-elements")) << cmd << "\n" << r.err;
  }
}

TEST(CliElementAge, LimitsFromTheConfig) {
  const std::string cfg = write_temp("element_age.toml",
                                     "[station.home]\nlatitude = -34.6\nlongitude = -58.5\n"
                                     "[elements]\nsoft_age_days_leo = 0.5\nhard_age_days_leo = 1\nhard_age_days_deep = 20\n");
  const std::string base = "passes --elements " + kRef + " --station home --config " + cfg + " --format csv";
  const auto r = run_lazo(base + " --sat iss --from 2022-08-23T12:00:00Z --hours 12");
  EXPECT_EQ(r.rc, 2);
  EXPECT_TRUE(has(r.err, "elements 1.19 d old at 2022-08-24T00:00:00Z, past the 1 d limit for LEO")) << r.err;
  const auto soft = run_lazo(base + " --sat iss --from 2022-08-23T00:00:00Z --hours 12");
  ASSERT_EQ(soft.rc, 0) << soft.err;
  EXPECT_TRUE(has(soft.err, "(soft limit 0.5 d for LEO)")) << soft.err;

  // A catalog: ARSAT-2, 30 d old, is past this config's 20 d deep-space limit and skipped with
  // one warning; the ISS passes are printed.
  const auto all = run_lazo(base + " --all --from 2022-08-22T19:19:26Z --hours 12");
  ASSERT_EQ(all.rc, 0) << all.err;
  EXPECT_TRUE(has(all.err, "1 of 2 element sets skipped: past the age limit (1 d LEO, 20 d deep space) at the requested times, "
                           "oldest ARSAT-2 (40941) 30.8 d old; --allow-old-elements keeps them"))
      << all.err;
  EXPECT_FALSE(has(all.out, "40941")) << all.out;
  EXPECT_TRUE(has(all.out, "25544")) << all.out;
  const auto kept = run_lazo(base + " --all --from 2022-08-22T19:19:26Z --hours 12 --allow-old-elements");
  ASSERT_EQ(kept.rc, 0) << kept.err;
  EXPECT_TRUE(has(kept.out, "40941")) << kept.out;
}

TEST(CliElementAge, OutputsCarryTheAge) {
  const std::string st = " --station -34.6,-58.5 --from 2022-08-25T00:00:00Z --hours 12";
  const auto j = run_lazo("passes --elements " + kRef + " --sat iss" + st + " --format json");
  ASSERT_EQ(j.rc, 0) << j.err;
  const auto doc = nlohmann::json::parse(j.out);
  ASSERT_FALSE(doc.empty());
  ASSERT_TRUE(doc[0]["elements_age_days"].is_number());
  EXPECT_GT(doc[0]["elements_age_days"].get<double>(), 2.2);
  EXPECT_LT(doc[0]["elements_age_days"].get<double>(), 2.8);
  const auto t = run_lazo("passes --elements " + kRef + " --sat iss" + st);
  ASSERT_EQ(t.rc, 0) << t.err;
  EXPECT_TRUE(has(t.out, "  age_d  flags")) << t.out;
}

// ---- One bad set in a catalog (issue 15 section 1, second item) ------------------------------

namespace {
// reference.tle with ARSAT-2's line 1 checksum wrong (line 5, column 69).
std::string one_bad_file() {
  std::string t = lazo::test::slurp(kRef);
  const std::size_t p = t.find(" 0  9998\n");
  EXPECT_NE(p, std::string::npos);
  t[p + 7] = '0';
  return write_temp("onebad.tle", t);
}
}  // namespace

TEST(CliOneBadSet, SkippedWithOneWarningTheOthersWork) {
  const std::string f = one_bad_file();
  const std::string st = " --station -34.6,-58.5 --from 2022-08-22T19:19:26Z --hours 3 --format csv";
  const auto r = run_lazo("passes --elements " + f + " --sat iss" + st);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_TRUE(has(r.err, "lazo: warning: 1 of 2 element sets skipped as unreadable (--strict refuses the file), " + f +
                             ":5:69: checksum: expected 8, got 0\n"))
      << r.err;
  EXPECT_TRUE(has(r.out, "25544,ISS (ZARYA)")) << r.out;
  const auto all = run_lazo("passes --elements " + f + " --all" + st);
  ASSERT_EQ(all.rc, 0) << all.err;
  EXPECT_TRUE(has(all.out, "25544")) << all.out;
  EXPECT_FALSE(has(all.out, "40941")) << all.out;
  const auto next = run_lazo("next --elements " + f + " --station -34.6,-58.5 --from 2022-08-22T19:19:26Z --format csv");
  ASSERT_EQ(next.rc, 0) << next.err;
  EXPECT_TRUE(has(next.err, "1 of 2 element sets skipped")) << next.err;
  for (const std::string& cmd : {"look --elements " + f + " --sat iss --station -34.6,-58.5 --from 2022-08-22T19:40:00Z --to "
                                 "2022-08-22T19:41:00Z --step-ms 10000",
                                 "budget --elements " + f + " --sat iss --station -34.6,-58.5 --pass-at 2022-08-22T19:45:00Z"}) {
    const auto c = run_lazo(cmd);
    EXPECT_EQ(c.rc, 0) << cmd << "\n" << c.err;
    EXPECT_TRUE(has(c.err, "1 of 2 element sets skipped")) << cmd << "\n" << c.err;
  }
}

TEST(CliOneBadSet, StrictRefusesTheFile) {
  const std::string f = one_bad_file();
  const auto r = run_lazo("passes --strict --elements " + f + " --sat iss --station -34.6,-58.5 --from 2022-08-22T19:19:26Z --hours 3");
  EXPECT_EQ(r.rc, 2);
  EXPECT_EQ(r.err, "lazo: " + f + ":5:69: checksum: expected 8, got 0\n");
}

TEST(CliOneBadSet, AskingForTheBadOneIsAnError) {
  const std::string f = one_bad_file();
  for (const std::string sel : {"40941", "arsat", "ARSAT-2"}) {
    const auto r = run_lazo("passes --elements " + f + " --sat " + sel + " --station -34.6,-58.5 --from 2022-08-22T19:19:26Z --hours 3");
    EXPECT_EQ(r.rc, 2) << sel;
    EXPECT_TRUE(has(r.err, "lazo: \"" + sel + "\": its element set was skipped as unreadable: " + f + ":5:69: checksum: expected 8, got 0"))
        << sel << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
}

// ---- An SGP4 failure inside the pass search window (issue 15 section 1, third item) ----------
// The 2022 ISS elements decay in SGP4 on 2029-09-29; the pass search samples minutes apart.

TEST(CliSgp4Failure, PassesBeforeItThenTheFirstFailingMillisecond) {
  const std::string st = " --station -34.6,-58.5 --from 2029-09-28T00:00:00Z --days 3 --allow-old-elements --format csv";
  const auto r = run_lazo("passes --elements " + kRef + " --sat iss" + st);
  EXPECT_EQ(r.rc, 1) << r.err;  // a runtime failure, not bad input
  EXPECT_TRUE(has(r.out, "25544,ISS (ZARYA),2029-09-28T05:46:47.598Z")) << r.out;  // the pass before it
  EXPECT_TRUE(has(r.err, "lazo: ISS (ZARYA) (25544): SGP4 fails from 2029-09-29T04:57:09.457Z: decayed (radius below 1 earth "
                         "radius); no passes searched after it\n"))
      << r.err;
  // Independently: SGP4 is fine 1 ms before and fails at the instant named.
  const auto p = run_lazo("propagate --elements " + kRef +
                          " --sat iss --from 2029-09-29T04:57:09.456Z --to 2029-09-29T04:57:09.457Z --step 0.001");
  ASSERT_EQ(p.rc, 0) << p.err;
  EXPECT_TRUE(has(p.out, "2029-09-29T04:57:09.456000Z")) << p.out;
  const std::size_t before = p.out.find("2029-09-29T04:57:09.456000Z");
  const std::size_t at = p.out.find("2029-09-29T04:57:09.457000Z");
  ASSERT_NE(at, std::string::npos) << p.out;
  const std::string row_before = p.out.substr(before, p.out.find('\n', before) - before);
  const std::string row_at = p.out.substr(at, p.out.find('\n', at) - at);
  EXPECT_EQ(row_before.substr(row_before.rfind(',')), ",0") << row_before;
  EXPECT_NE(row_at.substr(row_at.rfind(',')), ",0") << row_at;
}

TEST(CliSgp4Failure, ACatalogGoesOnWithoutIt) {
  const auto r = run_lazo("passes --elements " + kRef +
                          " --all --station -34.6,-58.5 --from 2029-09-28T00:00:00Z --days 3 --allow-old-elements --format csv");
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_TRUE(has(r.out, "40941,ARSAT-2")) << r.out;
  EXPECT_TRUE(has(r.err, "lazo: warning: 1 of 2 objects skipped from their SGP4 failure on; first: ISS (ZARYA) (25544): SGP4 fails "
                         "from 2029-09-29T04:57:09.457Z"))
      << r.err;
}
