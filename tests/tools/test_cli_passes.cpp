// `lazo passes` and `lazo next` as a user runs them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "tools/cli_runner.hpp"

using lazo::test::count_lines;
using lazo::test::run_lazo;

namespace {
const std::string kRef = std::string(LAZO_SOURCE_DIR) + "/data/reference.tle";
const std::string kToml = std::string(LAZO_SOURCE_DIR) + "/data/lazo.toml";
const std::string kUnsam = " --station unsam --config " + kToml;

// Splits keeping empty fields (a trailing empty CSV column included); a final '\n' ends the
// last line rather than starting an empty one.
std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out(1);
  for (char c : s) {
    if (c == sep) out.emplace_back();
    else out.back() += c;
  }
  if (sep == '\n' && out.back().empty()) out.pop_back();
  return out;
}
}  // namespace

TEST(CliPasses, CsvColumnsAndTheReferencePass) {
  const auto r = run_lazo("passes --elements " + kRef + " --sat iss" + kUnsam +
                          " --from 2022-08-22T19:19:26Z --hours 24 --format csv --dut1 -0.0214");
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto lines = split(r.out, '\n');
  ASSERT_GE(lines.size(), 5u);
  EXPECT_EQ(lines[0],
            "norad,name,aos_utc,aos_az_deg,tca_utc,max_el_deg,tca_az_deg,los_utc,los_az_deg,"
            "duration_s,sunlit_at_tca,"
            "station_sun_el_deg_at_tca,flags,elements_age_days,visible_start_utc,visible_start_az_"
            "deg,visible_max_utc,"
            "visible_max_el_deg,visible_max_az_deg,visible_end_utc,visible_end_az_deg,mag");
  const auto f = split(lines[1], ',');
  ASSERT_EQ(f.size(), 22u) << lines[1];
  // AOS 19:39:57.5 - epoch 2022-08-22T19:19:25.6 (day 234.80516302) = 0.0143 d.
  EXPECT_EQ(f[13], "0.014");
  EXPECT_EQ(f[0], "25544");
  EXPECT_EQ(f[1], "ISS (ZARYA)");
  // The first pass after the epoch: AOS 19:39:57.5 UTC from the NW, max 28.5 deg, 10.4 min.
  EXPECT_EQ(f[2].substr(0, 19), "2022-08-22T19:39:57");
  EXPECT_NEAR(std::stod(f[5]), 28.55, 0.01);
  EXPECT_NEAR(std::stod(f[9]), 625.7, 0.2);
  EXPECT_EQ(f[10], "true");
  EXPECT_NE(r.err.find("UT1-UTC = -0.0214 s"), std::string::npos);
}

TEST(CliPasses, FlagsInProgressAndAlwaysAbove) {
  // Start the window mid-pass (TCA of the first pass) and end it inside a later one.
  const auto r = run_lazo("passes --elements " + kRef + " --sat 25544" + kUnsam +
                          " --from 2022-08-22T19:45:00Z --to 2022-08-22T21:20:00Z --format csv");
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto lines = split(r.out, '\n');
  ASSERT_EQ(lines.size(), 3u) << r.out;
  EXPECT_NE(lines[1].find("in_progress_at_start"), std::string::npos);
  EXPECT_EQ(split(lines[1], ',')[2], "2022-08-22T19:45:00.000Z");
  EXPECT_NE(lines[2].find("in_progress_at_end"), std::string::npos);
  EXPECT_EQ(split(lines[2], ',')[7], "2022-08-22T21:20:00.000Z");
  // ARSAT-2 (GEO at 81 W) never sets from Buenos Aires.
  const auto geo = run_lazo("passes --elements " + kRef + " --sat ARSAT" + kUnsam +
                            " --from 2022-07-24T00:00:00Z --days 2 --format json");
  ASSERT_EQ(geo.rc, 0) << geo.err;
  const auto j = nlohmann::json::parse(geo.out);
  ASSERT_EQ(j.size(), 1u);
  EXPECT_EQ(j[0]["flags"],
            "always_above;in_progress_at_start;in_progress_at_end;culmination_outside_window");
  EXPECT_NEAR(j[0]["duration_s"].get<double>(), 2 * 86400.0, 1e-6);
  EXPECT_GT(j[0]["tca"]["el_geometric_deg"].get<double>(), 40.0);
}

