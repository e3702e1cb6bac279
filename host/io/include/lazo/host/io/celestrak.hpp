// CelesTrak GP data over HTTPS (libcurl) into a local cache, and the `celestrak:GROUP` element
// source accepted wherever an element file is (read_elements). docs/fetch.md describes it.
//
// Queries are CelesTrak's documented GP query URLs
//   https://celestrak.org/NORAD/elements/gp.php?GROUP=stations&FORMAT=CSV
//   ...?CATNR=25544, ...?NAME=ISS (a part of the name), and any --url given verbatim.
// The provider's etiquette is kept:
//  - a query answered less than 2 h ago (CelesTrak's update interval) is not asked again
//    unless forced: the cached file is used;
//  - every request after the first carries If-Modified-Since with the server's Last-Modified;
//    304 keeps the cache;
//  - any status other than 200 (or 304 to a conditional request) stops with one error;
//    nothing is retried.
// The body must parse as the requested format (and hold at least one element set) before it
// replaces the cached file, which is written to a temporary file in the cache directory and
// renamed over the old one: a failure at any point leaves the cache exactly as it was.
//
// Environment:
//   LAZO_CELESTRAK_URL  base of the GP queries (default https://celestrak.org/NORAD/elements/
//                       gp.php); tests point it at a local server.
//   XDG_CACHE_HOME      the cache is $XDG_CACHE_HOME/lazo, else $HOME/.cache/lazo.
//   LAZO_OFFLINE        when set (non-empty), `celestrak:GROUP` never fetches.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "lazo/elements/elements.hpp"
#include "lazo/host/io/elements_io.hpp"
#include "lazo/time/instant.hpp"

namespace lazo::host {

inline constexpr std::string_view kCelestrakDefaultBaseUrl =
    "https://celestrak.org/NORAD/elements/gp.php";
inline constexpr std::int64_t kCelestrakMinIntervalS = 2 * 3600;  // CelesTrak updates every 2 h
inline constexpr std::string_view kCelestrakSourcePrefix = "celestrak:";

enum class FetchQuery : std::uint8_t { kGroup, kCatnr, kName, kUrl };

struct FetchRequest {
  FetchQuery query = FetchQuery::kGroup;
  std::string value;                    // group name, catalog number, name text or URL
  std::optional<ElementFormat> format;  // default: OMM CSV (kUrl: detected from the content)
  std::filesystem::path cache_dir;      // empty: default_cache_dir()
  bool force = false;                   // ignore the 2 h interval (still conditional)
  double timeout_s = 60.0;              // whole transfer, connection included
  std::int64_t min_interval_s = kCelestrakMinIntervalS;
};

enum class FetchOutcome : std::uint8_t {
  kDownloaded,   // 200: the cache holds the new body
  kNotModified,  // 304: the cached file is current
  kCacheFresh,   // answered less than min_interval_s ago: no request made
  kImported,     // import_elements: a local file went into the cache
};

struct FetchResult {
  FetchOutcome outcome;
  std::string url;
  std::filesystem::path file;  // the cached element file
  ElementFormat format;
  std::size_t bytes = 0;         // size of the cached file
  Instant checked;               // when the server was last asked (now, for a request)
  std::vector<ElementSet> sets;  // parsed from the cached file
};

// $XDG_CACHE_HOME/lazo, else $HOME/.cache/lazo. RuntimeError when neither is set.
std::filesystem::path default_cache_dir();
// LAZO_CELESTRAK_URL or kCelestrakDefaultBaseUrl.
std::string celestrak_base_url();
// The URL a request asks (values percent-encoded); InputError for an unusable value
// (empty, a catalog number that is not 1..9 digits, a URL that is not http(s)://).
std::string fetch_url(const FetchRequest& request);
// The cache file of a request: gp-group-NAME.csv, gp-catnr-N.json, gp-name-TEXT.tle,
// url-HASH.csv (names reduced to [a-z0-9._-]); a sidecar FILE.meta keeps the URL, the time of
// the last answer and the server's Last-Modified.
std::filesystem::path fetch_cache_file(const FetchRequest& request, ElementFormat format);

// Performs the request with the etiquette above. RuntimeError (one line, naming the URL) for a
// network failure, a timeout, a non-200 status, a truncated transfer or a body that is not
// valid element data; InputError for a bad request. The cache is unchanged on every error.
FetchResult fetch_elements(const FetchRequest& request);

// `lazo fetch --file PATH [--group NAME]`: a local element file into the cache as the group
// NAME (default: the file name without its extension), so that `celestrak:NAME` reads it
// offline. The file is validated as a download is (every set read, TLE checksums verified,
// at least one set; the format detected unless given) and written as it is to the group's
// cache file of its format (temporary file, then rename), with a sidecar whose url is
// "file:" + the absolute path: the newest answer of the group for celestrak:NAME, but not an
// answer of CelesTrak (a later `lazo fetch --group NAME` asks the server, unconditionally).
// InputError (bad file, bad group) or RuntimeError (cannot write); the cache is unchanged on
// every error. The result's url is that "file:" name.
struct ImportRequest {
  std::filesystem::path file;
  std::string group;                    // empty: the file's stem
  std::optional<ElementFormat> format;  // default: detected from the content
  std::filesystem::path cache_dir;      // empty: default_cache_dir()
};
FetchResult import_elements(const ImportRequest& request);

// Ages of the element sets at `now`: count, newest/oldest epoch age, and how many are older
// than warn_after_days. The CLI prints it; warning() is empty when nothing is too old.
struct ElementAge {
  std::size_t count = 0;
  double newest_age_days = 0;
  double oldest_age_days = 0;
  double median_age_days = 0;
  std::size_t older_than_threshold = 0;
  double threshold_days = 0;
  [[nodiscard]] std::string summary() const;
  [[nodiscard]] std::string warning() const;
};
inline constexpr double kDefaultElementAgeWarnDays = 3.0;
ElementAge element_age(const std::vector<ElementSet>& sets, Instant now,
                       double warn_after_days = kDefaultElementAgeWarnDays);

// "celestrak:GROUP" (case-insensitive prefix)?
bool is_celestrak_source(std::string_view spec);
// Element sets of celestrak:GROUP from the default cache (any cached format of the group, the
// most recently answered first); when the group is not cached and LAZO_OFFLINE is unset, it is
// fetched (OMM CSV) first. A warning line goes to stderr when element sets are older than
// kDefaultElementAgeWarnDays. InputError when the group is not cached and fetching is off.
std::vector<ElementSet> read_celestrak_source(std::string_view spec, const ReadOptions& options);

}  // namespace lazo::host
