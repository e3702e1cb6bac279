#include "lazo/host/io/element_record_io.hpp"

#include <fmt/format.h>

#include "lazo/host/io/elements_io.hpp"
#include "lazo/host/io/errors.hpp"

namespace lazo::host {

std::vector<std::uint8_t> element_record_bytes(const ElementSet& e) {
  std::vector<std::uint8_t> out(kElementRecordBytes);
  const auto r = encode_element_record(e, out.data(), out.size());
  if (!r) {
    char text[160];
    describe(r.error(), text, sizeof text);
    throw InputError(fmt::format("{} ({}): no element record: {}", e.name, e.norad_id, text));
  }
  return out;
}

std::vector<std::uint8_t> element_record_from_file(const std::filesystem::path& path,
                                                   std::string_view selector) {
  const std::vector<ElementSet> sets = read_elements(path);
  return element_record_bytes(select(sets, selector));
}

}  // namespace lazo::host
