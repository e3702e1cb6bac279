// Element age: every command that computes from elements checks their age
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
const std::string kIss = "passes --elements " + kRef +
                         " --sat iss --station -34.6,-58.5 --format csv";

bool has(const std::string& s, const std::string& what) {
  return s.find(what) != std::string::npos;
}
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
  EXPECT_TRUE(has(r.err,
                  "lazo: warning: ISS (ZARYA) (25544): elements 4.19 d old at 2022-08-27T00:00:00Z "
                  "(soft limit 3 d for LEO)"))
      << r.err;
  // dP(age) of data/dp-age.csv's ISS band: 0.5142 + 1.17992e-05 * (4.195 * 24)^3 = 12.6 km.
  EXPECT_TRUE(has(r.err, "expected position error ~13 km (dP(age), ISS band)")) << r.err;
  EXPECT_GT(lazo::test::count_lines(r.out), 5);
}

TEST(CliElementAge, PastTheHardLimitRefusedNamingTheWayOut) {
  const auto r = run_lazo(kIss + " --from 2024-01-01T00:00:00Z --days 1");
  EXPECT_EQ(r.rc, 2);
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_TRUE(has(r.err,
                  "ISS (ZARYA) (25544): elements 497.2 d old at 2024-01-02T00:00:00Z, past the 30 "
                  "d limit for LEO"))
      << r.err;
  EXPECT_TRUE(has(r.err, "expected position error > 4405 km"))
      << r.err;  // the model at its 30 d end
  EXPECT_TRUE(has(r.err, "lazo fetch --catnr 25544")) << r.err;
  EXPECT_TRUE(has(r.err, "--elements FILE")) << r.err;
  EXPECT_TRUE(has(r.err, "--allow-old-elements")) << r.err;
  // The age is |t - epoch|: a window long before the epoch is as old.
  const auto before = run_lazo(kIss + " --from 2022-06-01T00:00:00Z --days 1");
  EXPECT_EQ(before.rc, 2);
  EXPECT_TRUE(has(before.err, "elements -82.8 d old")) << before.err;

  const auto allowed = run_lazo(kIss +
                                " --from 2024-01-01T00:00:00Z --days 1 --allow-old-elements");
  ASSERT_EQ(allowed.rc, 0) << allowed.err;
  EXPECT_TRUE(has(allowed.err,
                  "lazo: warning: ISS (ZARYA) (25544): elements 497.2 d old at "
                  "2024-01-02T00:00:00Z (past the 30 d "
                  "limit for LEO, allowed by --allow-old-elements)"))
      << allowed.err;
}

TEST(CliElementAge, EveryCommandChecks) {
  const std::string st = " --station -34.6,-58.5 --dut1 0";
  const std::string out = ::testing::TempDir() + "element_age_plan.lzp";
  for (const std::string& cmd :
       {"look --elements " + kRef + " --sat iss" + st +
            " --from 2022-10-15T12:00:00Z --to 2022-10-15T12:01:00Z --step-ms 1000",
        // next: every set too old, refused for the oldest (ARSAT-2, past the 90 d deep-space limit)
        "next --elements " + kRef + st + " --from 2023-01-01T00:00:00Z",
        "plan --elements " + kRef + " --sat iss" + st +
            " --pass-at 2022-10-15T12:00:00Z --mount labosat --config " + kMounts + " -o " + out,
        "budget --elements " + kRef + " --sat iss" + st + " --pass-at 2022-10-15T12:00:00Z",
        "track --elements " + kRef + " --sat iss" + st +
            " --from 2022-10-15T12:00:00Z --rotator rotctld:127.0.0.1:1"}) {
    const auto r = run_lazo(cmd);
    EXPECT_EQ(r.rc, 2) << cmd << "\n" << r.err;
    EXPECT_TRUE(has(r.err, " d limit for ")) << cmd << "\n" << r.err;
    EXPECT_TRUE(has(r.err, "--allow-old-elements")) << cmd << "\n" << r.err;
  }
}

