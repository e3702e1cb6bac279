// Elements and SGP4 as the commands load them: one element file read with the --no-checksum
// rule, and for the commands that work on ONE satellite (look, plan, budget) the set --sat
// selects and its propagator. The messages are the ones every command gave before.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "lazo/elements/elements.hpp"
#include "lazo/host/io/config.hpp"
#include "lazo/host/io/elements_io.hpp"
#include "lazo/sgp4/sgp4.hpp"
#include "lazo/time/instant.hpp"

namespace lazo::app {

// Every set of the file (TLE/3LE, OMM CSV/JSON/XML), TLE checksums verified unless no_checksum;
// InputError "PATH: no element sets" when it holds none. Unless strict, a malformed TLE set is
// skipped: recorded in *skipped when given (select_satellite warns), else warned about here
// (warn_skipped: one line, the count and the first FILE:LINE:COLS: reason); strict
// (--strict): the first one is the error.
std::vector<ElementSet> read_element_file(const std::string& path, bool no_checksum,
                                          bool strict = true,
                                          std::vector<host::SkippedSet>* skipped = nullptr);
// The one warning line for skipped sets (nothing when there are none); good: the sets read.
void warn_skipped(const std::vector<host::SkippedSet>& skipped, std::size_t good);
// host::select (then warn_skipped), except that a selector matching a skipped set (and no good set
// of the same object) is an InputError quoting why that set was skipped: asking for the bad one is
// an error. warn = false: no warning (several selectors: the last one warns).
const ElementSet& select_satellite(const std::vector<ElementSet>& sets,
                                   const std::vector<host::SkippedSet>& skipped,
                                   const std::string& selector, bool warn = true);

// The propagator of e, or InputError "NAME (ID): cannot initialise SGP4: CODE" (exit 2).
sgp4::Propagator make_propagator(const ElementSet& e);

struct Satellite {
  ElementSet elements;  // the set --sat selected
  sgp4::Propagator prop;
};

// read_element_file + host::select(sets, selector) + make_propagator.
Satellite load_satellite(const std::string& path, const std::string& selector, bool no_checksum,
                         bool strict = true);

// The first instant in [from, to] at which SGP4 fails (any status but kOk, decay included), to
// 1 ms: a scan at 1 min steps finds the first failing sample, bisection the transition before
// it on the 1 ms grid of `from`: the instant returned fails and the one 1 ms earlier does not (or
// it is `from`); a failure shorter than 1 min between two good samples can be missed. nullopt
// when no sample fails.
struct Sgp4Failure {
  Instant at;
  sgp4::Status status;
};
std::optional<Sgp4Failure> first_sgp4_failure(const sgp4::Propagator& p, Instant from, Instant to);
// "NAME (ID): SGP4 fails from T: REASON" (T to 1 ms): the one line every command gives for it.
std::string sgp4_failure_text(const ElementSet& e, const Sgp4Failure& f);
// first_sgp4_failure(p, from, to) as a RuntimeError (exit 1) of sgp4_failure_text + suffix;
// `seen` (a failing instant the caller saw, in [from, to]) when the scan finds none (a failure
// shorter than its step).
[[noreturn]] void throw_sgp4_failure(const sgp4::Propagator& p, const ElementSet& e, Instant from,
                                     Instant seen, sgp4::Status status, const std::string& suffix);

// ---- Element age ----------------------------------------------------------------------------
// Every command that computes from elements checks their age at the times it computes, here:
// past the soft limit one warning line on stderr with the age and the expected position error
// from the dP(age) model (data/dp-age.csv, compiled in); past the hard limit an InputError
// (exit 2) naming --allow-old-elements and how to refresh, unless allow_old. Limits: the
// config's [elements] table (docs/passes.md "Element age").
struct ElementAgePolicy {
  host::ElementAgeLimits limits;
  bool allow_old = false;  // --allow-old-elements
};

// Deep space as SGP4 means it: period >= 225 min.
bool is_deep_space(const ElementSet& e);
// Signed age of e at t in days (positive: t after the epoch).
double element_age_days(const ElementSet& e, Instant t);

// The age of e over [from, to] (the larger |t - epoch| of the two ends) against the limits.
// Prints the warning (once per call) or throws as described above.
void check_element_age(const ElementSet& e, Instant from, Instant to,
                       const ElementAgePolicy& policy);

// The same for a catalog: sets past the hard limit are dropped (unless allow_old) with one
// warning naming the count and the oldest; one warning for those past the soft limit. When
// every set is past the hard limit, the refusal of check_element_age for the oldest.
std::vector<const ElementSet*> check_element_ages(const std::vector<const ElementSet*>& sets,
                                                  Instant from, Instant to,
                                                  const ElementAgePolicy& policy);
// The same with a window per set (propagate --tsince: minutes since each set's epoch).
struct AgeWindow {
  Instant from, to;
};
std::vector<const ElementSet*> check_element_ages(
    const std::vector<const ElementSet*>& sets,
    const std::function<AgeWindow(const ElementSet&)>& window, const ElementAgePolicy& policy);

}  // namespace lazo::app
