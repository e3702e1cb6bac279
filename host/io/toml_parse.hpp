// Internal to lazo::host: TOML text -> table, a syntax error becoming one InputError line
// "FILE:LINE:COLUMN: description". Shared by the station and mount config readers.
#pragma once

#include <fmt/format.h>

#include <toml++/toml.h>
#include <string>
#include <string_view>

#include "lazo/host/io/errors.hpp"

namespace lazo::host::detail {

inline toml::table parse_toml(std::string_view text, const std::string& display_name) {
  try {
    return toml::parse(text, display_name);
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("{}:{}:{}: {}", display_name, e.source().begin.line,
                                 e.source().begin.column, e.description()));
  }
}

}  // namespace lazo::host::detail
