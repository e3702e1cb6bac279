// Bad input for every command and option of the `lazo` CLI, table-driven: each case
// is a valid invocation with ONE option given a bad value (a malformed time, an out-of-range
// or non-numeric number, a missing / unreadable / directory / empty / huge / wrong-format
// file, an unknown name). The cases run in this process (cli_in_process.hpp: lazo::cli::run
// with stdout and stderr captured; a sanitizer build of lazo costs ~0.2 s per process start,
// ~1,300 cases); one case per command word, and the ones writing to /dev/full, also run as the
// real `lazo` process through the shell (BadInputProcess). Every case must
//   - exit 2 (1 where the world fails: a write that cannot complete), never by a signal;
//   - print exactly one line on stderr, "lazo: ...", naming the option or the file, never
//     "internal error";
//   - leave no "<out>.tmp.*" behind and no output file changed or half-written.
// The valid invocations themselves are checked to succeed (GoodInvocations), so each bad
// case differs from a working command line in one value only.
//
// Adding a command (simulate, upload, board, track, fetch ...): append a Command to
// commands() with a working invocation and the kind of each option; the kinds' bad values
// (bad_values()) and the checks come for free. Extra values particular to one option go in
// its Opt::extra.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "lazo/base/crc32.hpp"
#include "lazo/wire/labosat.hpp"
#include "lazo/wire/plan_format.hpp"
#include "tools/align_sightings.hpp"
#include "tools/cli_in_process.hpp"
#include "tools/cli_runner.hpp"
#include "tools/tle_history.hpp"

namespace fs = std::filesystem;
using lazo::test::run_lazo;
using lazo::test::run_lazo_in_process;
using lazo::test::slurp;

