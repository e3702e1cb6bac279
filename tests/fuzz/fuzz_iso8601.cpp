// core parse_iso8601 with the round trips
//   parse -> format_iso8601(6 digits) -> parse  gives the same Instant
//   from_civil(to_civil(t)) == t
// and error columns inside the text (or one past its end).
#include "fuzz.hpp"
#include "lazo/time/instant.hpp"

using namespace lazo;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 128) return 0;
  const char* text = reinterpret_cast<const char*>(data);
  const auto r = parse_iso8601(text, size);
  if (!r) {
    FUZZ_CHECK(r.error().code != TimeError::kOk);
    FUZZ_CHECK(r.error().column >= 1 && r.error().column <= size + 1);
    FUZZ_CHECK(to_string(r.error().code) != nullptr);
    return 0;
  }
  const Instant t = *r;
  const CivilTime c = to_civil(t);
  const auto back = from_civil(c);
  FUZZ_CHECK(back.has_value() && *back == t);
  char buf[kIsoBufferSize];
  for (int digits : {0, 3, 6}) {
    const std::size_t n = format_iso8601(t, digits, buf, sizeof buf);
    FUZZ_CHECK(n < sizeof buf);
    if (n == 0) continue;  // year outside what the writer prints
    FUZZ_CHECK(buf[n] == '\0');
    const auto again = parse_iso8601(buf, n);
    FUZZ_CHECK(again.has_value());
    if (digits == 6) FUZZ_CHECK(*again == t);
  }
  return 0;
}
