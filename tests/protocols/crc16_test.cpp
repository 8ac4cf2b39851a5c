#include "protocols/crc16.h"

#include <gtest/gtest.h>

#include <string_view>

TEST(Crc16, MatchesTheCcittFalseCheckValue) {
  constexpr std::string_view kCheck = "123456789";
  const auto* p = reinterpret_cast<const std::uint8_t*>(kCheck.data());
  EXPECT_EQ(protocols::crc16_ccitt({p, kCheck.size()}), 0x29B1);
}

TEST(Crc16, DetectsEverySingleBitErrorInAFrame) {
  std::uint8_t frame[24];
  for (int i = 0; i < 24; ++i) frame[i] = static_cast<std::uint8_t>(i * 37 + 11);
  const auto good = protocols::crc16_ccitt(frame);
  for (int bit = 0; bit < 24 * 8; ++bit) {
    frame[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
    EXPECT_NE(protocols::crc16_ccitt(frame), good) << "bit " << bit;
    frame[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
  }
}