TEST(CliPasses, FiltersAndNeverAbove) {
  const std::string base = "passes --elements " + kRef + " --sat iss" + kUnsam +
                           " --from 2022-08-22T19:19:26Z --hours 24 --format csv";
  const auto all = run_lazo(base);
  const auto dark = run_lazo(base + " --dark -12");
  const auto lit = run_lazo(base + " --sunlit");
  const auto high = run_lazo(base + " --min-el 50");
  ASSERT_EQ(all.rc, 0);
  ASSERT_EQ(dark.rc, 0);
  ASSERT_EQ(lit.rc, 0);
  ASSERT_EQ(high.rc, 0);
  EXPECT_EQ(count_lines(all.out), 9);   // 8 passes
  EXPECT_EQ(count_lines(dark.out), 6);  // 5 with the Sun below -12 deg at TCA
  for (const auto& l : split(dark.out, '\n')) {
    if (l.rfind("25544", 0) == 0) {
      EXPECT_LT(std::stod(split(l, ',')[11]), -12.0) << l;
    }
  }
  EXPECT_LT(count_lines(lit.out), count_lines(all.out));
  EXPECT_EQ(count_lines(high.out), 2);  // only the 84 deg pass
  // A polar station never sees an equatorial GEO: the table says why.
  const auto never = run_lazo("passes --elements " + kRef +
                              " --sat ARSAT --station 89,0 --from 2022-07-24T00:00:00Z --days 1");
  ASSERT_EQ(never.rc, 0) << never.err;
  EXPECT_NE(never.out.find("(no passes)"), std::string::npos);
}

TEST(CliPasses, AllObjectsSortedByAos) {
  const auto r = run_lazo("passes --elements " + kRef + " --all" + kUnsam +
                          " --from 2022-08-22T19:19:26Z --hours 12 --format csv");
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto lines = split(r.out, '\n');
  ASSERT_GE(lines.size(), 3u);
  EXPECT_NE(lines[1].find("40941"), std::string::npos);  // ARSAT up since the window start
  std::string prev;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const std::string aos = split(lines[i], ',')[2];
    EXPECT_LE(prev, aos);
    prev = aos;
  }
}

TEST(CliNext, SoonestPassOfAnyObject) {
  const auto r = run_lazo("next --elements " + kRef + kUnsam +
                          " --from 2022-08-22T19:19:26Z --min-el 10 --format json");
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j.size(), 1u);
  // ARSAT-2 is up at 40+ deg the whole time: it is the soonest, in progress at the start.
  EXPECT_EQ(j[0]["norad"], 40941);
  EXPECT_EQ(j[0]["aos"]["utc"], "2022-08-22T19:19:26.000Z");
  // Only the ISS file -> its first pass above 10 deg.
  const std::string iss = lazo::test::write_temp(
      "iss_only.tle",
      "1 25544U 98067A   22234.80516302  .00007508  00000+0  13799-3 0  9999\n"
      "2 25544  51.6443   6.5497 0005169 147.0432 333.3572 15.50290805355518\n");
  const auto n = run_lazo("next --elements " + iss + kUnsam +
                          " --from 2022-08-22T19:19:26Z --min-el 10 --format csv");
  ASSERT_EQ(n.rc, 0) << n.err;
  const auto lines = split(n.out, '\n');
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(split(lines[1], ',')[2].substr(0, 16), "2022-08-22T19:42");
  const auto none = run_lazo("next --elements " + iss + kUnsam +
                             " --from 2022-08-22T19:19:26Z --min-el 89 --within 1");
  ASSERT_EQ(none.rc, 0) << none.err;
  EXPECT_NE(none.out.find("(no passes)"), std::string::npos);
}