TEST(CliElementAge, LimitsFromTheConfig) {
  const std::string cfg = write_temp(
      "element_age.toml",
      "[station.home]\nlatitude = -34.6\nlongitude = -58.5\n"
      "[elements]\nsoft_age_days_leo = 0.5\nhard_age_days_leo = 1\nhard_age_days_deep = 20\n");
  const std::string base = "passes --elements " + kRef + " --station home --config " + cfg +
                           " --format csv";
  const auto r = run_lazo(base + " --sat iss --from 2022-08-23T12:00:00Z --hours 12");
  EXPECT_EQ(r.rc, 2);
  EXPECT_TRUE(has(r.err, "elements 1.19 d old at 2022-08-24T00:00:00Z, past the 1 d limit for LEO"))
      << r.err;
  const auto soft = run_lazo(base + " --sat iss --from 2022-08-23T00:00:00Z --hours 12");
  ASSERT_EQ(soft.rc, 0) << soft.err;
  EXPECT_TRUE(has(soft.err, "(soft limit 0.5 d for LEO)")) << soft.err;

  // A catalog: ARSAT-2, 30 d old, is past this config's 20 d deep-space limit and skipped with
  // one warning; the ISS passes are printed.
  const auto all = run_lazo(base + " --all --from 2022-08-22T19:19:26Z --hours 12");
  ASSERT_EQ(all.rc, 0) << all.err;
  EXPECT_TRUE(has(all.err,
                  "1 of 2 element sets skipped: past the age limit (1 d LEO, 20 d deep space) at "
                  "the requested times, "
                  "oldest ARSAT-2 (40941) 30.8 d old; --allow-old-elements keeps them"))
      << all.err;
  EXPECT_FALSE(has(all.out, "40941")) << all.out;
  EXPECT_TRUE(has(all.out, "25544")) << all.out;
  const auto kept = run_lazo(base +
                             " --all --from 2022-08-22T19:19:26Z --hours 12 --allow-old-elements");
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

// ---- One bad set in a catalog -----------------------------------------------------------------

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
  const std::string st =
      " --station -34.6,-58.5 --from 2022-08-22T19:19:26Z --hours 3 --format csv";
  const auto r = run_lazo("passes --elements " + f + " --sat iss" + st);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_TRUE(
      has(r.err,
          "lazo: warning: 1 of 2 element sets skipped as unreadable (--strict refuses the file), " +
              f + ":5:69: checksum: expected 8, got 0\n"))
      << r.err;
  EXPECT_TRUE(has(r.out, "25544,ISS (ZARYA)")) << r.out;
  const auto all = run_lazo("passes --elements " + f + " --all" + st);
  ASSERT_EQ(all.rc, 0) << all.err;
  EXPECT_TRUE(has(all.out, "25544")) << all.out;
  EXPECT_FALSE(has(all.out, "40941")) << all.out;
  const auto next = run_lazo("next --elements " + f +
                             " --station -34.6,-58.5 --from 2022-08-22T19:19:26Z --format csv");
  ASSERT_EQ(next.rc, 0) << next.err;
  EXPECT_TRUE(has(next.err, "1 of 2 element sets skipped")) << next.err;
  for (const std::string& cmd :
       {"look --elements " + f +
            " --sat iss --station -34.6,-58.5 --from 2022-08-22T19:40:00Z --to "
            "2022-08-22T19:41:00Z --step-ms 10000",
        "budget --elements " + f +
            " --sat iss --station -34.6,-58.5 --pass-at 2022-08-22T19:45:00Z"}) {
    const auto c = run_lazo(cmd);
    EXPECT_EQ(c.rc, 0) << cmd << "\n" << c.err;
    EXPECT_TRUE(has(c.err, "1 of 2 element sets skipped")) << cmd << "\n" << c.err;
  }
}

