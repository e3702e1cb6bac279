// Byte helpers of the plan targets. libFuzzer mutations almost never keep a CRC right, so a
// target may first "repair" its input: rewrite the frame (total length, block lengths clamped
// to the data, every block CRC and the trailer) of a lazo native plan, or the trailer CRC of a
// labosat-v1 file, and so reach the payload decoders with arbitrary payloads.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "lazo/base/crc32.hpp"
#include "lazo/wire/plan_format.hpp"

namespace lazo::fuzz {

inline std::uint32_t get_le32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}
inline void put_le32(std::uint32_t v, std::uint8_t* p) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}

// Rewrites a lazo native plan's frame in place (docs/formats.md section 2). Leaves bytes that
// do not fit a whole block frame as they are (the decoder then reports a length mismatch).
inline void repair_native(std::vector<std::uint8_t>& d) {
  if (d.size() < kPlanPreambleBytes + kPlanTrailerBytes) return;
  for (std::size_t i = 0; i < 8; ++i) d[i] = kPlanMagic[i];
  put_le32(static_cast<std::uint32_t>(d.size()), d.data() + 12);
  const std::size_t blocks_end = d.size() - kPlanTrailerBytes;
  std::uint32_t plan = crc32_update(crc32_init(), d.data(), kPlanPreambleBytes);
  std::size_t off = kPlanPreambleBytes;
  while (blocks_end - off >= kPlanBlockFrameBytes) {
    std::size_t len = get_le32(d.data() + off + 2);
    const std::size_t room = blocks_end - off - kPlanBlockFrameBytes;
    if (len > room) {
      len = room;
      put_le32(static_cast<std::uint32_t>(len), d.data() + off + 2);
    }
    plan = crc32_update(plan, d.data() + off, 6 + len);
    put_le32(crc32(d.data() + off, 6 + len), d.data() + off + 6 + len);
    off += kPlanBlockFrameBytes + len;
  }
  put_le32(crc32_final(plan), d.data() + blocks_end);
}

// True when the frame of a (valid) plan holds a block of optional type (>= 0x8000).
inline bool has_optional_block(const std::uint8_t* d, std::size_t total) {
  std::size_t off = kPlanPreambleBytes;
  while (off + kPlanBlockFrameBytes <= total - kPlanTrailerBytes) {
    const unsigned type = static_cast<unsigned>(d[off]) | (static_cast<unsigned>(d[off + 1]) << 8);
    if (type >= kPlanBlockOptionalFirst) return true;
    off += kPlanBlockFrameBytes + get_le32(d + off + 2);
  }
  return false;
}

}  // namespace lazo::fuzz