TEST(CliPasses, BadInputExitsTwoWithOneLine) {
  const std::string b = "passes --elements " + kRef + " --sat iss" + kUnsam + " ";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {b + "--from 2022-08-22T00:00Z --hours 0", "--hours: 0 is outside"},
      {b + "--from 2022-08-22T00:00Z --days 400", "--days: 400 is outside"},
      {b + "--from 2022-08-22T00:00Z --to 2022-08-21T00:00Z", "--to is not after --from"},
      {b + "--from 2022-08-22T00:00Z --to 2022-08-23T00:00Z --hours 3",
       "only one of --to, --hours and --days"},
      {b + "--from 2022-08-22T00:00Z --hours 3 --min-el 95", "--min-el: 95 is outside"},
      {b + "--from 2022-08-22T00:00Z --hours 3 --dark -100", "--dark: -100 is outside"},
      {b + "--from 2022-08-22T00:00Z --hours 3 --sunlit --eclipsed",
       "--sunlit excludes --eclipsed"},
      {b + "--from 2022-08-22T00:00Z --hours 3 --all", "exactly one of --sat SEL and --all"},
      {"passes --elements " + kRef +
           " --sat iss --station 0,400,0 --from 2022-08-22T00:00Z --hours 3",
       "longitude 400"},
      {"passes --elements " + kRef +
           " --sat iss --station -91,0 --from 2022-08-22T00:00Z --hours 3",
       "latitude -91"},
      {"passes --elements " + kRef + " --sat iss --station lab --from 2022-08-22T00:00Z --hours 3",
       "unknown station \"lab\""},
      {"next --elements " + kRef + kUnsam + " --to 2022-08-23T00:00Z",
       "lazo: next: unknown option --to"},
      {"next --elements /nonexistent" + kUnsam, "/nonexistent"},
  };
  for (const auto& [args, want] : cases) {
    const auto r = run_lazo(args);
    EXPECT_EQ(r.rc, 2) << args << "\n" << r.err;
    EXPECT_EQ(count_lines(r.err), 1) << args << "\n" << r.err;
    EXPECT_NE(r.err.find(want), std::string::npos) << args << "\n" << r.err;
  }
}

// ---- filters that name themselves, one meaning per word, visible -----------------------------

TEST(CliPasses, NoPassesNamesTheFiltersThatRemovedThem) {
  const std::string base = "passes --elements " + kRef + " --sat iss" + kUnsam +
                           " --from 2022-08-22T19:19:26Z --hours 24";
  // 5 passes above 10 deg; --dark -6 removes the 3 with the Sun above -6 deg at TCA, --sunlit
  // the 2 night passes that are in shadow all the time.
  const auto r = run_lazo(base + " --min-el 10 --dark -6 --sunlit");
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("(no passes)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("5 passes above 10 deg, removed by --dark -6 (3) and --sunlit (2)"),
            std::string::npos)
      << r.out;
  EXPECT_EQ(r.out.find("never above"), std::string::npos) << r.out;
  // Machine formats: the same on stderr.
  const auto c = run_lazo(base + " --min-el 10 --dark -6 --sunlit --format csv");
  ASSERT_EQ(c.rc, 0) << c.err;
  EXPECT_NE(c.err.find("5 above 10 deg, removed by --dark -6 (3) and --sunlit (2)"),
            std::string::npos)
      << c.err;
  // --visible alone over the day: 1 of the 8 is visible (the 22:55 dusk pass).
  const auto v = run_lazo(base + " --min-el 10 --visible");
  ASSERT_EQ(v.rc, 0) << v.err;
  EXPECT_NE(v.out.find("5 passes above 10 deg, removed by --visible (5)"), std::string::npos)
      << v.out;
  // "never above" only when true.
  const auto high = run_lazo(base + " --min-el 89");
  ASSERT_EQ(high.rc, 0) << high.err;
  EXPECT_NE(high.out.find("never above that elevation"), std::string::npos) << high.out;
  // lazo next says it too.
  const std::string iss = lazo::test::write_temp(
      "iss_only2.tle",
      "1 25544U 98067A   22234.80516302  .00007508  00000+0  13799-3 0  9999\n"
      "2 25544  51.6443   6.5497 0005169 147.0432 333.3572 15.50290805355518\n");
  const auto n = run_lazo("next --elements " + iss + kUnsam +
                          " --from 2022-08-22T19:19:26Z --min-el 10 --dark -6 --sunlit");
  ASSERT_EQ(n.rc, 0) << n.err;
  EXPECT_NE(n.out.find("passes above 10 deg removed by --dark -6 (3) and --sunlit (2)"),
            std::string::npos)
      << n.out;
}

