// The OMM reader targets (fuzz_omm_csv/json/xml.cpp): read, and when the input held element
// sets, write them in the same format and read that back: the same sets, field for field
// (the writers promise numbers that read back to the identical double and the EPOCH exact to
// the microsecond).
#pragma once

#include <string>
#include <vector>

#include "fuzz.hpp"
#include "lazo/host/io/elements_io.hpp"

namespace lazo::fuzz {

inline bool plain_ascii(const char* s) {
  for (; *s != '\0'; ++s)
    if (static_cast<unsigned char>(*s) < 0x20 || static_cast<unsigned char>(*s) >= 0x7F)
      return false;
  return true;
}

template <class Read, class Write>
void omm_round_trip(const std::uint8_t* data, std::size_t size, Read read, Write write) {
  std::vector<ElementSet> sets;
  if (!accepts([&] { sets = read(as_text(data, size)); })) return;
  if (sets.empty()) return;
  const std::string text = write(sets);
  std::vector<ElementSet> again;
  try {
    again = read(text);
  } catch (const lazo::host::InputError& e) {
    std::fprintf(stderr, "lazo fuzz: written OMM does not read back: %s\n", e.what());
    std::abort();
  }
  FUZZ_CHECK(again.size() == sets.size());
  for (std::size_t i = 0; i < sets.size(); ++i) {
    // Text survives when it is printable ASCII; other bytes may become U+FFFD (names) or '?'
    // (OBJECT_ID), by design: JSON and XML hold only valid UTF-8 without C0 controls.
    FUZZ_CHECK(same_elements(sets[i], again[i], plain_ascii(sets[i].name), false));
    if (plain_ascii(sets[i].intl_designator))
      FUZZ_CHECK(lazo::host::omm_object_id(sets[i].intl_designator) ==
                 lazo::host::omm_object_id(again[i].intl_designator));
  }
}

}  // namespace lazo::fuzz