// track, upload --elements and simulate read the file set by set too (a bad set of another
// object is skipped with the warning; --strict refuses the file).
TEST(CliOneBadSet, TrackUploadAndSimulateSkipItToo) {
  const std::string f = one_bad_file();
  const std::string st = " --station -34.6,-58.5";
  const std::string mounts = std::string(LAZO_SOURCE_DIR) + "/data/mounts.toml";
  const std::string plan = write_temp("onebad_plan.lzp", "");
  const auto p = run_lazo("plan --elements " + kRef + " --sat iss" + st +
                          " --pass-at 2022-08-22T19:45:00Z --mount " + mounts + " -o " + plan);
  ASSERT_EQ(p.rc, 0) << p.err;
  struct Case {
    std::string cmd;
    int rc;  // without --strict: what the command does after reading (the pass is over; no board;
             // simulated)
    std::string then;  // on stderr after the warning
  };
  const std::vector<Case> cases = {
      {"track --elements " + f + " --sat iss" + st +
           " --pass-at 2022-08-22T19:45:00Z --from 2022-08-23T00:00:00Z --rotator hamlib:1",
       2, "ended 4 h 10 min before --from"},
      {"upload --elements " + f + " --sat iss" + st + " --mount " + mounts + " --tcp 127.0.0.1:1",
       1, "cannot connect"},
      {"simulate " + plan + " --elements " + f, 0, ""},
  };
  for (const Case& c : cases) {
    const auto r = run_lazo(c.cmd);
    EXPECT_EQ(r.rc, c.rc) << c.cmd << "\n" << r.err;
    EXPECT_TRUE(has(
        r.err,
        "lazo: warning: 1 of 2 element sets skipped as unreadable (--strict refuses the file), " +
            f + ":5:69: checksum"))
        << c.cmd << "\n"
        << r.err;
    EXPECT_TRUE(has(r.err, c.then)) << c.cmd << "\n" << r.err;
    const auto strict = run_lazo(c.cmd + " --strict");
    EXPECT_EQ(strict.rc, 2) << c.cmd;
    EXPECT_EQ(strict.err, "lazo: " + f + ":5:69: checksum: expected 8, got 0\n") << c.cmd;
  }
}

TEST(CliOneBadSet, StrictRefusesTheFile) {
  const std::string f = one_bad_file();
  const auto r = run_lazo("passes --strict --elements " + f +
                          " --sat iss --station -34.6,-58.5 --from 2022-08-22T19:19:26Z --hours 3");
  EXPECT_EQ(r.rc, 2);
  EXPECT_EQ(r.err, "lazo: " + f + ":5:69: checksum: expected 8, got 0\n");
}

TEST(CliOneBadSet, AskingForTheBadOneIsAnError) {
  const std::string f = one_bad_file();
  for (const std::string sel : {"40941", "arsat", "ARSAT-2"}) {
    const auto r = run_lazo("passes --elements " + f + " --sat " + sel +
                            " --station -34.6,-58.5 --from 2022-08-22T19:19:26Z --hours 3");
    EXPECT_EQ(r.rc, 2) << sel;
    EXPECT_TRUE(has(r.err, "lazo: \"" + sel + "\": its element set was skipped as unreadable: " +
                               f + ":5:69: checksum: expected 8, got 0"))
        << sel << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
}

// ---- An SGP4 failure inside the pass search window -------------------------------------------
// The 2022 ISS elements decay in SGP4 on 2029-09-29; the pass search samples minutes apart.

TEST(CliSgp4Failure, PassesBeforeItThenTheFirstFailingMillisecond) {
  const std::string st =
      " --station -34.6,-58.5 --from 2029-09-28T00:00:00Z --days 3 --allow-old-elements --format "
      "csv";
  const auto r = run_lazo("passes --elements " + kRef + " --sat iss" + st);
  EXPECT_EQ(r.rc, 1) << r.err;  // a runtime failure, not bad input
  EXPECT_TRUE(has(r.out, "25544,ISS (ZARYA),2029-09-28T05:46:47.598Z"))
      << r.out;  // the pass before it
  EXPECT_TRUE(has(r.err,
                  "lazo: ISS (ZARYA) (25544): SGP4 fails from 2029-09-29T04:57:09.457Z: decayed "
                  "(radius below 1 earth "
                  "radius); no passes searched after it\n"))
      << r.err;
  // Independently: SGP4 is fine 1 ms before and fails at the instant named.
  const auto p = run_lazo(
      "propagate --elements " + kRef +
      " --sat iss --from 2029-09-29T04:57:09.456Z --to 2029-09-29T04:57:09.457Z --step 0.001 "
      "--allow-old-elements --status-rows");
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
                          " --all --station -34.6,-58.5 --from 2029-09-28T00:00:00Z --days 3 "
                          "--allow-old-elements --format csv");
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_TRUE(has(r.out, "40941,ARSAT-2")) << r.out;
  EXPECT_TRUE(has(r.err,
                  "lazo: warning: 1 of 2 objects skipped from their SGP4 failure on; first: ISS "
                  "(ZARYA) (25544): SGP4 fails "
                  "from 2029-09-29T04:57:09.457Z"))
      << r.err;
}