TEST(CliPasses, JsonBooleansAndOneMeaningOfSunlit) {
  const auto r = run_lazo("passes --elements " + kRef + " --sat iss" + kUnsam +
                          " --from 2022-08-22T19:19:26Z --hours 24 --format json");
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j.size(), 8u);
  for (const auto& p : j) {
    ASSERT_TRUE(p["sunlit_at_tca"].is_boolean()) << p.dump();
    const std::string flags = p["flags"];
    // The flags agree with the shadow intervals, which agree with the column at TCA.
    bool tca_in_shadow = false;
    for (const auto& s : p["shadow"]) {
      ASSERT_TRUE(s["starts_at_aos"].is_boolean());
      ASSERT_TRUE(s["ends_at_los"].is_boolean());
      const std::string tca = p["tca"]["utc"];
      if (s["enter_utc"].get<std::string>() <= tca && tca <= s["exit_utc"].get<std::string>())
        tca_in_shadow = true;
      if (!s["starts_at_aos"].get<bool>()) {
        EXPECT_NE(flags.find("enters_shadow"), std::string::npos) << p.dump();
      }
      if (!s["ends_at_los"].get<bool>()) {
        EXPECT_NE(flags.find("leaves_shadow"), std::string::npos) << p.dump();
      }
    }
    EXPECT_EQ(p["sunlit_at_tca"].get<bool>(), !tca_in_shadow) << p.dump();
    if (flags.find("in_shadow") != std::string::npos) {
      EXPECT_FALSE(p["sunlit_at_tca"].get<bool>());
      ASSERT_EQ(p["shadow"].size(), 1u);
    }
    for (const auto& s : p["penumbra"]) ASSERT_TRUE(s["starts_at_aos"].is_boolean());
    // The visible interval lies inside the pass; its max is the highest point of it.
    if (!p["visible"].is_null()) {
      const auto& v = p["visible"];
      EXPECT_LE(p["aos"]["utc"].get<std::string>(), v["start"]["utc"].get<std::string>());
      EXPECT_LE(v["end"]["utc"].get<std::string>(), p["los"]["utc"].get<std::string>());
      EXPECT_GE(v["max"]["el_geometric_deg"].get<double>(),
                v["start"]["el_geometric_deg"].get<double>());
      EXPECT_GE(v["max"]["el_geometric_deg"].get<double>(),
                v["end"]["el_geometric_deg"].get<double>());
      EXPECT_LE(v["max"]["el_geometric_deg"].get<double>(),
                p["tca"]["el_geometric_deg"].get<double>() + 1e-9);
    }
  }
  // The 22:55 pass: visible from AOS until the ISS enters the shadow at 23:01:03.
  const auto& dusk = j[2];
  ASSERT_FALSE(dusk["visible"].is_null());
  EXPECT_EQ(dusk["visible"]["start"]["utc"], dusk["aos"]["utc"]);
  EXPECT_EQ(dusk["visible"]["end"]["utc"].get<std::string>().substr(0, 19), "2022-08-22T23:01:03");
  EXPECT_EQ(dusk["visible"]["end"]["utc"], dusk["shadow"][0]["enter_utc"]);
  EXPECT_EQ(dusk["flags"], "enters_shadow");
  // --sunlit keeps the passes with sunlit time, --eclipsed those with shadow time: the same
  // intervals as the JSON shows.
  std::size_t with_light = 0, with_shadow = 0;
  for (const auto& p : j) {
    if (p["flags"].get<std::string>().find("in_shadow") == std::string::npos) ++with_light;
    if (!p["shadow"].empty()) ++with_shadow;
  }
  const std::string base = "passes --elements " + kRef + " --sat iss" + kUnsam +
                           " --from 2022-08-22T19:19:26Z --hours 24 --format json";
  const auto lit = run_lazo(base + " --sunlit");
  const auto ecl = run_lazo(base + " --eclipsed");
  ASSERT_EQ(lit.rc, 0) << lit.err;
  ASSERT_EQ(ecl.rc, 0) << ecl.err;
  EXPECT_EQ(nlohmann::json::parse(lit.out).size(), with_light);
  EXPECT_EQ(nlohmann::json::parse(ecl.out).size(), with_shadow);
  EXPECT_EQ(with_light, 4u);   // the evening passes and the next evening's
  EXPECT_EQ(with_shadow, 5u);  // the 22:55 pass enters it, four night passes are in it
  // The twilight limit moves it: at -25 deg the Sun (-19 deg at TCA) is too high.
  const auto t = run_lazo("passes --elements " + kRef + " --sat iss" + kUnsam +
                          " --from 2022-08-22T22:50:00Z --hours 1 --twilight -25 --format json");
  ASSERT_EQ(t.rc, 0) << t.err;
  EXPECT_TRUE(nlohmann::json::parse(t.out)[0]["visible"].is_null()) << t.out;
}