namespace {

const std::string kSrc = LAZO_SOURCE_DIR;
const std::string kTle = kSrc + "/data/reference.tle";
const std::string kToml = kSrc + "/data/lazo.toml";
const std::string kMounts = kSrc + "/data/mounts.toml";
const std::string kGoodStation = "-34.587353,-58.520116,25";

// ---- Fixture files ---------------------------------------------------------------------------
// Inputs live in one directory shared by the test processes (ctest may run shards of the table
// at once), made once per build of lazo and atomically (renamed into place). Outputs go to a
// directory of each process, "{OUT}" in the table.
std::string fixture_dir() {
  static const std::string d = [] {
    const auto stamp = fs::last_write_time(LAZO_CLI).time_since_epoch().count();
    return ::testing::TempDir() + "lazo_bad_input_" + std::to_string(stamp) + "/";
  }();
  return d;
}
std::string path(const std::string& name) { return fixture_dir() + name; }
std::string out_dir() {
  return ::testing::TempDir() + "lazo_bad_input_out_" + std::to_string(::getpid());
}

struct Files {
  std::string missing = path("missing.txt");
  std::string directory = path("a_directory");
  std::string empty = path("empty.txt");
  std::string huge = path("huge.tle");               // 16 MiB of good sets, a broken one at the end
  std::string garbage = path("garbage.bin");         // binary noise
  std::string under_file = path("empty.txt/child");  // a path through a regular file
  std::string dangling = path("dangling_link");
  // Mode 000; root reads such a file anyway, so as root it is /proc/self/mem, which opens and
  // then fails its first read (EIO at address 0) for everyone.
  std::string unreadable = ::geteuid() == 0 ? std::string("/proc/self/mem")
                                            : path("unreadable.txt");
  std::string plan = path("good.lzp");         // a valid native plan
  std::string labosat = path("good.labosat");  // a valid labosat-v1 file
  std::string plan_truncated = path("truncated.lzp");
  std::string plan_flipped = path("flipped.lzp");  // one byte changed: CRC must catch it
  std::string labosat_flipped = path("flipped.labosat");
  std::string eop_bad_row = path("bad_row.finals");
  std::string toml_bad_value = path("bad_value.toml");
  std::string toml_bad_age = path("bad_age.toml");  // [elements] limit not a positive number
  std::string toml_soft_above_hard = path("soft_above_hard.toml");
  std::string toml_no_age_limit = path("no_age_limit.toml");
  std::string mount_bad_model = path("bad_model.toml");  // a mount whose model has an unknown term
  std::string mount_big_model = path("big_model.toml");  // 12 terms: too many for a RECORD frame
  std::string sightings = path("night.csv");  // 12 synthetic sightings (tools/align_sightings.hpp)
  std::string sightings_bad_row = path("bad_row_night.csv");  // row 3's axis0_deg not a number
  std::string sightings_unknown = path("unknown_night.csv");  // row 2 names no known target
  std::string iss_unreadable = path(
      "iss_unreadable.tle");  // reference.tle with the ISS's line 1 checksum wrong  // 2022
                              // elements used "now" (upload) say nothing
  std::string history = path("history.csv");  // 6 ISS element sets 6 h apart (tle-age)
  // element age limits
  std::string toml_tight_age = path(
      "tight_age.toml");  // hard LEO limit 0.002 d: the reference pass is too old for it
  std::string arsat_unreadable_csv = path(
      "arsat_unreadable.csv");  // tests/data/elements/synthetic.csv, ARSAT 2's eccentricity bad
  std::string plot_directory = path("plot_dir.png");  // a directory with a plot's name
  // outputs, per process
  std::string existing_out = "{OUT}/existing.out";  // must survive failing commands unchanged
  std::string out = "{OUT}/new.out";                // must not appear
  std::string out_directory = "{OUT}/a_directory";  // -o naming a directory
};
const Files& files() {
  static const Files f;
  return f;
}
const std::string kExistingContent = "previous plan, must stay\n";

// ---- Kinds of option and their bad values -------------------------------------------------------
enum class Kind {
  kElementFile,
  kCatalogFile,
  kConfigFile,
  kMountFile,
  kEopFile,
  kPlanFile,
  kTime,
  kDouble,
  kInt,
  kStation,
  kSelector,
  kChoice,
  kRefraction,
  kTsince,
  kRsw,
  kMount,
  kOutputFile,
  kPlotFile,  // outputs that cannot be written; a plot also by its extension
  kOnly,      // no generic bad values: only the option's own (Opt::extra)
};

struct Bad {
  std::string label;         // part of the test name
  std::string value;         // shell text of the value
  std::string mention = {};  // stderr must contain this (default: the option, or the file)
};

std::vector<Bad> file_values(const std::string& wrong_format) {
  const Files& f = files();
  return {{"missing", f.missing, f.missing},
          {"directory", f.directory, f.directory},
          {"empty", f.empty, f.empty},
          {"huge", f.huge, f.huge},
          {"garbage", f.garbage, f.garbage},
          {"wrong_format", wrong_format, wrong_format},
          {"through_file", f.under_file, f.under_file},
          {"dangling_link", f.dangling, f.dangling},
          {"unreadable", f.unreadable, f.unreadable}};
}

std::vector<Bad> bad_values(Kind k) {
  switch (k) {
    case Kind::kElementFile: return file_values(kToml);
    case Kind::kCatalogFile: {
      // An element file whose malformed TLE sets are skipped with a warning: the
      // huge file's one bad set at its end is an error only with --strict.
      auto v = file_values(kToml);
      for (Bad& b : v)
        if (b.label == "huge") b = {"huge_strict", files().huge + " --strict", files().huge + ":"};
      return v;
    }
    case Kind::kConfigFile: {
      auto v = file_values(kTle);
      v.erase(v.begin() + 2);  // an empty TOML file is a valid config without stations
      v.push_back({"bad_value", files().toml_bad_value, files().toml_bad_value});
      v.push_back({"bad_element_age", files().toml_bad_age, "elements.hard_age_days_leo"});
      v.push_back({"soft_age_above_hard", files().toml_soft_above_hard,
                   "soft_age_days_deep is above hard_age_days_deep"});
      return v;
    }
    case Kind::kMountFile: return file_values(kTle);
    case Kind::kEopFile: {
      auto v = file_values(kTle);
      v.push_back({"bad_row", files().eop_bad_row, files().eop_bad_row});
      return v;
    }
    case Kind::kPlanFile: {
      auto v = file_values(kTle);
      v.push_back({"truncated", files().plan_truncated, files().plan_truncated});
      v.push_back({"flipped_byte", files().plan_flipped, files().plan_flipped});
      v.push_back({"labosat_flipped_byte", files().labosat_flipped, files().labosat_flipped});
      return v;
    }
    case Kind::kTime:
      return {{"words", "someday"},
              {"empty", "''"},
              {"month_13", "2022-13-01T00:00:00Z"},
              {"feb_30", "2022-02-30T00:00:00Z"},
              {"hour_24", "2022-08-22T24:00:00Z"},
              {"leap_second", "2016-12-31T23:59:60Z"},
              {"seven_digits", "2022-08-22T19:19:26.1234567Z"},
              {"zone_25h", "2022-08-22T19:19:26+25:00"},
              {"trailing", "2022-08-22T19:19:26Zjunk"},
              {"year_5_digits", "99999-01-01T00:00:00Z"}};
    case Kind::kDouble:
      return {{"words", "abc"},      {"empty", "''"},       {"nan", "nan"},          {"inf", "inf"},
              {"minus_inf", "-inf"}, {"overflow", "1e999"}, {"two_numbers", "'1 2'"}};
    case Kind::kInt:
      return {{"words", "abc"},
              {"empty", "''"},
              {"fraction", "1.5"},
              {"overflow", "99999999999999999999"}};
    case Kind::kStation:
      return {{"lat_91", "91,0"},          {"lon_400", "0,400"},
              {"height_1e9", "0,0,1e9"},   {"words", "a,b"},
              {"four_numbers", "1,2,3,4"}, {"nan", "nan,0"},
              {"unknown_name", "nosuch"},  {"empty", "''"}};
    case Kind::kSelector:
      return {{"no_match", "nosuch", "nosuch"}, {"unknown_id", "99999", "99999"}, {"empty", "''"}};
    case Kind::kChoice: return {{"unknown", "bogus"}, {"empty", "''"}};
    case Kind::kRefraction:
      return {{"unknown", "bogus"},  {"pressure_only", "1010"},
              {"words", "1010,abc"}, {"pressure_1e6", "1000000,10"},
              {"nan", "nan,10"},     {"station_without_weather", "station"}};
    case Kind::kTsince:
      return {{"two_fields", "0:10"},
              {"words", "a:b:c"},
              {"zero_step", "0:10:0"},
              {"wrong_direction", "0:10:-1"},
              {"too_many", "0:1e9:1e-6", "too many samples"},
              {"nan", "nan:10:1"}};
    case Kind::kRsw:
      return {{"two", "1,2"},
              {"words", "a,b,c"},
              {"negative", "-1,0,0"},
              {"four", "1,2,3,4"},
              {"huge", "1e9,0,0"}};
    case Kind::kMount: {
      auto v = file_values(kTle);
      v.push_back({"unknown_name", "nosuch"});
      v.push_back(
          {"bad_model_term", files().mount_bad_model, "mount.labosat.model.IH: unknown key"});
      return v;
    }
    case Kind::kOutputFile: {
      const Files& f = files();
      return {{"missing_directory", f.missing + "/x.out", f.missing},
              {"directory", f.directory, f.directory},
              {"through_file", f.under_file, f.under_file}};
    }
    case Kind::kPlotFile: {
      const Files& f = files();
      return {{"missing_directory", f.missing + "/x.png", f.missing},
              {"directory", f.plot_directory, f.plot_directory},
              {"through_file", f.under_file + ".png", f.under_file},
              {"unknown_extension", "{OUT}/x.gif", ".png, .svg or .pdf"},
              {"no_extension", "{OUT}/x", ".png, .svg or .pdf"}};
    }
    case Kind::kOnly: return {};
  }
  return {};
}

// ---- Commands ---------------------------------------------------------------------------------
struct Opt {
  std::string name;  // "--step-ms"; "" for the positional argument
  Kind kind;
  std::vector<Bad> extra = {};         // values bad for this option only (ranges, combinations)
  std::vector<std::string> drop = {};  // options of the working line to leave out (exclusions)
};
struct Command {
  std::string label;                                      // "look" (unique per entry)
  std::vector<std::pair<std::string, std::string>> good;  // a working invocation: option, value
  std::vector<Opt> opts;
  // Commands that talk to a board, a rotator or a server: their working line points at a
  // closed local port, so it fails at the connection (exit 1, one line naming the endpoint),
  // and each bad value must be refused (exit 2) before any connection is tried.
  std::string peer = {};
};
const std::string kClosed = "127.0.0.1:1";  // nothing listens on port 1 (connection refused)

std::string render(const std::string& command,
                   const std::vector<std::pair<std::string, std::string>>& args) {
  std::string s = command;
  for (const auto& [o, v] : args) {
    s += " ";
    if (!o.empty()) s += o + (v.empty() ? "" : " ");
    s += v;
  }
  return s;
}

// The command word of an entry ("propagate" for "propagate_tsince", "plan-info" for "plan_info").
std::string command_of(const std::string& label) {
  if (label.rfind("plan_info", 0) == 0) return "plan-info";
  if (label.rfind("tle_age", 0) == 0) return "tle-age";
  return label.substr(0, label.find('_'));
}

std::vector<Command> commands() {
  const std::vector<Opt> observer = {
      {"--station", Kind::kStation},
      {"--config", Kind::kConfigFile},
      {"--eop", Kind::kEopFile, {}, {"--dut1"}},
      {"--dut1", Kind::kDouble, {{"above", "1.5"}, {"below", "-0.95"}}}};
  auto with = [](std::vector<Opt> a, const std::vector<Opt>& b) {
    a.insert(a.end(), b.begin(), b.end());
    return a;
  };
  const Opt refraction{"--refraction", Kind::kRefraction};
  const std::string pass_at = "2022-08-22T19:45:00Z";
  std::vector<Command> c;
  c.push_back({"tle",
               {{"", kTle}, {"--at", "2022-08-23T00:00:00Z"}},
               {{"", Kind::kElementFile},
                {"--sat", Kind::kSelector},
                {"--format", Kind::kChoice},
                {"--at", Kind::kTime}}});
  c.push_back({"propagate_tsince",
               {{"--elements", kTle}, {"--sat", "25544"}, {"--tsince", "0:10:5"}},
               {{"--elements", Kind::kCatalogFile},
                {"--sat", Kind::kSelector},
                {"--tsince", Kind::kTsince},
                {"--format", Kind::kChoice},
                {"--opsmode", Kind::kChoice}}});
  c.push_back({"propagate_window",
               {{"--elements", kTle},
                {"--sat", "iss"},
                {"--from", "2022-08-22T19:40:00Z"},
                {"--to", "2022-08-22T19:50:00Z"},
                {"--step", "60"}},
               {{"--from", Kind::kTime},
                {"--to", Kind::kTime, {{"before_from", "2022-08-22T19:00:00Z"}}},
                {"--step",
                 Kind::kDouble,
                 {{"zero", "0"}, {"negative", "-60"}, {"sub_microsecond", "1e-9"}}}}});
  c.push_back(
      {"look",
       {{"--elements", kTle},
        {"--sat", "iss"},
        {"--from", "2022-08-22T19:40:00Z"},
        {"--to", "2022-08-22T19:41:00Z"},
        {"--step-ms", "10000"},
        {"--station", kGoodStation}},
       with({{"--elements",
              Kind::kCatalogFile,
              {{"selected_set_unreadable", files().iss_unreadable, "its element set was skipped"}}},
             {"--sat", Kind::kSelector},
             {"--from",
              Kind::kTime,
              {{"elements_too_old", "2022-06-01T00:00:00Z", "--allow-old-elements"}}},
             {"--to",
              Kind::kTime,
              {{"before_from", "2022-08-22T19:00:00Z"},
               {"elements_too_old", "2022-10-01T00:00:00Z", "--allow-old-elements"}}},
             {"--step-ms",
              Kind::kInt,
              {{"zero", "0"}, {"negative", "-1000"}, {"above_a_year", "40000000000"}}},
             {"--format", Kind::kChoice},
             refraction},
            observer)});
  c.push_back(
      {"passes",
       {{"--elements", kTle},
        {"--sat", "iss"},
        {"--station", kGoodStation},
        {"--from", "2022-08-22T00:00:00Z"},
        {"--hours", "12"}},
       with({{"--elements",
              Kind::kCatalogFile,
              {{"selected_set_unreadable", files().iss_unreadable, "its element set was skipped"}}},
             {"--sat", Kind::kSelector},
             {"--from",
              Kind::kTime,
              {{"elements_too_old", "2023-01-01T00:00:00Z", "--allow-old-elements"}}},
             {"--hours",
              Kind::kDouble,
              {{"zero", "0"},
               {"negative", "-1"},
               {"over_a_year", "9000"},
               {"elements_too_old_by_the_end", "1000", "--allow-old-elements"}}},
             {"--min-el", Kind::kDouble, {{"above_90", "95"}, {"below_minus_90", "-95"}}},
             {"--dark", Kind::kDouble, {{"above_90", "91"}}},
             {"--threads", Kind::kInt},
             {"--format", Kind::kChoice},
             refraction},
            observer)});
  c.push_back({"passes_days",
               {{"--elements", kTle},
                {"--all", ""},
                {"--station", kGoodStation},
                {"--from", "2022-08-22T00:00:00Z"},
                {"--days", "1"}},
               {{"--days", Kind::kDouble, {{"zero", "0"}, {"over_a_year", "400"}}},
                {"--to", Kind::kTime, {{"with_days", "2022-08-23T00:00:00Z"}}}}});
  c.push_back({"next",
               {{"--elements", kTle},
                {"--station", kGoodStation},
                {"--from", "2022-08-22T00:00:00Z"},
                {"--within", "12"}},
               with({{"--elements", Kind::kCatalogFile},
                     {"--from",
                      Kind::kTime,
                      {{"elements_too_old", "2026-01-01T00:00:00Z", "--allow-old-elements"}}},
                     {"--within",
                      Kind::kDouble,
                      {{"zero", "0"}, {"negative", "-1"}, {"over_a_year", "1e6"}}},
                     {"--min-el", Kind::kDouble, {{"above_90", "95"}}},
                     {"--hours", Kind::kDouble, {{"not_for_next", "3"}}},
                     {"--format", Kind::kChoice},
                     refraction},
                    observer)});
  const std::vector<std::pair<std::string, std::string>> plan_good = {
      {"--elements", kTle},   {"--sat", "iss"},     {"--station", kGoodStation},
      {"--pass-at", pass_at}, {"--mount", kMounts}, {"--dut1", "-0.0214"},
      {"-o", files().out}};
  c.push_back(
      {"plan", plan_good,
       with({{"--elements",
              Kind::kCatalogFile,
              {{"selected_set_unreadable", files().iss_unreadable, "its element set was skipped"}}},
             {"--sat", Kind::kSelector},
             {"--pass-at",
              Kind::kTime,
              {{"elements_decayed_by_then", "2042-08-22T12:00:00Z", "past the 30 d limit"},
               {"elements_too_old", "2022-10-15T12:00:00Z", "--allow-old-elements"}}},
             {"--mount", Kind::kMount},
             {"--format", Kind::kChoice},
             {"--dt-ms",
              Kind::kInt,
              {{"zero", "0"}, {"negative", "-5"}, {"above_limit", "3000000"}}},
             {"--max-interp-error-deg", Kind::kDouble, {{"zero", "0"}, {"negative", "-1"}}},
             {"--start-el-deg",
              Kind::kDouble,
              {{"above_90", "95"}, {"below_minus_5", "-10"}, {"above_pass", "89"}}},
             {"--min-el", Kind::kDouble, {{"above_90", "95"}}},
             {"--res-az-deg", Kind::kDouble, {{"with_native_format", "0.1"}}},
             {"--from", Kind::kTime, {{"with_pass_at", "2022-08-22T19:00:00Z"}}},
             refraction},
            observer)});
  auto labosat_good = plan_good;
  labosat_good.emplace_back("--format", "labosat-v1");
  c.push_back({"plan_labosat",
               labosat_good,
               {{"--dt-ms", Kind::kInt, {{"zero", "0"}, {"negative", "-5"}}},
                {"--res-az-deg",
                 Kind::kDouble,
                 {{"zero", "0"}, {"negative", "-0.1"}, {"above_90", "100"}, {"too_fine", "1e-9"}}},
                {"--res-el-deg", Kind::kDouble, {{"zero", "0"}, {"negative", "-0.1"}}},
                {"--max-interp-error-deg", Kind::kDouble, {{"zero", "0"}}}}});
  c.push_back(
      {"plan_info", {{"", files().plan}}, {{"", Kind::kPlanFile}, {"--format", Kind::kChoice}}});
  c.push_back(
      {"budget",
       {{"--elements", kTle},
        {"--sat", "iss"},
        {"--station", kGoodStation},
        {"--pass-at", pass_at},
        {"--dut1", "-0.0214"}},
       with({{"--elements",
              Kind::kCatalogFile,
              {{"selected_set_unreadable", files().iss_unreadable, "its element set was skipped"}}},
             {"--sat", Kind::kSelector},
             {"--pass-at",
              Kind::kTime,
              {{"elements_too_old", "2022-10-15T12:00:00Z", "--allow-old-elements"}}},
             {"--from", Kind::kTime, {{"with_pass_at", "2022-08-22T19:00:00Z"}}},
             {"--min-el", Kind::kDouble, {{"above_89", "90"}, {"below_minus_5", "-6"}}},
             {"--dp-km", Kind::kDouble, {{"negative", "-1"}, {"huge", "1e5"}}},
             {"--dp-rsw-km", Kind::kRsw},
             {"--clock-ppm", Kind::kDouble, {{"without_since_sync", "1"}}},
             {"--since-sync-h", Kind::kDouble, {{"without_clock_ppm", "1"}}},
             {"--sync-ms", Kind::kDouble, {{"huge", "2e6"}}},
             {"--res-az-deg", Kind::kDouble, {{"negative", "-1"}, {"above_90", "91"}}},
             {"--res-el-deg", Kind::kDouble, {{"negative", "-1"}}},
             {"--refraction-residual", Kind::kDouble, {{"above_1", "1.5"}}},
             {"--interp-deg", Kind::kDouble, {{"negative", "-1"}}},
             {"--hold-ms", Kind::kDouble, {{"negative", "-1"}}},
             {"--margin", Kind::kDouble, {{"below_1", "0.5"}}},
             {"--mount", Kind::kMount},
             {"--model-rms-arcsec",
              Kind::kDouble,
              {{"negative", "-1"},
               {"above_10_deg", "36001"},
               {"with_mount", "3 --mount " + kMounts}}},
             {"--step-ms", Kind::kInt, {{"zero", "0"}, {"above_60000", "60001"}}},
             {"--format", Kind::kChoice}},
            observer)});
  c.push_back({"budget_next",
               {{"--elements", kTle},
                {"--sat", "iss"},
                {"--station", kGoodStation},
                {"--next", ""},
                {"--from", "2022-08-22T19:00:00Z"}},
               {{"--from", Kind::kTime}, {"--pass-at", Kind::kTime, {{"with_next", pass_at}}}}});
  // tle-age with every output: a failing one must leave none of the others (the --csv is new.out).
  c.push_back({"tle-age",
               {{"", files().history},
                {"--csv", files().out},
                {"--pairs-csv", "{OUT}/pairs.csv"},
                {"--plot", "{OUT}/new.png"}},
               {{"", Kind::kElementFile, {{"one_set_per_object", kTle, "no pair"}}},
                {"--sat", Kind::kSelector},
                {"--max-age-h",
                 Kind::kDouble,
                 {{"zero", "0"}, {"negative", "-1"}, {"over_ten_years", "1e6"}}},
                {"--bins",
                 Kind::kDouble,
                 {{"decreasing", "5,1"}, {"one_edge", "5"}, {"empty_field", "1,,5"}}},
                {"--truth", Kind::kElementFile},
                {"--truth-hours", Kind::kDouble, {{"zero", "0"}, {"negative", "-1"}}},
                {"--truth-step-min",
                 Kind::kDouble,
                 {{"zero", "0"}, {"sub_second", "1e-9"}, {"over_a_day", "2000"}}},
                {"--csv", Kind::kOutputFile},
                {"--pairs-csv", Kind::kOutputFile, {{"same_as_csv", files().out, "--pairs-csv"}}},
                {"--plot", Kind::kPlotFile, {{"same_as_csv", files().out, "--plot"}}},
                {"--format", Kind::kChoice}}});
  // ---- align: fitting a night's sightings (the session needs a terminal: not in the table) ----
  c.push_back(
      {"align",
       {{"--sightings", files().sightings},
        {"--mount", kMounts},
        {"--station", kGoodStation},
        {"--plot", "{OUT}/new.png"}},
       with({{"--sightings", Kind::kOnly,
              [] {
                auto v = file_values(kTle);
                v.push_back(
                    {"bad_row", files().sightings_bad_row, files().sightings_bad_row + ":4:"});
                v.push_back({"unknown_target", files().sightings_unknown,
                             "'Nostar' is not a catalog star"});
                return v;
              }()},
             {"--mount", Kind::kMount},
             {"--plot",
              Kind::kPlotFile,
              {{"same_as_sightings", files().sightings, "--plot names the sightings file"}}},
             {"--rotator",
              Kind::kOnly,
              {{"with_sightings", "hamlib:1", "--sightings excludes --rotator"}}},
             {"--min-el",
              Kind::kDouble,
              {{"above_89", "89.5"},
               {"above_max_el", "85", "--min-el: 85 is not below --max-el 80"}}},
             {"--max-el", Kind::kDouble, {{"zero", "0"}}},
             {"--mask",
              Kind::kOnly,
              {{"words", "north:10"},
               {"decreasing", "90:10,45:20", "--mask: azimuth 45 does not increase"},
               {"az_360", "360:10"},
               {"empty_item", "0:10,,90:20"}}},
             {"--sun-cone-deg", Kind::kDouble, {{"negative", "-1"}}},
             {"--max-mag", Kind::kDouble, {{"faint", "7"}}},
             {"--fine-deg",
              Kind::kDouble,
              {{"zero", "0"}, {"above_coarse", "2", "--fine-deg: 2 is not below --coarse-deg 1"}}},
             {"--coarse-deg", Kind::kDouble, {{"zero", "0"}}},
             {"--timeout-ms", Kind::kInt, {{"zero", "0"}}},
             {"--sky-time", Kind::kOnly, {{"words", "christmas", "--sky-time"}}},
             refraction},
            observer)});
  // ---- simulate, tle-age, upload, board, track, fetch ----
  c.push_back({"simulate",
               {{"", files().plan}, {"--elements", kTle}},
               {{"", Kind::kPlanFile, {{"labosat_plan", files().labosat, files().labosat}}},
                {"--elements", Kind::kCatalogFile},
                {"--sat", Kind::kSelector},
                {"--truth", Kind::kElementFile},
                {"--clock-ppm", Kind::kDouble, {{"huge", "1e7"}}},
                {"--time-bias-s", Kind::kDouble, {{"a_day", "86400"}}},
                {"--backlash-deg", Kind::kDouble, {{"negative", "-0.1"}, {"nine", "9"}}},
                {"--az-offset-deg", Kind::kDouble, {{"above_360", "400"}}},
                {"--el-index-deg", Kind::kDouble, {{"above_90", "95"}}},
                {"--tilt-north-deg", Kind::kDouble, {{"above_90", "95"}}},
                {"--tilt-east-deg", Kind::kDouble, {{"above_90", "95"}}},
                {"--truth-model",
                 Kind::kOnly,
                 {{"empty", "''"},
                  {"no_value", "IA"},
                  {"not_a_number", "IA=x"},
                  {"unknown_term", "IH=1.3", "term \"IH\" for a az-el mount"},
                  {"twice", "IA=1,ia=2", "given twice"},
                  {"above_10_deg", "IA=1.3,IE=11", "IE=11: must be within -10..10 deg"},
                  {"trailing_comma", "IA=1,"}}},
                {"--beam-half-angle-deg", Kind::kDouble, {{"negative", "-1"}, {"above_90", "95"}}},
                {"--min-el", Kind::kDouble, {{"above_90", "95"}, {"below_minus_90", "-95"}}},
                {"--hysteresis-usteps", Kind::kDouble, {{"negative", "-0.1"}, {"above_1", "1.5"}}},
                {"--dp-km", Kind::kDouble, {{"negative", "-1"}, {"huge", "1e5"}}}}});
  c.push_back(
      {"upload",
       {{"", files().plan}, {"--tcp", kClosed}, {"--no-time-sync", ""}},
       {{"", Kind::kPlanFile},
        {"--tcp",
         Kind::kChoice,
         {{"no_port", "127.0.0.1"},
          {"port_99999", "127.0.0.1:99999"},
          {"port_words", "127.0.0.1:abc"}}},
        {"--baud", Kind::kInt, {{"unsupported", "12345"}, {"zero", "0"}}},
        {"--lead-s", Kind::kInt, {{"below_5", "4"}, {"above_3600", "3601"}, {"negative", "-60"}}},
        {"--battery-mah", Kind::kDouble, {{"negative", "-1"}}},
        {"--protocol", Kind::kChoice, {{"native_plan_over_labosat", "labosat-v1", "labosat-v1"}}},
        {"--port", Kind::kOnly, {{"with_tcp", "/dev/ttyUSB0", "--port"}, {"empty", "''"}}}},
       kClosed});
  c.push_back(
      {"upload_elements",
       {{"--elements", kTle},
        {"--sat", "iss"},
        {"--station", kGoodStation},
        {"--mount", kMounts},
        {"--tcp", kClosed},
        {"--config", files().toml_no_age_limit}},
       with({{"--elements", Kind::kCatalogFile},
             {"--sat", Kind::kSelector},
             // a valid model that plan and track take, but whose mount record is longer than
             // one link frame (elements mode)
             {"--mount",
              Kind::kMount,
              {{"model_too_big_for_a_frame", files().mount_big_model, "at most 11 terms"}}},
             {"--min-el", Kind::kDouble, {{"above_90", "95"}, {"below_minus_90", "-95"}}},
             {"--sun-exclusion-deg", Kind::kDouble, {{"negative", "-1"}, {"above_180", "181"}}},
             {"", Kind::kOnly, {{"with_elements", files().plan, "plan file"}}},
             refraction},
            observer),
       kClosed});
  c.push_back(
      {"board",
       {{"", "status"}, {"--tcp", kClosed}},
       {{"", Kind::kOnly, {{"unknown", "dance", "dance"}}},
        {"--tcp", Kind::kChoice, {{"no_port", "127.0.0.1"}, {"port_99999", "127.0.0.1:99999"}}},
        {"--baud", Kind::kInt, {{"unsupported", "12345"}}},
        {"--battery-mah", Kind::kDouble, {{"negative", "-1"}}},
        {"--format", Kind::kChoice},
        {"--count", Kind::kInt, {{"negative", "-1"}}},
        {"--interval-s",
         Kind::kDouble,
         {{"zero", "0"}, {"negative", "-1"}, {"above_an_hour", "3601"}}}},
       kClosed});
  c.push_back({"track",
               {{"--elements", kTle},
                {"--sat", "iss"},
                {"--station", kGoodStation},
                {"--from", "2022-08-22T19:40:00Z"},
                {"--rotator", "rotctld:" + kClosed}},
               with({{"--elements", Kind::kCatalogFile},
                     {"--sat", Kind::kSelector},
                     {"--rotator",
                      Kind::kChoice,
                      {{"no_port", "rotctld:127.0.0.1"},
                       {"hamlib_model_words", "hamlib:abc"},
                       {"port_99999", "rotctld:127.0.0.1:99999"}}},
                     {"--pass-at", Kind::kTime},
                     {"--from",
                      Kind::kTime,
                      {{"elements_too_old", "2022-10-15T12:00:00Z", "--allow-old-elements"}}},
                     {"--to", Kind::kTime, {{"before_from", "2022-08-22T19:00:00Z"}}},
                     {"--mount", Kind::kMount},
                     {"--time-scale", Kind::kDouble, {{"zero", "0"}, {"negative", "-1"}}},
                     {"--min-el", Kind::kDouble, {{"above_90", "95"}}},
                     {"--interval-s", Kind::kDouble, {{"zero", "0"}, {"negative", "-1"}}},
                     {"--rate-deg-s", Kind::kDouble, {{"zero", "0"}, {"negative", "-1"}}},
                     {"--accel-deg-s2", Kind::kDouble, {{"zero", "0"}, {"negative", "-1"}}},
                     {"--lead-s", Kind::kDouble, {{"negative", "-1"}, {"an_hour", "3600"}}},
                     {"--timeout-ms", Kind::kInt, {{"zero", "0"}, {"negative", "-1"}}},
                     refraction},
                    observer),
               kClosed});
  // The pass of --pass-at with the run's clock (--from) elsewhere: one that is over at --from is
  // refused before the rotator is tried.
  c.push_back(
      {"track_pass_at",
       {{"--elements", kTle},
        {"--sat", "iss"},
        {"--station", kGoodStation},
        {"--pass-at", pass_at},
        {"--from", "2022-08-22T19:40:00Z"},
        {"--rotator", "rotctld:" + kClosed}},
       {{"--from",
         Kind::kOnly,
         {{"after_the_pass", "2022-08-22T20:30:00Z", "ended 39 min 37 s before --from"},
          {"years_after_the_pass", "2026-01-01T00:00:00Z", "days old at --from: fetch new ones"}}}},
       kClosed});
  c.push_back(
      {"fetch",
       {{"--url", "http://" + kClosed + "/gp.php"},
        {"--cache", "{OUT}/a_directory"},
        {"--timeout", "5"}},
       {{"--url", Kind::kChoice, {{"ftp", "ftp://example.org/x"}, {"no_scheme", "example.org"}}},
        {"--cache",
         Kind::kOnly,
         {{"a_file", files().empty, files().empty},
          {"through_file", files().under_file, files().under_file},
          {"empty", "''"}}},
        {"--format", Kind::kChoice},
        {"--timeout", Kind::kDouble, {{"zero", "0"}, {"negative", "-1"}}},
        {"--warn-age-days", Kind::kDouble, {{"negative", "-1"}}},
        {"--group", Kind::kOnly, {{"with_url", "stations", "--group"}, {"empty", "''"}}}},
       kClosed});
  c.push_back(
      {"fetch_catnr",
       {{"--catnr", "25544"}, {"--cache", "{OUT}/a_directory"}, {"--timeout", "5"}},
       {{"--catnr", Kind::kInt, {{"zero", "0"}, {"ten_digits", "1234567890"}, {"negative", "-5"}}},
        {"--name", Kind::kOnly, {{"with_catnr", "ISS", "--name"}}}},
       kClosed});  // CelesTrak's address from LAZO_CELESTRAK_URL (set_offline_peers)
  // ---- element age in propagate and simulate, a bad OMM record in a
  // catalog (skipped unless --strict; asking for it is an error) ----
  c.push_back(
      {"propagate_age",
       {{"--elements", kTle},
        {"--sat", "iss"},
        {"--from", "2022-08-22T19:40:00Z"},
        {"--to", "2022-08-22T19:50:00Z"},
        {"--step", "60"}},
       {{"--from",
         Kind::kOnly,
         {{"elements_too_old", "2022-06-01T00:00:00Z", "--allow-old-elements"}}},
        {"--config",
         Kind::kConfigFile,
         {{"tight_age_limit", files().toml_tight_age, "--allow-old-elements"}}},
        {"--elements",
         Kind::kOnly,
         {{"selected_set_unreadable", files().iss_unreadable, "its element set was skipped"}}}}});
  c.push_back({"propagate_tsince_age",
               {{"--elements", kTle}, {"--sat", "25544"}, {"--tsince", "0:10:5"}},
               {{"--tsince",
                 Kind::kOnly,
                 {{"elements_too_old", "0:44640:1440", "--allow-old-elements"}}}}});
  c.push_back({"simulate_age",
               {{"", files().plan}, {"--elements", kTle}},
               {{"--config",
                 Kind::kConfigFile,
                 {{"tight_age_limit", files().toml_tight_age, "--allow-old-elements"}}}}});
  c.push_back({"passes_omm",
               {{"--elements", files().arsat_unreadable_csv},
                {"--sat", "iss"},
                {"--station", kGoodStation},
                {"--from", "2022-08-22T19:19:26Z"},
                {"--hours", "3"}},
               {{"--sat",
                 Kind::kOnly,
                 {{"selected_record_unreadable", "40941", "its element set was skipped"}}},
                {"--elements",
                 Kind::kOnly,
                 {{"strict", files().arsat_unreadable_csv + " --strict",
                   files().arsat_unreadable_csv + ":3: ECCENTRICITY"}}}}});
  // the lighting filters (--dark, --twilight, --visible, --sunlit/--eclipsed)
  // of passes, next, plan, budget and track (pass_select.hpp).
  const std::vector<Opt> light_filters = {
      {"--dark", Kind::kDouble, {{"above_90", "91"}, {"below_minus_90", "-91"}}},
      {"--twilight", Kind::kDouble, {{"above_90", "91"}, {"below_minus_90", "-91"}}},
      {"--eclipsed", Kind::kOnly, {{"with_sunlit", "", "--sunlit excludes --eclipsed"}}}};
  const auto with_sunlit = [](std::vector<std::pair<std::string, std::string>> good) {
    good.emplace_back("--visible", "");
    good.emplace_back("--sunlit", "");
    return good;
  };
  c.push_back({"passes_light",
               with_sunlit({{"--elements", kTle},
                            {"--sat", "iss"},
                            {"--station", kGoodStation},
                            {"--from", "2022-08-22T00:00:00Z"},
                            {"--hours", "12"}}),
               light_filters});
  c.push_back({"next_light",
               with_sunlit({{"--elements", kTle},
                            {"--station", kGoodStation},
                            {"--from", "2022-08-22T00:00:00Z"},
                            {"--within", "12"}}),
               light_filters});
  auto plan_next = plan_good;
  plan_next.erase(std::remove_if(plan_next.begin(), plan_next.end(),
                                 [](const auto& kv) { return kv.first == "--pass-at"; }),
                  plan_next.end());
  plan_next.emplace_back("--next", "");
  plan_next.emplace_back("--from", "2022-08-22T19:00:00Z");
  c.push_back({"plan_light", with_sunlit(plan_next), light_filters});
  c.push_back({"budget_light",
               with_sunlit({{"--elements", kTle},
                            {"--sat", "iss"},
                            {"--station", kGoodStation},
                            {"--next", ""},
                            {"--from", "2022-08-22T19:00:00Z"}}),
               light_filters});
  c.push_back({"track_light",
               with_sunlit({{"--elements", kTle},
                            {"--sat", "iss"},
                            {"--station", kGoodStation},
                            {"--from", "2022-08-22T19:40:00Z"},
                            {"--rotator", "rotctld:" + kClosed}}),
               light_filters, kClosed});
  // ---- [defaults] in the config, several --sat, lazo fetch --file ----
  // Configs written here (once per build, each atomically), in a directory of their own.
  struct Section4 {
    std::string dir = ::testing::TempDir() + "lazo_bad_input_s4_" +
                      std::to_string(fs::last_write_time(LAZO_CLI).time_since_epoch().count()) +
                      "/";
    std::string toml(const std::string& name, const std::string& defaults) const {
      const std::string p = dir + name + ".toml", tmp = p + ".tmp." + std::to_string(::getpid());
      if (fs::exists(p)) return p;
      fs::create_directories(dir);
      std::ofstream(tmp) << "[station.home]\nlatitude = -34.587353\nlongitude = "
                            "-58.520116\nheight_m = 25\n[defaults]\n"
                         << defaults;
      fs::rename(tmp, p);
      return p;
    }
  };
  const Section4 s4;
  const std::string favs = "satellites = [\"iss\", 40941]\n", el = "elements = \"" + kTle + "\"\n";
  const std::string defaults_good = s4.toml("good",
                                            "station = \"home\"\n" + favs + el + "min_el = 10\n");
  const std::string defaults_one = s4.toml("one",
                                           "station = \"home\"\nsatellites = [\"iss\"]\n" + el);
  c.push_back(
      {"passes_defaults",
       {{"--config", defaults_good}, {"--from", "2022-08-22T00:00:00Z"}, {"--hours", "12"}},
       {{"--sat",
         Kind::kSelector,
         {{"one_of_two_unmatched", "iss,nosuch", "nosuch"},
          {"empty_in_list", "iss,,40941", "--sat"}}},
        {"--all", Kind::kOnly, {{"with_sat", "--sat iss", "--all"}}},
        {"--config",
         Kind::kOnly,
         {{"unknown_key", s4.toml("unknown_key", "stations = \"home\"\n"),
           "defaults.stations: unknown key"},
          {"unknown_station", s4.toml("unknown_station", "station = \"lab\"\n"),
           "defaults.station: unknown station \"lab\""},
          {"station_not_a_string", s4.toml("station_number", "station = 3\n"),
           "defaults.station: expected a string"},
          {"min_el_95", s4.toml("min_el_95", "min_el = 95\n"), "defaults.min_el: 95 is outside"},
          {"satellite_with_comma", s4.toml("comma", "satellites = [\"iss,25544\"]\n"), "no commas"},
          {"satellite_id_zero", s4.toml("id_zero", "satellites = [0]\n"), "defaults.satellites[0]"},
          {"favourite_not_in_file",
           s4.toml("not_in_file", "station = \"home\"\nsatellites = [\"nosuch\"]\n" + el),
           "[defaults] satellites in"},
          {"elements_missing",
           s4.toml("elements_missing",
                   "station = \"home\"\n" + favs + "elements = \"nosuch.tle\"\n"),
           s4.dir + "nosuch.tle"},
          {"no_station", s4.toml("no_station", favs + el),
           "give --station or set [defaults] station in"},
          {"no_elements", s4.toml("no_elements", "station = \"home\"\n" + favs),
           "set [defaults] elements in"},
          {"no_satellites", s4.toml("no_satellites", "station = \"home\"\n" + el),
           "set [defaults] satellites in"}}}}});
  c.push_back(
      {"next_defaults",
       {{"--config", defaults_good}, {"--from", "2022-08-22T00:00:00Z"}, {"--within", "12"}},
       {{"--sat", Kind::kSelector, {{"one_of_two_unmatched", "iss,nosuch", "nosuch"}}},
        {"--all", Kind::kOnly, {{"with_sat", "--sat iss", "--all"}}}}});
  c.push_back(
      {"look_defaults",
       {{"--config", defaults_one},
        {"--from", "2022-08-22T19:40:00Z"},
        {"--to", "2022-08-22T19:41:00Z"},
        {"--step-ms", "10000"}},
       {{"--sat",
         Kind::kOnly,
         {{"two", "iss,25544", "works on one satellite, got 2"},
          {"repeated", "iss --sat 25544", "works on one satellite"}}},
        {"--config", Kind::kOnly, {{"two_favourites", defaults_good, "lists 2 (iss, 40941)"}}}}});
  // upload --elements takes --station and --sat from [defaults] (2022 elements: no age limit).
  const std::string no_limit = "[elements]\nsoft_age_days_leo = 36600\nhard_age_days_leo = 36600\n";
  c.push_back(
      {"upload_defaults",
       {{"--elements", kTle},
        {"--mount", kMounts},
        {"--tcp", kClosed},
        {"--config", s4.toml("upload", "station = \"home\"\nsatellites = [\"iss\"]\n" + no_limit)}},
       {{"--config",
         Kind::kOnly,
         {{"two_favourites", s4.toml("upload_two", "station = \"home\"\n" + favs + no_limit),
           "works on one satellite"},
          {"no_station", s4.toml("upload_no_station", "satellites = [\"iss\"]\n" + no_limit),
           "set [defaults] station in"}}},
        {"--sat", Kind::kOnly, {{"two", "iss,25544", "works on one satellite"}}}},
       kClosed});
  c.push_back({"fetch_file",
               {{"--file", kTle}, {"--group", "imported"}, {"--cache", "{OUT}/a_directory"}},
               {{"--file", Kind::kElementFile},
                {"--group", Kind::kOnly, {{"empty", "''"}, {"no_letters", "'&&'", "--group"}}},
                {"--catnr", Kind::kOnly, {{"with_file", "25544", "--file"}}},
                {"--force", Kind::kOnly, {{"with_file", "", "--force"}}},
                {"--format",
                 Kind::kOnly,
                 {{"unknown", "bogus", "--format"}, {"not_the_files", "omm-json", kTle}}}}});
  return c;
}

// The working `lazo plan` line without its -o.
std::string plan_args() {
  for (const Command& c : commands()) {
    if (c.label != "plan") continue;
    std::vector<std::pair<std::string, std::string>> a;
    for (const auto& kv : c.good)
      if (kv.first != "-o") a.push_back(kv);
    return render("plan", a);
  }
  return {};
}

// ---- Cases ------------------------------------------------------------------------------------
struct Case {
  std::string name;
  std::string args;
  int rc = 2;
  std::string mention;
  std::string stdout_redirect = {};
};
// ctest and gtest name a case by its name, not by its bytes.
void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

std::string sanitize(std::string s) {
  for (char& ch : s)
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  return s;
}

std::vector<Case> cases() {
  std::vector<Case> out;
  for (const Command& c : commands()) {
    const std::string cmd = command_of(c.label);
    for (const Opt& o : c.opts) {
      std::vector<Bad> values = bad_values(o.kind);
      values.insert(values.end(), o.extra.begin(), o.extra.end());
      for (const Bad& b : values) {
        std::vector<std::pair<std::string, std::string>> args;
        for (const auto& kv : c.good)
          if (std::find(o.drop.begin(), o.drop.end(), kv.first) == o.drop.end()) args.push_back(kv);
        bool replaced = false;
        for (auto& [name, value] : args) {
          if (name == o.name) {
            value = b.value;
            replaced = true;
          }
        }
        if (!replaced) args.emplace_back(o.name, b.value);
        Case k;
        k.name = sanitize(c.label + "_" + (o.name.empty() ? "file" : o.name.substr(2)) + "_" +
                          b.label);
        k.args = render(cmd, args);
        k.mention = !b.mention.empty() ? b.mention : o.name.empty() ? b.value : o.name;
        out.push_back(k);
      }
    }
    // an option without its value, an unknown option, a stray argument
    if (!c.good.empty() && !c.good.back().first.empty() && !c.good.back().second.empty()) {
      auto args = c.good;
      const std::string opt = args.back().first;
      args.back().second = "";
      out.push_back({sanitize(c.label + "_value_missing"), render(cmd, args), 2, opt});
    }
    out.push_back(
        {sanitize(c.label + "_unknown_option"), render(cmd, c.good) + " --bogus", 2, "--bogus"});
    if (c.label == cmd)
      out.push_back(
          {sanitize(c.label + "_stray_argument"), render(cmd, c.good) + " stray", 2, "stray"});
  }
  const Files& f = files();
  const std::string plan = plan_args();
  // Outputs that cannot be written: nothing half-written, an existing file kept as it was.
  out.push_back(
      {"plan_output_in_missing_directory", plan + " -o " + f.missing + "/x.lzp", 2, f.missing});
  out.push_back({"plan_output_is_a_directory", plan + " -o " + f.out_directory, 2, "a_directory"});
  out.push_back({"plan_csv_in_missing_directory_keeps_existing_output",
                 plan + " -o " + f.existing_out + " --csv " + f.missing + "/x.csv", 2, f.missing});
  out.push_back({"plan_output_through_a_file", plan + " -o " + f.under_file, 2, f.under_file});
  out.push_back({"plan_bad_dt_keeps_existing_output", plan + " -o " + f.existing_out + " --dt-ms 0",
                 2, "--dt-ms"});
  out.push_back({"plan_csv_same_as_output", plan + " -o " + f.out + " --csv " + f.out, 2, "--csv"});
  out.push_back({"tle_stdout_full", "tle " + kTle, 1, "stdout", "> /dev/full"});
  out.push_back({"plan_info_stdout_full", "plan-info " + f.plan, 1, "stdout", "> /dev/full"});
  out.push_back({"unknown_command", "bogus", 2, "bogus"});
  // A labosat-v1 upload of a pass that is over (by this host's clock, which the
  // upload gives the board) is refused before the connection; --watch only with status.
  out.push_back({"upload_labosat_v1_pass_over",
                 "upload " + f.labosat + " --protocol labosat-v1 --tcp " + kClosed, 2,
                 "the pass ended"});
  out.push_back(
      {"board_watch_without_status", "board park --watch --tcp " + kClosed, 2, "--watch"});
  out.push_back({"no_command", "", 2, "lazo"});
  // figures: budget --table (the per-sample rows; text format only, JSON
  // always carries the samples) is a flag: with JSON, or given a value, it is refused.
  for (const Command& c : commands()) {
    if (c.label != "budget") continue;
    const std::string budget = render("budget", c.good);
    out.push_back(
        {"budget_table_with_format_json", budget + " --table --format json", 2, "--table"});
    out.push_back({"budget_table_with_a_value", budget + " --table=bogus", 2, "--table"});
  }
  // help: a mistyped option is named as unknown with the nearest option of
  // that command (not reported as the required option it was meant to be); an option a
  // command does not take is unknown; the nearest command for an unknown one; an option given
  // twice. tests/tools/test_cli_help.cpp checks every command's options the same way.
  const std::string typo_tail = " --sat iss --station " + kGoodStation +
                                " --from 2022-08-22T00:00:00Z --hours 12";
  out.push_back({"passes_typo_elements", "passes --elemnts " + kTle + typo_tail, 2,
                 "lazo: passes: unknown option --elemnts (did you mean --elements?)"});
  out.push_back({"passes_typo_station",
                 "passes --elements " + kTle + " --sat iss --stattion " + kGoodStation +
                     " --from 2022-08-22T00:00:00Z --hours 12",
                 2, "lazo: passes: unknown option --stattion (did you mean --station?)"});
  out.push_back({"passes_typo_prefix",
                 "passes --elements " + kTle + " --sat iss --sta " + kGoodStation +
                     " --from 2022-08-22T00:00:00Z --hours 12",
                 2, "lazo: passes: unknown option --sta (did you mean --station?)"});
  out.push_back({"next_takes_no_hours",
                 "next --elements " + kTle + " --station " + kGoodStation + " --hours 3", 2,
                 "lazo: next: unknown option --hours (see lazo next --help)"});
  out.push_back({"unknown_command_nearest", "pases", 2,
                 "lazo: unknown command \"pases\" (did you mean passes?)"});
  out.push_back({"unknown_top_level_option", "--verison", 2,
                 "lazo: unknown option --verison (did you mean --version?)"});
  out.push_back({"look_step_twice",
                 "look --elements " + kTle +
                     " --sat iss --from 2022-08-22T19:40:00Z --to 2022-08-22T19:41:00Z --station " +
                     kGoodStation + " --step-ms 10 --step-ms 20",
                 2, "lazo: look: --step-ms: 2 values given, it takes one"});
  // ---- times people use -------------------------------------------------------------------------
  // Every time option refuses a time without a zone (not silently UTC) with the hint, and a
  // malformed relative time; every command that prints times refuses an unknown --tz (the C
  // library would print UTC without a word).
  std::map<std::string, bool> tz_done;
  for (const Command& c : commands()) {
    const std::string cmd = command_of(c.label);
    for (const Opt& o : c.opts) {
      if (o.kind != Kind::kTime) continue;
      // Only the time options of the working line (the others conflict with it, e.g. --to with
      // --days).
      if (std::none_of(c.good.begin(), c.good.end(),
                       [&](const auto& kv) { return kv.first == o.name; }))
        continue;
      const std::string opt = o.name.substr(2);
      const auto with_value = [&](const std::string& v) {
        auto args = c.good;
        bool replaced = false;
        for (auto& [name, value] : args) {
          if (name == o.name) {
            value = v;
            replaced = true;
          }
        }
        if (!replaced) args.emplace_back(o.name, v);
        return render(cmd, args);
      };
      out.push_back({sanitize(c.label + "_" + opt + "_zone_less"),
                     with_value("2022-08-22T19:45:00"), 2,
                     o.name + ": \"2022-08-22T19:45:00\" has no time zone: add Z for UTC or an "
                              "offset like +01:00"});
      out.push_back({sanitize(c.label + "_" + opt + "_date_only"), with_value("2022-08-22"), 2,
                     "has no time zone"});
      out.push_back({sanitize(c.label + "_" + opt + "_bad_relative"), with_value("now+2x"), 2,
                     o.name + ": bad relative time"});
      out.push_back({sanitize(c.label + "_" + opt + "_relative_without_unit"), with_value("now+2"),
                     2, o.name + ": bad relative time"});
    }
    if (cmd == "fetch" || tz_done[cmd]) continue;
    tz_done[cmd] = true;
    out.push_back({sanitize(c.label + "_tz_unknown"), render(cmd, c.good) + " --tz Europe/Madird",
                   2, "--tz: unknown time zone \"Europe/Madird\""});
    out.push_back({sanitize(c.label + "_tz_path"), render(cmd, c.good) + " --tz ../../etc/passwd",
                   2, "--tz: unknown time zone"});
  }
  return out;
}

void write(const std::string& p, const std::string& content) {
  std::ofstream(p, std::ios::binary) << content;
}

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (std::size_t p = s.find(from); p != std::string::npos; p = s.find(from, p + to.size()))
    s.replace(p, from.size(), to);
  return s;
}

