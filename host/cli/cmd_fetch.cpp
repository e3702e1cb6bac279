// lazo fetch (--group NAME | --catnr N | --name TEXT | --url URL) [--format omm-csv|omm-json|tle]
//            [--cache DIR] [--force] [--timeout S] [--warn-age-days D]
// lazo fetch --file PATH [--group NAME] [--format F] [--cache DIR] [--warn-age-days D]
// CelesTrak GP data (or a local file, for offline use) into the element cache
// (lazo/host/io/celestrak.hpp, docs/fetch.md).
#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "cli.hpp"
#include "lazo/host/io/celestrak.hpp"
#include "lazo/host/io/errors.hpp"

namespace lazo::cli {
namespace {

struct FetchArgs {
  std::string group, catnr, name, url, file;
  std::string format;
  std::string cache;
  bool force = false;
  double timeout_s = 60.0;
  double warn_age_days = host::kDefaultElementAgeWarnDays;
};

std::string ago(std::int64_t us) {
  const std::int64_t s = us / kMicrosPerSecond;
  if (s < 120) return fmt::format("{} s ago", s);
  if (s < 7200) return fmt::format("{} min ago", s / 60);
  return fmt::format("{:.1f} h ago", static_cast<double>(s) / 3600.0);
}

// lazo fetch --file: no network; the same report as a download.
int run_import(const FetchArgs& a) {
  if (!a.catnr.empty() || !a.name.empty() || !a.url.empty())
    throw host::InputError(
        "--file imports into a group: give --group NAME (default: the file name), not --catnr, "
        "--name or --url");
  if (a.force) throw host::InputError("--force: --file asks no server");
  host::ImportRequest rq;
  rq.file = a.file;
  rq.group = a.group;
  if (!a.format.empty()) {
    rq.format = host::element_format_from_name(a.format);
    if (!rq.format)
      throw host::InputError(
          fmt::format("--format: \"{}\" is not one of omm-csv, omm-json, omm-xml, tle", a.format));
  }
  if (!a.cache.empty()) rq.cache_dir = a.cache;
  const host::FetchResult r = host::import_elements(rq);
  const std::string group = a.group.empty() ? std::filesystem::path(a.file).stem().string()
                                            : a.group;
  std::printf("file      %s\n", a.file.c_str());
  std::printf(
      "result    imported %zu element sets (%zu bytes): --elements celestrak:%s reads them\n",
      r.sets.size(), r.bytes, group.c_str());
  std::printf("cache     %s (%s, %zu bytes)\n", r.file.string().c_str(),
              std::string(host::to_string(r.format)).c_str(), r.bytes);
  const host::ElementAge age = host::element_age(r.sets, now_utc(), a.warn_age_days);
  std::printf("elements  %s\n", age.summary().c_str());
  if (const std::string w = age.warning(); !w.empty())
    std::fprintf(stderr, "lazo: warning: %s\n", w.c_str());
  return 0;
}

int run_fetch(const FetchArgs& a) {
  if (!a.file.empty()) return run_import(a);
  const int given = !a.group.empty() + !a.catnr.empty() + !a.name.empty() + !a.url.empty();
  if (given != 1) throw host::InputError("give exactly one of --group, --catnr, --name and --url");
  if (!a.catnr.empty() && a.catnr.find_first_not_of('0') == std::string::npos)
    throw host::InputError(
        fmt::format("--catnr: \"{}\" is not a catalog number (1 to 999999999)", a.catnr));
  if (!a.cache.empty()) {
    // The cache must be (or be creatable as) a directory: a path that is, or goes through, a
    // file is bad input, refused before any download.
    std::error_code ec;
    for (std::filesystem::path p = a.cache; !p.empty(); p = p.parent_path()) {
      if (std::filesystem::exists(p, ec)) {
        if (!std::filesystem::is_directory(p, ec))
          throw host::InputError(
              fmt::format("--cache {}: {} is not a directory", a.cache, p.string()));
        break;
      }
      if (p == p.parent_path()) break;
    }
  }
  host::FetchRequest rq;
  if (!a.group.empty()) rq.query = host::FetchQuery::kGroup, rq.value = a.group;
  else if (!a.catnr.empty()) rq.query = host::FetchQuery::kCatnr, rq.value = a.catnr;
  else if (!a.name.empty()) rq.query = host::FetchQuery::kName, rq.value = a.name;
  else rq.query = host::FetchQuery::kUrl, rq.value = a.url;
  if (!a.format.empty()) {
    rq.format = host::element_format_from_name(a.format);
    if (!rq.format || *rq.format == host::ElementFormat::kOmmXml)
      throw host::InputError(
          fmt::format("--format: \"{}\" is not one of omm-csv, omm-json, tle", a.format));
  }
  if (!a.cache.empty()) rq.cache_dir = a.cache;
  rq.force = a.force;
  rq.timeout_s = a.timeout_s;

  const host::FetchResult r = host::fetch_elements(rq);
  const Instant t = now_utc();
  std::printf("url       %s\n", r.url.c_str());
  switch (r.outcome) {
    case host::FetchOutcome::kDownloaded:
      std::printf("result    downloaded %zu bytes (HTTP 200)\n", r.bytes);
      break;
    case host::FetchOutcome::kNotModified:
      std::printf("result    not modified (HTTP 304): the cached file is current\n");
      break;
    case host::FetchOutcome::kCacheFresh:
      std::printf(
          "result    not asked: answered %s, CelesTrak updates every 2 h (--force to ask now)\n",
          ago(t - r.checked).c_str());
      break;
    case host::FetchOutcome::kImported:  // run_import
      break;
  }
  std::printf("cache     %s (%s, %zu bytes)\n", r.file.string().c_str(),
              std::string(host::to_string(r.format)).c_str(), r.bytes);
  const host::ElementAge age = host::element_age(r.sets, t, a.warn_age_days);
  std::printf("elements  %s\n", age.summary().c_str());
  if (const std::string w = age.warning(); !w.empty())
    std::fprintf(stderr, "lazo: warning: %s\n", w.c_str());
  return 0;
}

}  // namespace

Command add_fetch(CLI::App& app) {
  auto a = std::make_shared<FetchArgs>();
  CLI::App* sub =
      app.add_subcommand("fetch", "Download CelesTrak GP elements into the cache (docs/fetch.md)");
  sub->add_option("--group", a->group, "CelesTrak group (stations, active, weather, ...)");
  sub->add_option("--catnr", a->catnr, "NORAD catalog number (1 to 9 digits)");
  sub->add_option("--name", a->name, "Objects whose name contains this text");
  sub->add_option("--url", a->url, "Any http(s) URL serving TLE or OMM");
  sub->add_option("--file", a->file,
                  "Import this local element file into the cache as --group NAME (default: its "
                  "file name), for offline use");
  sub->add_option("--format", a->format, "omm-csv (default), omm-json or tle");
  sub->add_option("--cache", a->cache,
                  "Cache directory (default $XDG_CACHE_HOME/lazo or ~/.cache/lazo)");
  sub->add_flag("--force", a->force, "Ask even if the same query was answered less than 2 h ago");
  sub->add_option("--timeout", a->timeout_s, "Give up after this many seconds (default 60)");
  add_number(sub, "--warn-age-days", a->warn_age_days,
             "Warn about element sets older than this (default 3)",
             Range{0, kInfinity, true, true, "", "{0}: {1} must be a number of days > 0"});
  sub->footer(
      "Environment: LAZO_CELESTRAK_URL replaces https://celestrak.org/NORAD/elements/gp.php "
      "(tests, mirrors).");
  return {sub, [a] { return run_fetch(*a); }};
}

}  // namespace lazo::cli
