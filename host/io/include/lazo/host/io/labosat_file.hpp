// Plan files on disk that are not lazo native plans: the LABOSAT1 file `lazo plan --format
// labosat-v1` writes (docs/cli-plan.md: magic, header fields at 8.., words at 64, CRC-32
// trailer), and the whole-file byte read every plan-file reader starts from. One definition
// for plan-info, upload and simulate.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "lazo/wire/labosat.hpp"

namespace lazo::host {

inline constexpr char kLabosatFileMagic[8] = {'L', 'A', 'B', 'O', 'S', 'A', 'T', '1'};
inline constexpr std::size_t kLabosatFileHeaderBytes = 64;
inline constexpr std::size_t kLabosatFileTrailerBytes = 4;

struct LabosatFile {
  LabosatHeader header;
  LabosatSettings settings;
  std::uint32_t dt_ms = 0;
  std::uint32_t norad_id = 0;
  std::vector<std::uint32_t> words;
};

std::vector<std::uint8_t> encode_labosat_file(const LabosatFile& f);
// Decodes and validates (CRC, reserved bytes, direction, step sizes, labosat_validate);
// InputError naming `name` and the byte offset otherwise.
LabosatFile decode_labosat_file(const std::vector<std::uint8_t>& d, const std::string& name);

}  // namespace lazo::host
