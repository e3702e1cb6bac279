// Whole-file reads at the host edge: every reader of a user's file (elements, plans, configs,
// mounts, EOP, ephemerides, dP(age) tables) opens and reads it here, so each fails the same way.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace lazo::host {

// The whole contents of path. what says what the file should be, for the messages ("an element
// file", "a TOML file"). One InputError (exit 2) naming the file:
//   PATH: no such file
//   PATH: is a directory, not WHAT
//   PATH: cannot open: REASON        (permissions, ...)
//   PATH: cannot read: REASON        (the first read fails: EISDIR, EIO, ...)
// and a RuntimeError (exit 1) "PATH: read failed after N bytes: REASON" when the medium fails
// part-way through.
std::string read_file_text(const std::filesystem::path& path, std::string_view what);
std::vector<std::uint8_t> read_file_bytes(const std::filesystem::path& path, std::string_view what);

}  // namespace lazo::host
