// CRC-32 (IEEE 802.3): check value, published vectors, incremental use, table against a bitwise
// reference written here.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <random>
#include <vector>

#include "lazo/base/crc32.hpp"

namespace {

using namespace lazo;

std::uint32_t crc_of(const char* s) {
  return crc32(reinterpret_cast<const std::uint8_t*>(s), std::strlen(s));
}

// Bit-at-a-time reference (no table).
std::uint32_t crc_bitwise(const std::uint8_t* p, std::size_t n) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < n; ++i) {
    c ^= p[i];
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
  }
  return ~c;
}

TEST(crc32, CheckValue) {
  EXPECT_EQ(crc_of("123456789"), 0xCBF43926u);
  EXPECT_EQ(crc_of("123456789"), kCrc32Check);
  static_assert(kCrc32Table.v[0] == 0u);
  static_assert(kCrc32Table.v[128] == 0xEDB88320u);
}

TEST(crc32, KnownVectors) {
  EXPECT_EQ(crc32(nullptr, 0), 0u);
  EXPECT_EQ(crc_of("a"), 0xE8B7BE43u);
  EXPECT_EQ(crc_of("abc"), 0x352441C2u);
  EXPECT_EQ(crc_of("message digest"), 0x20159D7Fu);
  EXPECT_EQ(crc_of("The quick brown fox jumps over the lazy dog"), 0x414FA339u);
  const std::uint8_t zeros[32] = {};
  EXPECT_EQ(crc32(zeros, 32), 0x190A55ADu);
  std::uint8_t ones[32];
  std::memset(ones, 0xFF, sizeof ones);
  EXPECT_EQ(crc32(ones, 32), 0xFF6CAB0Bu);
}

TEST(crc32, TableMatchesBitwiseOnRandomData) {
  std::mt19937 rng(7);
  for (std::size_t n : {0u, 1u, 2u, 3u, 7u, 64u, 1000u, 4097u}) {
    std::vector<std::uint8_t> d(n);
    for (auto& b : d) b = static_cast<std::uint8_t>(rng());
    EXPECT_EQ(crc32(d.data(), n), crc_bitwise(d.data(), n)) << n;
    EXPECT_EQ(crc32_bytes(d.data(), n), crc_bitwise(d.data(), n)) << n;
  }
}

TEST(crc32, IncrementalEqualsOneShot) {
  std::mt19937 rng(11);
  std::vector<std::uint8_t> d(3000);
  for (auto& b : d) b = static_cast<std::uint8_t>(rng());
  const std::uint32_t whole = crc32(d.data(), d.size());
  for (std::size_t cut : {0u, 1u, 13u, 1500u, 2999u, 3000u}) {
    std::uint32_t s = crc32_init();
    s = crc32_update(s, d.data(), cut);
    s = crc32_update(s, d.data() + cut, d.size() - cut);
    EXPECT_EQ(crc32_final(s), whole) << cut;
    Crc32 c;
    c.update(d.data(), cut);
    for (std::size_t i = cut; i < d.size(); ++i) c.update_byte(d[i]);
    EXPECT_EQ(c.value(), whole) << cut;
  }
  Crc32 c;
  c.update(d.data(), 10);
  c.reset();
  EXPECT_EQ(c.value(), 0u);
}

TEST(crc32, DetectsEverySingleBitFlip) {
  std::vector<std::uint8_t> d(256);
  for (std::size_t i = 0; i < d.size(); ++i) d[i] = static_cast<std::uint8_t>(i * 37);
  const std::uint32_t ref = crc32(d.data(), d.size());
  for (std::size_t i = 0; i < d.size(); ++i) {
    for (int bit = 0; bit < 8; ++bit) {
      d[i] ^= static_cast<std::uint8_t>(1u << bit);
      EXPECT_NE(crc32(d.data(), d.size()), ref);
      d[i] ^= static_cast<std::uint8_t>(1u << bit);
    }
  }
}

// Why the lazo plan's whole-file CRC skips the block CRC fields (docs/formats.md 2.2): a
// message followed by its own CRC-32 (little-endian) always leaves the same register, so a CRC
// over "block + its CRC" cannot see a block that was changed consistently.
TEST(crc32, MessageFollowedByItsCrcHasAConstantResidue) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<std::uint8_t> d(1 + rng() % 300);
    for (auto& b : d) b = static_cast<std::uint8_t>(rng());
    const std::uint32_t c = crc32(d.data(), d.size());
    for (int i = 0; i < 4; ++i) d.push_back(static_cast<std::uint8_t>(c >> (8 * i)));
    EXPECT_EQ(crc32(d.data(), d.size()), 0x2144DF1Cu);
    // ... whatever precedes it: two different blocks after the same prefix, same register.
    std::vector<std::uint8_t> e(d.size() - 4);
    for (auto& b : e) b = static_cast<std::uint8_t>(rng());
    const std::uint32_t ce = crc32(e.data(), e.size());
    for (int i = 0; i < 4; ++i) e.push_back(static_cast<std::uint8_t>(ce >> (8 * i)));
    const std::uint8_t prefix[5] = {1, 2, 3, 4, 5};
    const std::uint32_t s = crc32_update(crc32_init(), prefix, 5);
    EXPECT_EQ(crc32_update(s, d.data(), d.size()), crc32_update(s, e.data(), e.size()));
  }
}

}  // namespace
