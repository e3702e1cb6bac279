// `lazo fetch` and `--elements celestrak:GROUP` against a local HTTP server (http_test_server.hpp)
// that serves element files generated here. Every failure must give one clear line and leave
// the cache byte-for-byte as it was.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "lazo/host/io/celestrak.hpp"
#include "lazo/host/io/elements_io.hpp"
#include "tools/cli_runner.hpp"
#include "tools/http_test_server.hpp"

using lazo::test::count_lines;
using lazo::test::HttpTestServer;
using lazo::test::run_lazo;
using lazo::test::slurp;
namespace fs = std::filesystem;

namespace {

const std::string kIss =
    "ISS (ZARYA)\n"
    "1 25544U 98067A   22234.80516302  .00007508  00000+0  13799-3 0  9999\n"
    "2 25544  51.6443   6.5497 0005169 147.0432 333.3572 15.50290805355518\n";

lazo::Instant now() {
  const auto d = std::chrono::system_clock::now().time_since_epoch();
  return lazo::Instant{std::chrono::duration_cast<std::chrono::microseconds>(d).count()};
}

// The ISS elements re-dated to `age_days` before now, as OMM CSV (or another format).
std::string elements_body(double age_days,
                          lazo::host::ElementFormat f = lazo::host::ElementFormat::kOmmCsv) {
  auto sets = lazo::host::read_elements_text(kIss, "iss");
  sets[0].epoch = now() - static_cast<std::int64_t>(age_days * 86400e6);
  return lazo::host::write_elements(sets, f);
}

class Fetch : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) /
           ("lazo_fetch_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    cache_ = dir_ / "lazo";
    ::setenv("XDG_CACHE_HOME", dir_.c_str(), 1);
    ::unsetenv("LAZO_OFFLINE");
  }
  void TearDown() override {
    ::unsetenv("LAZO_CELESTRAK_URL");
    fs::remove_all(dir_);
  }
  void use(const HttpTestServer& s) { ::setenv("LAZO_CELESTRAK_URL", s.base_url().c_str(), 1); }
  fs::path group_file(const std::string& ext = "csv") const {
    return cache_ / ("gp-group-testsats." + ext);
  }
  // Every file of the cache directory with its content.
  std::vector<std::pair<std::string, std::string>> snapshot() const {
    std::vector<std::pair<std::string, std::string>> out;
    if (!fs::exists(cache_)) return out;
    for (const auto& e : fs::directory_iterator(cache_))
      out.emplace_back(e.path().filename().string(), slurp(e.path().string()));
    std::sort(out.begin(), out.end());
    return out;
  }
  fs::path dir_, cache_;
};

const char* kLastModified = "Sun, 13 Dec 2026 10:00:00 GMT";

