// CRC-32 (IEEE 802.3). See crc32.hpp.
#include "lazo/base/crc32.hpp"

namespace lazo {

namespace {
constexpr std::uint8_t kCheckInput[9] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
static_assert(crc32(kCheckInput, 9) == kCrc32Check, "CRC-32 check value");
static_assert(kCrc32Table.v[1] == 0x77073096u && kCrc32Table.v[255] == 0x2D02EF8Du, "CRC-32 table");
}  // namespace

std::uint32_t crc32_bytes(const std::uint8_t* data, std::size_t n) { return crc32(data, n); }

}  // namespace lazo