// The input files, made once (the first process to finish renames its copy into place).
void ensure_fixture() {
  const std::string final_dir = fixture_dir().substr(0, fixture_dir().size() - 1);
  if (fs::exists(final_dir + "/ready")) return;
  const std::string tmp = final_dir + ".making." + std::to_string(::getpid());
  const auto at = [&](const std::string& p) { return tmp + "/" + p.substr(fixture_dir().size()); };
  const Files& f = files();
  fs::remove_all(tmp);
  fs::create_directories(at(f.directory));
  write(at(f.empty), "");
  {
    const std::string one = slurp(kTle);
    std::ofstream h(at(f.huge), std::ios::binary);
    std::size_t n = 0;
    while (n < (16u << 20)) {
      h << one;
      n += one.size();
    }
    h << "1 25544U 98067A   22234.80516302  .00007508  00000+0  13799-3 0  999X\n";
  }
  {
    std::string g;
    std::uint32_t x = 12345;
    for (int i = 0; i < 4096; ++i) {
      x = x * 1103515245u + 12345u;
      g.push_back(static_cast<char>(x >> 24));
    }
    write(at(f.garbage), g);
  }
  fs::create_symlink(f.missing + ".target", at(f.dangling));
  if (::geteuid() != 0) {
    write(at(f.unreadable), slurp(kTle));
    ::chmod(at(f.unreadable).c_str(), 0);
  }
  write(at(f.eop_bad_row), std::string(7, ' ') + "59813.00 I  0.2xx000\n");
  write(at(f.toml_bad_value), "[station.unsam]\nlatitude = \"south\"\nlongitude = 0\n");
  write(at(f.toml_bad_age), "[elements]\nhard_age_days_leo = -1\n");
  write(at(f.toml_soft_above_hard), "[elements]\nsoft_age_days_deep = 100\n");
  {
    std::string t = slurp(kTle);
    const std::size_t p = t.find(" 0  9999\n");
    t[p + 7] = '0';
    write(at(f.iss_unreadable), t);
  }
  write(at(f.toml_no_age_limit),
        "[elements]\nsoft_age_days_leo = 36600\nhard_age_days_leo = 36600\n");
  {
    std::string m = slurp(kMounts);
    write(at(f.mount_bad_model), m + "\n[mount.labosat.model]\nrms_arcsec = 10\nIH = 1.3\n");
    write(at(f.mount_big_model), m + "\n[mount.labosat.model]\nrms_arcsec = 10\nIA = 1.3\n"
                                     "IE = -0.4\nAN = 0.2\nAW = -0.15\nCA = 0.05\nNPAE = 0.03\n"
                                     "TF = 0.02\nSA = 0.001\nSE = -0.001\nHASA2 = 0.01\n"
                                     "HACA2 = -0.01\nHESA2 = 0.01\n");
  }
  {
    lazo::test::SyntheticNight night;
    night.truth = "IA=1.3,IE=-0.4,AN=0.2";
    const std::string csv = lazo::test::synthetic_sightings_csv(night);
    write(at(f.sightings), csv);
    std::string bad = csv;
    std::size_t p = 0;
    for (int i = 0; i < 3; ++i) p = bad.find('\n', p) + 1;  // the start of line 4 (row 3)
    const std::size_t comma = bad.find(',',
                                       bad.find(',', bad.find(',', bad.find(',', p) + 1) + 1) + 1);
    bad.replace(comma + 1, 1, "x");
    write(at(f.sightings_bad_row), bad);
    std::string unknown = csv;
    const std::size_t l2 = unknown.find('\n') + 1, c1 = unknown.find(',', l2);
    unknown.replace(c1 + 1, unknown.find(',', c1 + 1) - c1 - 1, "Nostar");
    write(at(f.sightings_unknown), unknown);
  }
  write(at(f.history), lazo::test::iss_history_csv(6, 6.0));
  write(at(f.toml_tight_age), "[elements]\nsoft_age_days_leo = 0.001\nhard_age_days_leo = 0.002\n");
  {
    std::string t = slurp(kSrc + "/tests/data/elements/synthetic.csv");
    t.replace(t.find(".0001518"), 8, ".00x1518");
    write(at(f.arsat_unreadable_csv), t);
  }
  fs::create_directories(at(f.plot_directory));
  const std::string plan = plan_args();
  const auto n = run_lazo_in_process(plan + " -o " + at(f.plan));
  ASSERT_EQ(n.rc, 0) << n.err;
  const auto l = run_lazo_in_process(plan + " --format labosat-v1 -o " + at(f.labosat));
  ASSERT_EQ(l.rc, 0) << l.err;
  std::string p = slurp(at(f.plan));
  write(at(f.plan_truncated), p.substr(0, p.size() / 2));
  p[p.size() / 3] = static_cast<char>(p[p.size() / 3] ^ 0x10);
  write(at(f.plan_flipped), p);
  std::string q = slurp(at(f.labosat));
  q[q.size() / 2] = static_cast<char>(q[q.size() / 2] ^ 0x01);
  write(at(f.labosat_flipped), q);
  write(tmp + "/ready", "");
  std::error_code ec;
  fs::rename(tmp, final_dir, ec);
  if (ec) fs::remove_all(tmp);  // another process was first
  ASSERT_TRUE(fs::exists(final_dir + "/ready"));
}