// ---- The rest of section 1: propagate and simulate check the age; OMM catalogs skip a bad
// record; an SGP4 failure outside `passes` names its first instant to 1 ms (exit 1) -----------

namespace {
const std::string kSt = " --station -34.6,-58.5 --dut1 0";
// The 2022 ISS elements of data/reference.tle decay in SGP4 from 2029-09-29T04:57:09.457Z (the
// passes tests above); SGP4 works again from 04:58:50 (an eccentric orbit grazing the Earth).
const std::string kDecayLine =
    "ISS (ZARYA) (25544): SGP4 fails from 2029-09-29T04:57:09.457Z: decayed (radius below 1 earth "
    "radius)";

// tests/data/elements/synthetic.FORMAT with ARSAT 2's eccentricity (0.0001518, unique in each
// file) made unreadable.
std::string omm_one_bad(const std::string& ext, const std::string& bad) {
  std::string t = lazo::test::slurp(std::string(LAZO_SOURCE_DIR) +
                                    "/tests/data/elements/synthetic." + ext);
  const std::size_t p = t.find("0001518");
  EXPECT_NE(p, std::string::npos) << ext;
  EXPECT_EQ(t.find("0001518", p + 1), std::string::npos) << ext;
  std::size_t b = p, e = p + 7;
  while (b > 0 && (t[b - 1] == '.' || t[b - 1] == '0'))
    --b;  // the whole number, ".0001518" or "0.0001518"
  t.replace(b, e - b, bad);
  return write_temp("onebad_omm." + ext, t);
}

std::string plan_of_reference_pass() {
  static const std::string p = [] {
    const std::string out = ::testing::TempDir() + "element_age_sim_" + std::to_string(::getpid()) +
                            ".lzp";
    const auto r = run_lazo("plan --elements " + kRef + " --sat iss" + kSt +
                            " --pass-at 2022-08-22T19:45:00Z --mount labosat --config " + kMounts +
                            " -o " + out);
    EXPECT_EQ(r.rc, 0) << r.err;
    return out;
  }();
  return p;
}
}  // namespace

