// The host end of the native protocol without a board (core/link/include/lazo/link/link.hpp):
// what LinkClient::send refuses, and that a refused send leaves the client as it was. The
// exchanges with a board are tests/firmware/test_link.cpp.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "lazo/link/link.hpp"

namespace lazo {
namespace {

TEST(LinkClient, SendRefusesALongPayloadAndASecondRequest) {
  LinkClient c;
  const std::vector<std::uint8_t> big(kLinkMaxPayload + 1, 0x55);
  const auto too_long = c.send(LinkType::kPlanData, big.data(), big.size(), 0);
  ASSERT_FALSE(too_long);
  EXPECT_EQ(too_long.error(), LinkSendError::kTooLong);
  EXPECT_FALSE(c.busy());
  EXPECT_EQ(c.tx_size(), 0u);  // nothing to transmit

  const auto full = c.send(LinkType::kPlanData, big.data(), kLinkMaxPayload, 0);
  ASSERT_TRUE(full) << to_string(full.error());
  EXPECT_TRUE(c.busy());
  const std::size_t frame = c.tx_size();
  EXPECT_GT(frame, kLinkMaxPayload);

  const auto busy = c.send(LinkType::kHello, nullptr, 0, 1);
  ASSERT_FALSE(busy);
  EXPECT_EQ(busy.error(), LinkSendError::kBusy);
  EXPECT_EQ(c.tx_size(), frame);  // the first request's frame, untouched
}

}  // namespace
}  // namespace lazo