// A fresh output directory holding an existing output and a directory.
std::string fresh_out_dir() {
  const std::string d = out_dir();
  fs::remove_all(d);
  fs::create_directories(d + "/a_directory");
  write(d + "/existing.out", kExistingContent);
  return d;
}

// `lazo fetch --catnr/--group/--name` asks CelesTrak: here a closed local port instead.
void set_offline_peers() {
  ::setenv("LAZO_CELESTRAK_URL", ("http://" + kClosed + "/gp.php").c_str(), 1);
}

// The checks of one case, run in this process or as the `lazo` process.
void check_case(const Case& c, bool as_process) {
  ASSERT_NO_FATAL_FAILURE(ensure_fixture());
  set_offline_peers();
  const std::string out = fresh_out_dir();
  const std::string args = replace_all(c.args, "{OUT}", out);
  const auto r = as_process ? run_lazo(args, c.stdout_redirect) : run_lazo_in_process(args);
  SCOPED_TRACE("lazo " + args + (as_process ? " (process)" : " (in-process)"));
  EXPECT_EQ(r.rc, c.rc) << r.err;
  ASSERT_FALSE(r.err.empty());
  EXPECT_EQ(r.err.back(), '\n') << r.err;
  EXPECT_EQ(lazo::test::count_lines(r.err), 1) << r.err;
  EXPECT_EQ(r.err.rfind("lazo: ", 0), 0u) << r.err;
  EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(c.mention), std::string::npos)
      << "stderr does not name \"" << c.mention << "\": " << r.err;
  // Outputs: the new one never appears, the existing one is untouched, no temporary is left.
  EXPECT_FALSE(fs::exists(out + "/new.out"));
  EXPECT_EQ(slurp(out + "/existing.out"), kExistingContent);
  EXPECT_TRUE(fs::is_directory(out + "/a_directory"));
  std::size_t entries = 0;
  for (const auto& e : fs::recursive_directory_iterator(out)) {
    ++entries;
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
  }
  EXPECT_EQ(entries, 2u);  // existing.out and a_directory: nothing else was written
  fs::remove_all(out);
}