TEST(CliElementAge, PropagateChecksTheAgeAtTheGridEnds) {
  const std::string base = "propagate --elements " + kRef + " --sat iss";
  const auto old = run_lazo(base +
                            " --from 2024-01-01T00:00:00Z --to 2024-01-01T00:10:00Z --step 60");
  EXPECT_EQ(old.rc, 2);
  EXPECT_TRUE(old.out.empty()) << old.out;
  EXPECT_TRUE(has(old.err,
                  "ISS (ZARYA) (25544): elements 496.2 d old at 2024-01-01T00:10:00Z, past the 30 "
                  "d limit for LEO"))
      << old.err;
  EXPECT_TRUE(has(old.err, "--allow-old-elements")) << old.err;
  const auto allowed = run_lazo(
      base +
      " --from 2024-01-01T00:00:00Z --to 2024-01-01T00:10:00Z --step 60 --allow-old-elements");
  ASSERT_EQ(allowed.rc, 0) << allowed.err;
  EXPECT_TRUE(has(allowed.err, "allowed by --allow-old-elements")) << allowed.err;
  EXPECT_EQ(lazo::test::count_lines(allowed.out), 12);
  // --tsince: the age is the minutes since the epoch (the tsince_min column): 4 d warns, 31 d is
  // refused.
  const auto soft = run_lazo(base + " --tsince 0:5760:1440");
  ASSERT_EQ(soft.rc, 0) << soft.err;
  EXPECT_TRUE(has(soft.err, "elements 4.00 d old at 2022-08-26T19:19:26Z (soft limit 3 d for LEO)"))
      << soft.err;
  const auto hard = run_lazo(base + " --tsince 0:44640:1440");
  EXPECT_EQ(hard.rc, 2);
  EXPECT_TRUE(has(hard.err, "elements 31.0 d old")) << hard.err;
  // Limits from --config, as every command.
  const std::string cfg = write_temp(
      "propagate_age.toml", "[elements]\nsoft_age_days_leo = 0.001\nhard_age_days_leo = 0.002\n");
  const auto tight = run_lazo(base + " --tsince 0:10:5 --config " + cfg);
  EXPECT_EQ(tight.rc, 2);
  EXPECT_TRUE(has(tight.err, "past the 0.002 d limit for LEO")) << tight.err;
}

TEST(CliElementAge, SimulateChecksThePlansElementsOverItsSpan) {
  // The reference pass is 0.02 d after the epoch: past a 0.01 d limit.
  const std::string cfg = write_temp(
      "simulate_age.toml", "[elements]\nsoft_age_days_leo = 0.005\nhard_age_days_leo = 0.01\n");
  const std::string base = "simulate " + plan_of_reference_pass() + " --elements " + kRef +
                           " --config " + cfg;
  const auto r = run_lazo(base);
  EXPECT_EQ(r.rc, 2);
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_TRUE(has(r.err, "ISS (ZARYA) (25544): elements 0.0") &&
              has(r.err, "past the 0.01 d limit for LEO"))
      << r.err;
  EXPECT_TRUE(has(r.err, "--allow-old-elements")) << r.err;
  const std::string report = ::testing::TempDir() + "element_age_sim_" +
                             std::to_string(::getpid()) + ".json";
  const auto ok = run_lazo(base + " --allow-old-elements --report " + report);
  ASSERT_EQ(ok.rc, 0) << ok.err;
  EXPECT_TRUE(has(ok.err, "allowed by --allow-old-elements")) << ok.err;
  EXPECT_TRUE(has(ok.out, "elements    epoch 2022-08-22T19:19:26.084Z, 0.02 d old at TCA\n"))
      << ok.out;
  const auto j = nlohmann::json::parse(lazo::test::slurp(report));
  EXPECT_EQ(j["elements_epoch_utc"], "2022-08-22T19:19:26.084928Z");
  EXPECT_NEAR(j["elements_age_days"].get<double>(), 0.0188, 0.002);
  std::remove(report.c_str());
}

