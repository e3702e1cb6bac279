// Element files read by content (host read_elements_text: format detection, then the TLE or
// OMM CSV/JSON/XML reader). What was read must write out in every format that can hold it and
// be detected and read back as that format with the same number of sets.
// Input: byte 0 selects the options (bit 0: no TLE checksum check, bit 1: TLE trailing text).
#include <vector>

#include "fuzz.hpp"
#include "lazo/host/io/elements_io.hpp"

using namespace lazo;
using namespace lazo::host;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  ReadOptions opt;
  opt.verify_checksum = (data[0] & 1u) == 0;
  opt.allow_trailing_text = (data[0] & 2u) != 0;
  const std::string_view text = fuzz::as_text(data + 1, size - 1);
  std::vector<ElementSet> sets;
  if (!fuzz::accepts([&] { sets = read_elements_text(text, "fuzz.txt", opt); })) return 0;
  FUZZ_CHECK(!sets.empty());  // "a file with no element set" is an InputError
  FUZZ_CHECK(detect_element_format(text).has_value());
  for (ElementFormat f : {ElementFormat::kTle, ElementFormat::kOmmCsv, ElementFormat::kOmmJson,
                          ElementFormat::kOmmXml}) {
    std::string out;
    // TLE refuses sets it cannot hold (catalog number past Alpha-5, wide values): InputError
    if (!fuzz::accepts([&] { out = write_elements(sets, f); })) {
      FUZZ_CHECK(f == ElementFormat::kTle);
      continue;
    }
    FUZZ_CHECK(detect_element_format(out) == f);
    std::vector<ElementSet> again;
    FUZZ_CHECK(fuzz::accepts([&] { again = read_elements_text(out, "written"); }));
    FUZZ_CHECK(again.size() == sets.size());
  }
  return 0;
}