// One case per command word (the table's first of each, also the unknown command and none at
// all) as the real process: the exit status main returns, the flush of stdout at exit and the
// process's start-up stay covered. (The cases with a stdout redirection run as processes in
// BadInput already.)
std::vector<Case> process_cases() {
  std::vector<Case> out;
  std::map<std::string, bool> seen;
  for (const Case& c : cases()) {
    const std::string word = c.args.substr(0, c.args.find(' '));
    if (c.stdout_redirect.empty() && !seen[word]) {
      out.push_back(c);
      seen[word] = true;
    }
  }
  return out;
}

class BadInput : public ::testing::TestWithParam<Case> {};

// Redirections are the shell's: those cases run as processes only (BadInputProcess).
TEST_P(BadInput, ExitsWithOneLineNamingTheProblem) {
  check_case(GetParam(), !GetParam().stdout_redirect.empty());
}

INSTANTIATE_TEST_SUITE_P(Cli, BadInput, ::testing::ValuesIn(cases()),
                         [](const ::testing::TestParamInfo<Case>& i) { return i.param.name; });

class BadInputProcess : public ::testing::TestWithParam<Case> {};

TEST_P(BadInputProcess, ExitsWithOneLineNamingTheProblem) { check_case(GetParam(), true); }

INSTANTIATE_TEST_SUITE_P(Cli, BadInputProcess, ::testing::ValuesIn(process_cases()),
                         [](const ::testing::TestParamInfo<Case>& i) { return i.param.name; });