TEST(CliOneBadSet, OmmCatalogsSkipABadRecordToo) {
  struct Format {
    std::string ext, bad, where;
  };
  // Where each reader points: CSV the row, JSON line:column of the key (and the record index),
  // XML line:column of the element.
  for (const Format& f :
       {Format{"csv", ".00x1518", ":3: ECCENTRICITY: expected a number, got \".00x1518\""},
        Format{"json", "\"fast\"",
               ":26:9: ECCENTRICITY: expected a number, got \"fast\" (record 1)"},
        Format{"xml", ".00x1518", ": ECCENTRICITY: expected a number, got \".00x1518\""}}) {
    const std::string file = omm_one_bad(f.ext, f.bad);
    const std::string st = kSt + " --from 2022-08-22T19:19:26Z --hours 3 --format csv";
    const auto r = run_lazo("passes --elements " + file + " --sat iss" + st);
    ASSERT_EQ(r.rc, 0) << f.ext << ": " << r.err;
    EXPECT_TRUE(has(
        r.err,
        "lazo: warning: 1 of 6 element sets skipped as unreadable (--strict refuses the file), " +
            file))
        << r.err;
    EXPECT_TRUE(has(r.err, f.where)) << r.err;
    EXPECT_TRUE(has(r.out, "25544,ISS (ZARYA)")) << r.out;
    const auto strict = run_lazo("passes --strict --elements " + file + " --sat iss" + st);
    EXPECT_EQ(strict.rc, 2) << f.ext;
    EXPECT_TRUE(has(strict.err, file) && has(strict.err, "ECCENTRICITY: expected a number"))
        << strict.err;
    EXPECT_EQ(lazo::test::count_lines(strict.err), 1) << strict.err;
    // Asking for the bad record by id or by name is an error quoting why.
    for (const std::string sel : {"40941", "'ARSAT 2'"}) {
      const auto bad = run_lazo("passes --elements " + file + " --sat " + sel + st);
      EXPECT_EQ(bad.rc, 2) << f.ext << " " << sel;
      EXPECT_TRUE(has(bad.err, "its element set was skipped as unreadable: " + file))
          << f.ext << " " << sel << ": " << bad.err;
    }
  }
}

TEST(CliSgp4Failure, LookPrintsTheRowsBeforeItThenOneLine) {
  const std::string base =
      "look --elements " + kRef + " --sat iss" + kSt +
      " --from 2029-09-29T04:57:00Z --to 2029-09-29T04:58:00Z --step-ms 5000 --allow-old-elements";
  const auto r = run_lazo(base);
  EXPECT_EQ(r.rc, 1) << r.err;
  EXPECT_EQ(lazo::test::count_lines(r.out), 3) << r.out;  // header, 04:57:00, 04:57:05
  EXPECT_TRUE(has(r.out, "\n2029-09-29T04:57:05.000Z,")) << r.out;
  EXPECT_TRUE(has(r.err, "lazo: " + kDecayLine + "; no rows after it\n")) << r.err;
  const auto j = run_lazo(base + " --format json");
  EXPECT_EQ(j.rc, 1);
  EXPECT_EQ(nlohmann::json::parse(j.out).size(), 2u) << j.out;  // still valid JSON
}

TEST(CliSgp4Failure, PropagateStopsAtItUnlessStatusRows) {
  const std::string base =
      "propagate --elements " + kRef +
      " --from 2029-09-29T04:56:00Z --to 2029-09-29T05:00:00Z --step 30 --allow-old-elements";
  const auto r = run_lazo(base + " --sat iss");
  EXPECT_EQ(r.rc, 1) << r.err;
  EXPECT_EQ(lazo::test::count_lines(r.out), 4) << r.out;  // header, 04:56:00, :30, 04:57:00
  EXPECT_TRUE(has(r.err, "lazo: " + kDecayLine +
                             "; no rows after it (--status-rows writes them with their status)\n"))
      << r.err;
  // A catalog: the object's rows stop there, the others go on (exit 0, one warning).
  const auto all = run_lazo(base + " --all");
  ASSERT_EQ(all.rc, 0) << all.err;
  EXPECT_EQ(lazo::test::count_lines(all.out), 1 + 3 + 9) << all.out;
  EXPECT_TRUE(has(all.err,
                  "lazo: warning: 1 of 2 objects cut at their SGP4 failure (--status-rows writes "
                  "the rows after it); first: " +
                      kDecayLine + "\n"))
      << all.err;
  // --status-rows: every sample, the failing ones with their code (6, the state kept).
  const auto rows = run_lazo(base + " --sat iss --status-rows");
  ASSERT_EQ(rows.rc, 0) << rows.err;
  EXPECT_EQ(lazo::test::count_lines(rows.out), 10) << rows.out;
  EXPECT_TRUE(has(rows.out, "2029-09-29T04:57:30.000000Z") && has(rows.out, ",6\n")) << rows.out;
}

