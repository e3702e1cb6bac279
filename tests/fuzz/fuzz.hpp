// Shared helpers of the libFuzzer targets (tests/fuzz/fuzz_*.cpp, one target per file).
// A target is `extern "C" int LLVMFuzzerTestOneInput(const uint8_t*, size_t)`; it returns 0
// and signals a finding by crashing: a sanitizer report, an uncaught exception, or a failed
// FUZZ_CHECK (a property the code promises, e.g. a round trip).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <string_view>

#include "lazo/elements/elements.hpp"
#include "lazo/host/io/errors.hpp"

#define FUZZ_CHECK(cond)                                                                    \
  do {                                                                                      \
    if (!(cond)) {                                                                          \
      std::fprintf(stderr, "lazo fuzz: property failed at %s:%d: %s\n", __FILE__, __LINE__, \
                   #cond);                                                                  \
      std::abort();                                                                         \
    }                                                                                       \
  } while (0)

namespace lazo::fuzz {

inline std::string_view as_text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

// A host parser may refuse its input only with an InputError carrying one non-empty line
// (the CLI prints it after "lazo: " and exits 2). Any other exception escapes the target and
// libFuzzer reports it as a crash. Returns true when f() completed.
template <class F>
bool accepts(F&& f) {
  try {
    f();
    return true;
  } catch (const lazo::host::InputError& e) {
    const std::string_view m = e.what();
    FUZZ_CHECK(!m.empty());
    FUZZ_CHECK(m.find('\n') == std::string_view::npos);
    return false;
  }
}

// A core describe() result: NUL-terminated within the buffer, the returned length matching.
template <class E>
void check_describe(const E& err) {
  char buf[512];
  std::memset(buf, 'x', sizeof buf);
  const std::size_t n = describe(err, buf, sizeof buf);
  FUZZ_CHECK(n < sizeof buf);
  FUZZ_CHECK(std::strlen(buf) == n);
  FUZZ_CHECK(n > 0);
}

// Bit-exact double equality (so that -0.0 != 0.0 and NaN == NaN of the same payload).
inline bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
inline bool same_bits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Every field of two element sets, bit for bit; the name and the designator only on request
// (TLE lines 1-2 carry no name; OMM writers rewrite "98067A" as "1998-067A").
inline bool same_elements(const ElementSet& a, const ElementSet& b, bool name = false,
                          bool designator = true) {
  return a.norad_id == b.norad_id && (!name || std::strcmp(a.name, b.name) == 0) &&
         (!designator || std::strcmp(a.intl_designator, b.intl_designator) == 0) &&
         a.classification == b.classification && a.epoch == b.epoch &&
         same_bits(a.mean_motion_rev_day, b.mean_motion_rev_day) &&
         same_bits(a.eccentricity, b.eccentricity) &&
         same_bits(a.inclination_deg, b.inclination_deg) && same_bits(a.raan_deg, b.raan_deg) &&
         same_bits(a.arg_perigee_deg, b.arg_perigee_deg) &&
         same_bits(a.mean_anomaly_deg, b.mean_anomaly_deg) &&
         same_bits(a.mean_motion_dot_rev_day2, b.mean_motion_dot_rev_day2) &&
         same_bits(a.mean_motion_ddot_rev_day3, b.mean_motion_ddot_rev_day3) &&
         same_bits(a.bstar_per_earth_radii, b.bstar_per_earth_radii) &&
         a.ephemeris_type == b.ephemeris_type && a.element_set_no == b.element_set_no &&
         a.rev_at_epoch == b.rev_at_epoch;
}

}  // namespace lazo::fuzz