// The valid invocation of each table entry works: every bad case differs from it in one value.
TEST(BadInputTable, GoodInvocationsSucceed) {
  ASSERT_NO_FATAL_FAILURE(ensure_fixture());
  set_offline_peers();
  for (const Command& c : commands()) {
    const std::string out = fresh_out_dir();
    const auto r = run_lazo_in_process(
        replace_all(render(command_of(c.label), c.good), "{OUT}", out));
    EXPECT_EQ(r.err.find("internal error"), std::string::npos) << c.label << ": " << r.err;
    if (!c.peer.empty()) {
      // It gets as far as the connection, and fails there in one line naming the endpoint.
      EXPECT_EQ(r.rc, 1) << c.label << ": " << r.err;
      EXPECT_EQ(lazo::test::count_lines(r.err), 1) << c.label << ": " << r.err;
      EXPECT_NE(r.err.find(c.peer), std::string::npos) << c.label << ": " << r.err;
      std::size_t entries = 0;
      for (const auto& e : fs::recursive_directory_iterator(out)) (void)e, ++entries;
      EXPECT_EQ(entries, 2u) << c.label << ": a failed connection leaves nothing behind";
    } else {
      EXPECT_EQ(r.rc, 0) << c.label << ": " << r.err;  // (stderr may hold a note, e.g. on UT1)
    }
    fs::remove_all(out);
  }
}

