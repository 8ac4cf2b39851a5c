#pragma once
// CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF, no reflection, no xorout): the check value of
// "123456789" is 0x29B1. Used by every frame of both wire protocols.
#include <cstddef>
#include <cstdint>
#include <span>

namespace protocols {

std::uint16_t crc16_ccitt(std::span<const std::uint8_t> data, std::uint16_t crc = 0xFFFF);

}  // namespace protocols