TEST(CliPasses, VisibleFilterInNextPlanBudgetTrack) {
  // One mechanism: "the next visible pass" is the same pass for next, plan, budget and track.
  const std::string iss = lazo::test::write_temp(
      "iss_vis.tle",
      "1 25544U 98067A   22234.80516302  .00007508  00000+0  13799-3 0  9999\n"
      "2 25544  51.6443   6.5497 0005169 147.0432 333.3572 15.50290805355518\n");
  const auto n = run_lazo("next --elements " + iss + kUnsam +
                          " --from 2022-08-22T19:19:26Z --visible --format json");
  ASSERT_EQ(n.rc, 0) << n.err;
  const auto j = nlohmann::json::parse(n.out);
  ASSERT_EQ(j.size(), 1u);
  EXPECT_EQ(j[0]["aos"]["utc"].get<std::string>().substr(0, 19), "2022-08-22T22:55:48");
  EXPECT_FALSE(j[0]["visible"].is_null());
  const std::string plan_out = ::testing::TempDir() + "vis_plan.lazo";
  const auto p = run_lazo("plan --elements " + iss + " --sat 25544" + kUnsam +
                          " --next --from 2022-08-22T19:19:26Z --visible -o " + plan_out +
                          " --mount " + std::string(LAZO_SOURCE_DIR) + "/data/mounts.toml");
  ASSERT_EQ(p.rc, 0) << p.err;
  EXPECT_NE(p.out.find("AOS 2022-08-22T22:55:48"), std::string::npos) << p.out << p.err;
  const auto b = run_lazo("budget --elements " + iss + " --sat 25544" + kUnsam +
                          " --next --from 2022-08-22T19:19:26Z --visible --format json");
  ASSERT_EQ(b.rc, 0) << b.err;
  EXPECT_NE(b.out.find("2022-08-22T22:55:48"), std::string::npos) << b.out.substr(0, 400);
  // None in 7 days under --dark -90: named, with the count it removed.
  const auto none = run_lazo("plan --elements " + iss + " --sat 25544" + kUnsam +
                             " --next --from 2022-08-22T19:19:26Z --dark -90 -o " + plan_out +
                             " --mount " + std::string(LAZO_SOURCE_DIR) + "/data/mounts.toml");
  EXPECT_EQ(none.rc, 2);
  EXPECT_NE(none.err.find("all removed by --dark -90 ("), std::string::npos) << none.err;
  EXPECT_EQ(lazo::test::count_lines(none.err), 1) << none.err;
  const auto tr = run_lazo("track --elements " + iss + " --sat 25544" + kUnsam +
                           " --from 2022-08-22T19:19:26Z --dark -90 --rotator dummy");
  EXPECT_EQ(tr.rc, 2);
  EXPECT_NE(tr.err.find("all removed by --dark -90 ("), std::string::npos) << tr.err;
}