// A run in this process leaves nothing the next one sees: after a run with --tz and one whose
// --sat came from a config's [defaults], a plain command line prints what the `lazo` process
// prints (stdout, stderr, exit status), not times in the previous zone or an error naming the
// previous run's config.
TEST(BadInputTable, InProcessRunsLeaveNoStateBehind) {
  const std::string cfg = lazo::test::write_temp(
      "stale_origin.toml",
      "[station.home]\nlatitude = -34.587353\nlongitude = -58.520116\nheight_m = 25\n"
      "[defaults]\nstation = \"home\"\nsatellites = [\"nosuch\"]\nelements = \"" +
          kTle + "\"\n");
  const std::string window = " --from 2022-08-22T00:00:00Z --hours 12";
  const std::string plain = "passes --elements " + kTle + " --sat iss --station " + kGoodStation +
                            window;
  const std::string unmatched = "passes --elements " + kTle + " --sat nosuch --station " +
                                kGoodStation + window;

  const auto zoned = run_lazo_in_process(plain + " --tz America/Argentina/Buenos_Aires");
  ASSERT_EQ(zoned.rc, 0) << zoned.err;
  ASSERT_NE(zoned.out.find("aos_local"), std::string::npos) << zoned.out;
  const auto after_zone = run_lazo_in_process(plain), process_plain = run_lazo(plain);
  EXPECT_EQ(after_zone.rc, process_plain.rc);
  EXPECT_EQ(after_zone.out, process_plain.out);
  EXPECT_NE(after_zone.out.find("aos_utc"), std::string::npos) << after_zone.out;

  const auto from_config = run_lazo_in_process("passes --config " + cfg + window);
  ASSERT_EQ(from_config.rc, 2) << from_config.err;
  ASSERT_NE(from_config.err.find("[defaults] satellites in"), std::string::npos) << from_config.err;
  const auto after_config = run_lazo_in_process(unmatched), process_unmatched = run_lazo(unmatched);
  EXPECT_EQ(after_config.rc, 2);
  EXPECT_EQ(after_config.err, process_unmatched.err);
  EXPECT_EQ(after_config.err.find("[defaults]"), std::string::npos) << after_config.err;
  std::remove(cfg.c_str());
}