TEST_F(Fetch, DownloadsIntoTheCacheThenKeepsTheTwoHourInterval) {
  const std::string body = elements_body(0.5);
  HttpTestServer srv([&](const HttpTestServer::Request&) {
    return HttpTestServer::Reply{200, body, {std::string("Last-Modified: ") + kLastModified}};
  });
  use(srv);
  const auto r = run_lazo("fetch --group testsats");
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(r.err, "");
  ASSERT_EQ(srv.requests().size(), 1u);
  EXPECT_EQ(srv.requests()[0].target, "/gp.php?GROUP=testsats&FORMAT=CSV");
  EXPECT_NE(srv.requests()[0].header("User-Agent").find("lazo"), std::string::npos);
  EXPECT_EQ(srv.requests()[0].header("If-Modified-Since"), "");  // nothing cached yet
  EXPECT_NE(r.out.find("downloaded " + std::to_string(body.size()) + " bytes (HTTP 200)"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("epoch 0.50 d old"), std::string::npos) << r.out;
  EXPECT_EQ(slurp(group_file().string()), body);
  EXPECT_NE(
      slurp(group_file().string() + ".meta").find(std::string("last_modified=") + kLastModified),
      std::string::npos);

  // Within 2 h: the server is not asked again.
  const auto again = run_lazo("fetch --group testsats");
  ASSERT_EQ(again.rc, 0) << again.err;
  EXPECT_EQ(srv.requests().size(), 1u);
  EXPECT_NE(again.out.find("not asked"), std::string::npos) << again.out;
  EXPECT_NE(again.out.find("--force"), std::string::npos);
}

TEST_F(Fetch, ForcedRequestIsConditionalAnd304KeepsTheCache) {
  const std::string body = elements_body(1.0);
  bool second = false;
  HttpTestServer srv([&](const HttpTestServer::Request& rq) {
    if (second && rq.header("If-Modified-Since") == kLastModified)
      return HttpTestServer::Reply{304, "", {}};
    second = true;
    return HttpTestServer::Reply{200, body, {std::string("Last-Modified: ") + kLastModified}};
  });
  use(srv);
  ASSERT_EQ(run_lazo("fetch --group testsats").rc, 0);
  const auto before = snapshot();
  const auto r = run_lazo("fetch --group testsats --force");
  ASSERT_EQ(r.rc, 0) << r.err;
  ASSERT_EQ(srv.requests().size(), 2u);
  EXPECT_EQ(srv.requests()[1].header("If-Modified-Since"), kLastModified);
  EXPECT_NE(r.out.find("not modified (HTTP 304)"), std::string::npos) << r.out;
  EXPECT_EQ(slurp(group_file().string()), body);
  EXPECT_EQ(snapshot().size(), before.size());  // no temporary file left
}

// Each failing answer: exit 1, one line naming the cause, the cache exactly as before.
struct FailCase {
  const char* name;
  HttpTestServer::Reply reply;
  const char* expect;
};

TEST_F(Fetch, FailuresGiveOneErrorAndLeaveTheCacheAsItWas) {
  const std::string good = elements_body(0.25);
  const std::string truncated = good.substr(0, good.size() / 2);
  const std::vector<FailCase> cases = {
      {"404", {404, "Not Found", {}}, "HTTP 404"},
      {"500", {500, "oops", {}}, "HTTP 500"},
      {"timeout", {200, "", {}, HttpTestServer::Mode::kHang}, "no complete answer within 1 s"},
      {"truncated", {200, good, {}, HttpTestServer::Mode::kTruncate}, "truncated"},
      {"malformed",
       {200, "OBJECT_NAME,OBJECT_ID,EPOCH\nISS,1998-067A,yesterday\n", {}},
       "not valid OMM CSV data"},
      {"cut-mid-row", {200, truncated, {}}, "not valid OMM CSV data"},
      {"html",
       {200, "<!DOCTYPE html><html><body>maintenance</body></html>", {}},
       "not valid OMM CSV data"},
      {"no-data", {200, "No GP data found", {}}, "the server says \"No GP data found\""},
  };
  std::size_t i = 0;
  HttpTestServer srv([&](const HttpTestServer::Request&) {
    return i == 0 ? HttpTestServer::Reply{200, good, {}} : cases[i - 1].reply;
  });
  use(srv);
  ASSERT_EQ(run_lazo("fetch --group testsats").rc, 0);
  const auto before = snapshot();
  ASSERT_EQ(before.size(), 2u);  // the file and its .meta
  for (const FailCase& c : cases) {
    ++i;
    const auto r = run_lazo("fetch --group testsats --force --timeout 1");
    EXPECT_EQ(r.rc, 1) << c.name << ": " << r.err;
    EXPECT_EQ(count_lines(r.err), 1) << c.name << ": " << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.name << ": " << r.err;
    EXPECT_NE(r.err.find("cache unchanged"), std::string::npos) << c.name << ": " << r.err;
    EXPECT_EQ(r.out, "") << c.name;
    EXPECT_EQ(snapshot(), before) << c.name;
  }
  // ... and with an empty cache, nothing is created.
  fs::remove_all(cache_);
  i = 1;  // the 404
  const auto r = run_lazo("fetch --group testsats");
  EXPECT_EQ(r.rc, 1);
  EXPECT_TRUE(snapshot().empty());
}

TEST_F(Fetch, QueriesAndFormatsMapToCelestrakUrlsAndCacheFiles) {
  std::vector<std::string> served;
  HttpTestServer srv([&](const HttpTestServer::Request& rq) {
    const bool json = rq.target.find("FORMAT=JSON") != std::string::npos;
    const bool tle = rq.target.find("FORMAT=TLE") != std::string::npos;
    return HttpTestServer::Reply{200,
                                 elements_body(0.1, json  ? lazo::host::ElementFormat::kOmmJson
                                                    : tle ? lazo::host::ElementFormat::kTle
                                                          : lazo::host::ElementFormat::kOmmCsv),
                                 {}};
  });
  use(srv);
  ASSERT_EQ(run_lazo("fetch --catnr 25544 --format omm-json").rc, 0);
  ASSERT_EQ(run_lazo("fetch --name 'ISS (ZARYA)' --format tle").rc, 0);
  ASSERT_EQ(run_lazo("fetch --url '" + srv.base_url() + "?FILE=x' --cache '" +
                     (dir_ / "other").string() + "'")
                .rc,
            0);
  const auto rq = srv.requests();
  ASSERT_EQ(rq.size(), 3u);
  EXPECT_EQ(rq[0].target, "/gp.php?CATNR=25544&FORMAT=JSON");
  EXPECT_EQ(rq[1].target, "/gp.php?NAME=ISS%20%28ZARYA%29&FORMAT=TLE");
  EXPECT_EQ(rq[2].target, "/gp.php?FILE=x");
  EXPECT_TRUE(fs::exists(cache_ / "gp-catnr-25544.json"));
  EXPECT_TRUE(fs::exists(cache_ / "gp-name-iss__zarya_.tle"));
  bool url_file = false;
  for (const auto& e : fs::directory_iterator(dir_ / "other"))
    url_file = url_file || e.path().extension() == ".csv";
  EXPECT_TRUE(url_file);  // detected as OMM CSV
}

TEST_F(Fetch, BadUsageIsExit2) {
  for (const char* args :
       {"fetch", "fetch --group a --catnr 1", "fetch --catnr 12x", "fetch --catnr 1234567890",
        "fetch --url ftp://x/y", "fetch --group a --format xml", "fetch --group a --timeout 0"}) {
    const auto r = run_lazo(args);
    EXPECT_EQ(r.rc, 2) << args << ": " << r.err;
    EXPECT_EQ(count_lines(r.err), 1) << args;
  }
}

TEST_F(Fetch, OldElementsAreShownWithAWarning) {
  HttpTestServer srv([&](const HttpTestServer::Request&) {
    return HttpTestServer::Reply{200, elements_body(10.0), {}};
  });
  use(srv);
  const auto r = run_lazo("fetch --group testsats");
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("epoch 10.00 d old"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("warning: the elements are 10.0 d old (more than 3 d)"), std::string::npos)
      << r.err;
  const auto quiet = run_lazo("fetch --group testsats --warn-age-days 11");
  EXPECT_EQ(quiet.err, "");
}

TEST_F(Fetch, CelestrakSourceReadsTheCacheAndFetchesWhenAbsent) {
  HttpTestServer srv([&](const HttpTestServer::Request&) {
    return HttpTestServer::Reply{200, elements_body(0.2), {}};
  });
  use(srv);
  // Absent and offline: a clear input error, no request.
  ::setenv("LAZO_OFFLINE", "1", 1);
  const auto off = run_lazo("tle celestrak:testsats");
  EXPECT_EQ(off.rc, 2);
  EXPECT_NE(off.err.find("not in the cache"), std::string::npos) << off.err;
  EXPECT_EQ(srv.requests().size(), 0u);
  ::unsetenv("LAZO_OFFLINE");
  // Absent and online: fetched once, then read from the cache.
  const auto first = run_lazo("tle celestrak:testsats");
  ASSERT_EQ(first.rc, 0) << first.err;
  EXPECT_NE(first.out.find("25544"), std::string::npos);
  EXPECT_EQ(srv.requests().size(), 1u);
  EXPECT_TRUE(fs::exists(group_file()));
  ::setenv("LAZO_OFFLINE", "1", 1);
  const auto cached = run_lazo(
      "passes --elements celestrak:testsats --sat 25544 --station 0,0,0 --from now --hours 3");
  EXPECT_EQ(cached.rc, 0) << cached.err;
  EXPECT_EQ(srv.requests().size(), 1u);
  ::unsetenv("LAZO_OFFLINE");
}

// ---- lazo fetch --file -----------------------------------------------------------------------
TEST_F(Fetch, FileImportsIntoTheCacheForOfflineUse) {
  const std::string body = elements_body(0.5, lazo::host::ElementFormat::kTle);
  const std::string src = (dir_ / "my stations.txt").string();
  std::ofstream(src, std::ios::binary) << body;
  const auto r = run_lazo("fetch --file '" + src + "' --group testsats");
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_NE(r.out.find("result    imported 1 element sets (" + std::to_string(body.size()) +
                       " bytes): --elements celestrak:testsats reads them"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("elements  epoch 0.50 d old"), std::string::npos) << r.out;
  // Byte for byte, under the group's name of its format, and no temporary left.
  EXPECT_EQ(slurp(group_file("tle").string()), body);
  EXPECT_NE(slurp(group_file("tle").string() + ".meta")
                .find("url=file:" + fs::absolute(src).lexically_normal().string() + "\n"),
            std::string::npos);
  EXPECT_EQ(snapshot().size(), 2u);
  // Offline, celestrak:testsats is the imported file.
  ::setenv("LAZO_OFFLINE", "1", 1);
  const auto p = run_lazo(
      "passes --elements celestrak:testsats --sat 25544 --station 0,0,0 --from now --hours 3 "
      "--format csv");
  EXPECT_EQ(p.rc, 0) << p.err;
  ::unsetenv("LAZO_OFFLINE");
  // Without --group the group is the file name: "my stations" -> gp-group-my_stations.tle.
  const auto named = run_lazo("fetch --file '" + src + "'");
  ASSERT_EQ(named.rc, 0) << named.err;
  EXPECT_TRUE(fs::exists(cache_ / "gp-group-my_stations.tle"));
  EXPECT_NE(named.out.find("celestrak:my stations"), std::string::npos) << named.out;
  // An OMM CSV keeps its format.
  const std::string csv = (dir_ / "x.csv").string();
  std::ofstream(csv, std::ios::binary) << elements_body(0.5);
  ASSERT_EQ(run_lazo("fetch --file " + csv + " --group testsats").rc, 0);
  EXPECT_EQ(slurp(group_file("csv").string()), slurp(csv));
}

TEST_F(Fetch, FileImportIsValidatedAndABadFileLeavesTheCacheAlone) {
  const std::string good = (dir_ / "good.tle").string();
  std::ofstream(good, std::ios::binary) << elements_body(0.5, lazo::host::ElementFormat::kTle);
  ASSERT_EQ(run_lazo("fetch --file " + good + " --group testsats").rc, 0);
  const auto before = snapshot();
  std::string tle = elements_body(0.5, lazo::host::ElementFormat::kTle) + kIss;
  tle[tle.size() - 2] = tle[tle.size() - 2] == '0' ? '1'
                                                   : '0';  // the second set's last checksum digit
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"checksum.tle", tle},
      {"empty.tle", ""},
      {"html.tle", "<html><body>Not Found</body></html>\n"},
      {"cut.csv", elements_body(0.5).substr(0, elements_body(0.5).size() - 20)}};
  for (const auto& [name, content] : bad) {
    const std::string f = (dir_ / name).string();
    std::ofstream(f, std::ios::binary) << content;
    const auto r = run_lazo("fetch --file " + f + " --group testsats");
    EXPECT_EQ(r.rc, 2) << name;
    EXPECT_EQ(count_lines(r.err), 1) << r.err;
    EXPECT_EQ(r.err.rfind("lazo: " + f, 0), 0u) << r.err;
    EXPECT_EQ(snapshot(), before) << name;
  }
  const auto checksum = run_lazo("fetch --file " + (dir_ / "checksum.tle").string() +
                                 " --group testsats");
  EXPECT_NE(checksum.err.find(":6:69: checksum"), std::string::npos) << checksum.err;
  EXPECT_NE(checksum.err.find("nothing imported, cache unchanged"), std::string::npos)
      << checksum.err;
  const auto missing = run_lazo("fetch --file " + (dir_ / "nosuch.tle").string());
  EXPECT_EQ(missing.rc, 2);
  EXPECT_NE(missing.err.find("nosuch.tle: no such file"), std::string::npos) << missing.err;
  const auto both = run_lazo("fetch --file " + good + " --catnr 25544");
  EXPECT_EQ(both.rc, 2);
  EXPECT_NE(both.err.find("--file imports into a group"), std::string::npos) << both.err;
  EXPECT_EQ(snapshot(), before);
}