// ---- [defaults], favourites, several --sat ---------------------------------------------------
namespace {

// A config directory holding lazo/lazo.toml with a home station and [defaults] (extra lines
// appended), and a copy of the reference elements named by a path relative to it.
std::string config_dir(const std::string& name, const std::string& defaults) {
  namespace fs = std::filesystem;
  const fs::path d = fs::path(::testing::TempDir()) /
                     ("lazo_defaults_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(d);
  fs::create_directories(d / "lazo" / "tle");
  fs::copy_file(kRef, d / "lazo" / "tle" / "ref.tle");
  std::ofstream(d / "lazo" / "lazo.toml")
      << "[station.home]\nlatitude = -34.587353\nlongitude = -58.520116\nheight_m = 25\n"
      << "[defaults]\n"
      << defaults;
  return d.string();
}
const std::string kFavourites =
    "station = \"home\"\nsatellites = [\"iss\", 40941]\nelements = \"tle/ref.tle\"\nmin_el = 10\n";
const std::string kFrom = " --from 2022-08-22T19:19:26Z";

// XDG_CONFIG_HOME for one scope (cli_runner.hpp points it at no config for every other test).
struct ConfigHome {
  explicit ConfigHome(const std::string& dir) : old_(std::getenv("XDG_CONFIG_HOME")) {
    ::setenv("XDG_CONFIG_HOME", dir.c_str(), 1);
  }
  ~ConfigHome() { ::setenv("XDG_CONFIG_HOME", old_.c_str(), 1); }
  std::string old_;
};

std::vector<std::string> column(const std::string& csv, std::size_t k) {
  std::vector<std::string> out;
  const auto lines = split(csv, '\n');
  for (std::size_t i = 1; i < lines.size(); ++i) out.push_back(split(lines[i], ',')[k]);
  return out;
}

}  // namespace

TEST(CliDefaults, PassesAloneListsTheFavouritesOverTheHomeStation) {
  const ConfigHome home(config_dir("alone", kFavourites));
  const auto r = run_lazo("passes" + kFrom + " --format csv");
  ASSERT_EQ(r.rc, 0) << r.err;
  // Both favourites, sorted by AOS, over 24 h (the default window), above 10 deg.
  const auto explicit_line = run_lazo(
      "passes --elements " + kRef +
      " --sat iss,40941 --station -34.587353,-58.520116,25 --min-el 10" + kFrom +
      " --hours 24 --format csv");
  ASSERT_EQ(explicit_line.rc, 0) << explicit_line.err;
  EXPECT_EQ(r.out, explicit_line.out);
  const auto aos = column(r.out, 2);
  ASSERT_GE(aos.size(), 5u) << r.out;
  EXPECT_TRUE(std::is_sorted(aos.begin(), aos.end())) << r.out;
  const auto ids = column(r.out, 0);
  EXPECT_NE(std::find(ids.begin(), ids.end(), "40941"), ids.end());
  EXPECT_NE(std::find(ids.begin(), ids.end(), "25544"), ids.end());
  EXPECT_LT(column(r.out, 2).back(), "2022-08-23T19:19:26");
  // The table says the window and the threshold it used.
  const auto t = run_lazo("passes" + kFrom);
  ASSERT_EQ(t.rc, 0) << t.err;
  EXPECT_NE(t.out.find("window 2022-08-22T19:19:26Z .. 2022-08-23T19:19:26Z, min elevation 10 deg"),
            std::string::npos)
      << t.out;
  // lazo next: the soonest pass of the favourites (ARSAT-2, up the whole time).
  const auto n = run_lazo("next" + kFrom + " --format csv");
  ASSERT_EQ(n.rc, 0) << n.err;
  ASSERT_EQ(column(n.out, 0), std::vector<std::string>{"40941"}) << n.out;
  // ... and of the ISS alone with --sat.
  const auto ni = run_lazo("next --sat iss" + kFrom + " --format csv");
  ASSERT_EQ(ni.rc, 0) << ni.err;
  ASSERT_EQ(column(ni.out, 0), std::vector<std::string>{"25544"}) << ni.out;
  EXPECT_EQ(column(ni.out, 2)[0].substr(0, 19), "2022-08-22T19:42:11");
}

TEST(CliDefaults, TheCommandLineOverridesEveryDefault) {
  const std::string dir = config_dir("override", kFavourites);
  const std::string cfg = " --config " + dir + "/lazo/lazo.toml";
  const auto base = run_lazo("passes" + cfg + kFrom + " --hours 12 --format csv");
  ASSERT_EQ(base.rc, 0) << base.err;
  // --sat replaces the favourites, --all too.
  const auto iss = run_lazo("passes" + cfg + kFrom + " --hours 12 --sat 25544 --format csv");
  ASSERT_EQ(iss.rc, 0) << iss.err;
  for (const auto& id : column(iss.out, 0)) EXPECT_EQ(id, "25544");
  const auto all = run_lazo("passes" + cfg + kFrom + " --hours 12 --all --format csv");
  ASSERT_EQ(all.rc, 0) << all.err;
  EXPECT_EQ(all.out, base.out);  // the file holds exactly the two favourites
  // --min-el 0: longer ISS passes (AOS earlier than at 10 deg).
  const auto low = run_lazo("passes" + cfg + kFrom +
                            " --hours 12 --sat iss --min-el 0 --format csv");
  ASSERT_EQ(low.rc, 0) << low.err;
  EXPECT_EQ(column(low.out, 2)[0].substr(0, 19), "2022-08-22T19:39:57");
  EXPECT_EQ(column(iss.out, 2)[0].substr(0, 19), "2022-08-22T19:42:11");
  // --station: Madrid sees other passes.
  const auto madrid = run_lazo("passes" + cfg + kFrom +
                               " --hours 12 --sat iss --station 40.4,-3.7 --format csv");
  ASSERT_EQ(madrid.rc, 0) << madrid.err;
  EXPECT_NE(madrid.out, iss.out);
  // --elements: a file without ARSAT-2 makes that favourite an error naming where it came from.
  const std::string iss_only = lazo::test::write_temp(
      "iss_only.tle",
      "ISS (ZARYA)\n"
      "1 25544U 98067A   22234.80516302  .00007508  00000+0  13799-3 0  9999\n"
      "2 25544  51.6443   6.5497 0005169 147.0432 333.3572 15.50290805355518\n");
  const auto other = run_lazo("passes" + cfg + kFrom + " --hours 12 --elements " + iss_only);
  EXPECT_EQ(other.rc, 2);
  EXPECT_EQ(count_lines(other.err), 1) << other.err;
  EXPECT_NE(other.err.find("[defaults] satellites in " + dir +
                           "/lazo/lazo.toml: no element set for NORAD id 40941"),
            std::string::npos)
      << other.err;
  const auto other_sat = run_lazo("passes" + cfg + kFrom + " --hours 12 --elements " + iss_only +
                                  " --sat iss --format csv");
  ASSERT_EQ(other_sat.rc, 0) << other_sat.err;
  EXPECT_EQ(other_sat.out, iss.out);
}

TEST(CliDefaults, SeveralSatellitesAndEachMustMatch) {
  const std::string b = "passes --elements " + kRef + kUnsam + kFrom + " --hours 24 --format csv";
  const auto list = run_lazo(b + " --sat iss,40941");
  const auto repeated = run_lazo(b + " --sat iss --sat 40941");
  const auto twice = run_lazo(
      b + " --sat iss,40941,25544,'ISS (ZARYA)'");  // one object named three ways: listed once
  ASSERT_EQ(list.rc, 0) << list.err;
  EXPECT_EQ(repeated.out, list.out);
  EXPECT_EQ(twice.out, list.out);
  const auto ids = column(list.out, 0);
  EXPECT_EQ(std::count(ids.begin(), ids.end(), "40941"), 1);
  EXPECT_GE(std::count(ids.begin(), ids.end(), "25544"), 4);
  for (const auto& [sel, want] : std::vector<std::pair<std::string, std::string>>{
           {"iss,nosuch", "no satellite named \"nosuch\""},
           {"iss --sat 99999", "NORAD id 99999"},
           {"iss,,40941", "--sat: empty selector"}}) {
    const auto r = run_lazo(b + " --sat " + sel);
    EXPECT_EQ(r.rc, 2) << sel;
    EXPECT_EQ(count_lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find(want), std::string::npos) << r.err;
  }
  // next takes the same selectors.
  const auto n = run_lazo("next --elements " + kRef + kUnsam + kFrom + " --sat iss --sat nosuch");
  EXPECT_EQ(n.rc, 2);
  EXPECT_NE(n.err.find("\"nosuch\""), std::string::npos) << n.err;
  EXPECT_NE(run_lazo("next --elements " + kRef + kUnsam + kFrom + " --sat iss --all")
                .err.find("not both"),
            std::string::npos);
}

TEST(CliDefaults, OneSatelliteCommandsRefuseSeveral) {
  const std::string look = "look --elements " + kRef + kUnsam +
                           " --from 2022-08-22T19:40:00Z --to 2022-08-22T19:41:00Z --step-ms 10000";
  for (const char* sats : {" --sat iss,25544", " --sat iss --sat 25544"}) {
    const auto r = run_lazo(look + sats);
    EXPECT_EQ(r.rc, 2);
    EXPECT_EQ(r.err, "lazo: --sat: lazo look works on one satellite, got 2: iss, 25544\n");
  }
  const auto plan = run_lazo("plan --elements " + kRef + kUnsam +
                             " --sat iss,arsat --next --mount " + std::string(LAZO_SOURCE_DIR) +
                             "/data/mounts.toml -o /dev/null");
  EXPECT_EQ(plan.rc, 2);
  EXPECT_NE(plan.err.find("lazo plan works on one satellite, got 2"), std::string::npos)
      << plan.err;
  // Two favourites are not a default for one-satellite commands; one is.
  const std::string two = config_dir("two", kFavourites);
  const auto r = run_lazo(
      "look --config " + two +
      "/lazo/lazo.toml --from 2022-08-22T19:40:00Z --to 2022-08-22T19:41:00Z --step-ms 10000");
  EXPECT_EQ(r.rc, 2);
  EXPECT_EQ(r.err, "lazo: --sat: lazo look works on one satellite and [defaults] satellites in " +
                       two + "/lazo/lazo.toml lists 2 (iss, 40941): give --sat SEL\n");
}

TEST(CliDefaults, OtherCommandsTakeTheSameDefaults) {
  // One favourite: look, budget and plan need only what the config does not give.
  const ConfigHome home(config_dir(
      "one",
      "station = \"home\"\nsatellites = [\"iss\"]\nelements = \"tle/ref.tle\"\nmin_el = 10\n"));
  const std::string window =
      " --from 2022-08-22T19:40:00Z --to 2022-08-22T19:41:00Z --step-ms 10000";
  const auto look = run_lazo("look" + window);
  const auto look_explicit = run_lazo("look --elements " + kRef +
                                      " --sat iss --station -34.587353,-58.520116,25" + window);
  ASSERT_EQ(look.rc, 0) << look.err;
  EXPECT_EQ(look.out, look_explicit.out);
  // min_el = 10 is the budget's threshold unless --min-el says otherwise.
  const auto budget = run_lazo(
      "budget --pass-at 2022-08-22T19:45:00Z --dut1 -0.0214 --format json");
  const auto budget10 = run_lazo(
      "budget --pass-at 2022-08-22T19:45:00Z --dut1 -0.0214 --format json --min-el 10");
  const auto budget0 = run_lazo(
      "budget --pass-at 2022-08-22T19:45:00Z --dut1 -0.0214 --format json --min-el 0");
  ASSERT_EQ(budget.rc, 0) << budget.err;
  EXPECT_EQ(budget.out, budget10.out);
  EXPECT_NE(budget.out, budget0.out);
  EXPECT_NE(budget.out.find("\"min_el_deg\": 10"), std::string::npos);
}

TEST(CliDefaults, MissingValuesNameTheOptionAndTheConfigKey) {
  const std::string dir = config_dir("empty", "");
  const ConfigHome home(dir);
  const std::string file = dir + "/lazo/lazo.toml";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"passes" + kFrom, "no station: give --station or set [defaults] station in " + file},
      {"passes --station home" + kFrom,
       "no elements: give --elements FILE (or celestrak:GROUP) or set [defaults] elements in " +
           file},
      {"passes --station home --elements " + kRef + kFrom,
       "no satellites: give --sat SEL[,SEL...] or --all or set [defaults] satellites in " + file},
      {"look --station home --elements " + kRef +
           " --from 2022-08-22T19:40:00Z --to 2022-08-22T19:41:00Z --step-ms 10000",
       "no satellite: give --sat SEL or set [defaults] satellites in " + file},
      {"next --elements " + kRef + kFrom,
       "no station: give --station or set [defaults] station in " + file},
      {"track --station home --sat iss --rotator rotctld:127.0.0.1:1",
       "no elements: give --elements FILE (or celestrak:GROUP) or set [defaults] elements in " +
           file},
  };
  for (const auto& [args, want] : cases) {
    const auto r = run_lazo(args);
    EXPECT_EQ(r.rc, 2) << args;
    EXPECT_EQ(r.err, "lazo: " + want + "\n") << args;
  }
  // Without any config file the message names the default path.
  const ConfigHome nowhere(dir + "/nowhere");
  const auto r = run_lazo("passes" + kFrom);
  EXPECT_EQ(r.err, "lazo: no station: give --station or set [defaults] station in " + dir +
                       "/nowhere/lazo/lazo.toml\n");
}