// The in-process runner splits a command line as /bin/sh does, and refuses what it cannot.
TEST(BadInputTable, InProcessRunnerSplitsLikeTheShell) {
  using lazo::test::shell_words;
  EXPECT_EQ(shell_words("a  'b c' \"d e\" f\\ g ''"),
            (std::vector<std::string>{"a", "b c", "d e", "f g", ""}));
  EXPECT_EQ(shell_words("--table=bogus x'y'z"), (std::vector<std::string>{"--table=bogus", "xyz"}));
  for (const char* bad : {"a > b", "a | b", "$HOME", "a;b", "'open", "*.tle", "~/x", "\"$x\""})
    EXPECT_FALSE(shell_words(bad).has_value()) << bad;
}

// Test names are unique (gtest would refuse the suite otherwise) and every command is covered.
TEST(BadInputTable, CoversEveryCommandOnce) {
  std::map<std::string, int> names;
  for (const Case& c : cases()) ++names[c.name];
  for (const auto& [n, k] : names) EXPECT_EQ(k, 1) << n;
  std::map<std::string, int> per_command;
  for (const Command& c : commands()) ++per_command[command_of(c.label)];
  for (const char* cmd :
       {"tle", "propagate", "look", "passes", "next", "plan", "plan-info", "budget", "simulate",
        "tle-age", "upload", "board", "track", "fetch", "align"})
    EXPECT_GE(per_command[cmd], 1) << cmd;
}

}  // namespace

// ---- Regressions of bugs the fuzzers found (docs/reliability.md) --------------------------------
namespace {

std::string write_bytes(const std::string& name, const std::vector<std::uint8_t>& b) {
  const std::string p = ::testing::TempDir() + "lazo_fuzz_regression_" +
                        std::to_string(::getpid()) + "_" + name;
  std::ofstream(p, std::ios::binary)
      .write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
  return p;
}

}  // namespace

// plan-info sampled a native plan every 10 ms from the first keyframe to the last: a valid
// plan of 20000 keyframes 35.8 min apart (1.4 years) took ~4e9 Hermite evaluations (hours).
// It now samples at most ~1e6 points; the statistics of a real pass (minutes) are unchanged.
TEST(FuzzRegression, PlanInfoOnAPlanSpanningYearsFinishes) {
  std::vector<lazo::Keyframe> kf(20000);
  for (std::size_t i = 0; i < kf.size(); ++i)
    kf[i] = lazo::Keyframe{
        static_cast<std::int64_t>(i) * lazo::kPlanMaxKeyframeStepUs, {0, 0}, {0.0F, 0.0F}};
  lazo::PlanView v{};
  v.header.start = lazo::Instant::from_unix_s(1'661'196'000);
  v.header.norad_id = 25544;
  v.header.elements_epoch = v.header.start;
  v.header.station = lazo::Geodetic{-34.6, -58.5, 25.0};
  v.keyframes = kf.data();
  v.keyframe_count = kf.size();
  const auto size = lazo::encoded_plan_size(v);
  ASSERT_TRUE(size.has_value());
  std::vector<std::uint8_t> bytes(*size);
  ASSERT_TRUE(lazo::encode_plan(v, bytes.data(), bytes.size()).has_value());
  const std::string p = write_bytes("years.lzp", bytes);
  const auto r = run_lazo("plan-info " + p + " --format json");
  EXPECT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("\"keyframes\": 20000"), std::string::npos) << r.out;
  std::remove(p.c_str());
}

// A LABOSAT1 file whose start azimuth is INT32_MAX steps passed labosat_validate, and the
// replay in plan-info overflowed int32 (UBSan: signed integer overflow in LabosatReplay).
// labosat_validate now refuses starts beyond kLabosatMaxStartSteps: exit 2, one line.
TEST(FuzzRegression, PlanInfoRefusesALabosatStartThatWouldOverflow) {
  std::vector<std::uint8_t> d(64 + 4 + 4, 0);
  std::memcpy(d.data(), "LABOSAT1", 8);
  const auto put = [&](std::size_t off, std::uint32_t v) { lazo::put_u32_be(v, d.data() + off); };
  put(8, 1'661'196'000);  // reference time
  put(12, 1);             // one word
  put(20, 0xFFFFFFFFu);   // no culmination
  put(24, 1);             // clockwise
  put(28, 0x7FFFFFFFu);   // start azimuth: INT32_MAX steps
  const double step = 0.05625;
  std::uint64_t bits = 0;
  std::memcpy(&bits, &step, sizeof bits);
  for (std::size_t off : {32u, 40u}) {
    put(off, static_cast<std::uint32_t>(bits >> 32));
    put(off + 4, static_cast<std::uint32_t>(bits));
  }
  put(48, 1000);
  put(52, 25544);
  put(64, lazo::labosat_pack(1000, 15, 0));
  put(68, lazo::crc32(d.data(), 68));
  const std::string p = write_bytes("overflow.labosat", d);
  const auto r = run_lazo("plan-info " + p);
  EXPECT_EQ(r.rc, 2) << r.err;
  EXPECT_EQ(lazo::test::count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("start position"), std::string::npos) << r.err;
  std::remove(p.c_str());
}