TEST(CliSgp4Failure, NextLeavesTheFailingObjectOutWithAWarning) {
  // 04:00 .. 04:57 holds no ISS pass: its search reaches the failure; ARSAT-2 is up all along.
  const auto r = run_lazo(
      "next --elements " + kRef + kSt +
      " --from 2029-09-29T04:00:00Z --allow-old-elements --format csv --threads 1");
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_TRUE(has(r.out, "40941,ARSAT-2")) << r.out;
  EXPECT_TRUE(
      has(r.err, "lazo: warning: 1 of 2 objects skipped from their SGP4 failure on; first: " +
                     kDecayLine + "\n"))
      << r.err;
  // The ISS alone: nothing left, a runtime failure.
  const std::string iss = write_temp(
      "iss_only.tle", lazo::test::slurp(kRef).substr(0, lazo::test::slurp(kRef).find("ARSAT-2")));
  const auto alone = run_lazo("next --elements " + iss + kSt +
                              " --from 2029-09-29T04:00:00Z --allow-old-elements --format csv");
  EXPECT_EQ(alone.rc, 1) << alone.err;
  EXPECT_TRUE(has(alone.err, "lazo: " + kDecayLine + "; no pass searched after it\n")) << alone.err;
}

TEST(CliSgp4Failure, PassSearchOfPlanBudgetAndTrackNamesTheInstant) {
  const std::string out = ::testing::TempDir() + "sgp4_failure_plan.lzp";
  std::remove(out.c_str());
  struct Case {
    std::string cmd, opt;
  };
  for (const Case& c :
       {Case{"plan --elements " + kRef + " --sat iss" + kSt +
                 " --next --from 2029-09-29T04:00:00Z --mount labosat --config " + kMounts +
                 " -o " + out,
             "--next"},
        Case{"budget --elements " + kRef + " --sat iss" + kSt + " --pass-at 2029-09-29T04:30:00Z",
             "--pass-at"},
        Case{"track --elements " + kRef + " --sat iss" + kSt +
                 " --from 2029-09-29T04:00:00Z --rotator rotctld:127.0.0.1:1",
             "--next"}}) {
    const auto r = run_lazo(c.cmd + " --allow-old-elements");
    EXPECT_EQ(r.rc, 1) << c.cmd << "\n" << r.err;  // runtime, not bad input
    EXPECT_TRUE(has(r.err, "lazo: " + kDecayLine + " (in the pass search of " + c.opt + ")\n"))
        << c.cmd << "\n"
        << r.err;
  }
  EXPECT_FALSE(std::ifstream(out).good());
  // Without --allow-old-elements the age is the cause named (bad input, exit 2), not the decay.
  const auto old = run_lazo("budget --elements " + kRef + " --sat iss" + kSt +
                            " --pass-at 2029-09-29T04:30:00Z");
  EXPECT_EQ(old.rc, 2) << old.err;
  EXPECT_TRUE(has(old.err, "past the 30 d limit for LEO") && !has(old.err, "SGP4 fails"))
      << old.err;
}

TEST(CliSgp4Failure, SimulateRefusesATruthThatFailsInsideThePlan) {
  // Vallado's decaying test object 29141 (2006 elements) as the truth: SGP4 fails at once.
  const std::string truth =
      write_temp("decay_truth.tle",
                 "DECAYING\n"
                 "1 29141U 85108AA  06170.26783845  .99999999  00000-0  13519-0 0   718\n"
                 "2 29141  82.4288 273.4882 0015848 277.2124  83.9133 15.93343074  6828\n");
  const auto r = run_lazo("simulate " + plan_of_reference_pass() + " --elements " + kRef +
                          " --truth " + truth +
                          " --truth-sat 29141 --no-checksum --allow-old-elements");
  EXPECT_EQ(r.rc, 1) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_TRUE(has(r.err, "lazo: DECAYING (29141): SGP4 fails from 2022-08-22T19:") &&
              has(r.err, "(the truth element set, inside the plan); nothing simulated\n"))
      << r.err;
}