TEST_F(Fetch, AnImportIsNotAnAnswerOfCelestrak) {
  // After an import, lazo fetch --group asks the server (unconditionally) although the group
  // was "answered" a moment ago: the imported file is not what CelesTrak said.
  const std::string csv = (dir_ / "x.csv").string();
  std::ofstream(csv, std::ios::binary) << elements_body(2.0);
  ASSERT_EQ(run_lazo("fetch --file " + csv + " --group testsats").rc, 0);
  const std::string body = elements_body(0.1);
  HttpTestServer srv([&](const HttpTestServer::Request&) {
    return HttpTestServer::Reply{200, body, {std::string("Last-Modified: ") + kLastModified}};
  });
  use(srv);
  const auto r = run_lazo("fetch --group testsats");
  ASSERT_EQ(r.rc, 0) << r.err;
  ASSERT_EQ(srv.requests().size(), 1u);
  EXPECT_EQ(r.out.find("not asked"), std::string::npos) << r.out;
  EXPECT_EQ(slurp(group_file().string()), body);
}

TEST_F(Fetch, AMissingCacheSaysHowToGoOnOffline) {
  ::setenv("LAZO_OFFLINE", "1", 1);
  const auto off = run_lazo("tle celestrak:testsats");
  ::unsetenv("LAZO_OFFLINE");
  EXPECT_EQ(off.rc, 2);
  EXPECT_NE(off.err.find("lazo fetch --file FILE --group testsats"), std::string::npos) << off.err;
  EXPECT_NE(off.err.find("--elements FILE"), std::string::npos) << off.err;
  // Online but the server is unreachable: the same advice.
  ::setenv("LAZO_CELESTRAK_URL", "http://127.0.0.1:1/gp.php", 1);
  const auto down = run_lazo("tle celestrak:testsats");
  EXPECT_EQ(down.rc, 1);
  EXPECT_NE(down.err.find("fetching it failed"), std::string::npos) << down.err;
  EXPECT_NE(down.err.find("lazo fetch --file FILE --group testsats, or give --elements FILE"),
            std::string::npos)
      << down.err;
  EXPECT_EQ(snapshot().size(), 0u);
}

}  // namespace
