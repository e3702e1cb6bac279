// Host side of the board's elements mode: the binary element record
// (core element_record.hpp, docs/element-record.md) of an element set read from TLE or OMM.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string_view>
#include <vector>

#include "lazo/elements/elements.hpp"
#include "lazo/wire/element_record.hpp"

namespace lazo::host {

// The record of one element set. InputError (with the field and offset) if the record cannot
// hold it (catalog number > 999,999,999, non-finite value, e >= 1, ...).
std::vector<std::uint8_t> element_record_bytes(const ElementSet& e);

// The record of the object `selector` (select() of elements_io.hpp: the latest epoch) in a TLE
// or OMM file. InputError for unreadable files, no match, or a set the record cannot hold.
std::vector<std::uint8_t> element_record_from_file(const std::filesystem::path& path,
                                                   std::string_view selector);

}  // namespace lazo::host
