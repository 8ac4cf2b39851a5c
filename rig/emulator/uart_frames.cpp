#include "rig/emulator/uart_frames.h"

#include <span>

namespace rig::emulator {

UartFrameTap::UartFrameTap(AvrDevice& device) : device_(device) {
  device_.on_uart_byte([this](std::uint64_t cycle, std::uint8_t byte) {
    for (protocols::Frame& f : decoder_.push(std::span(&byte, 1))) {
      UartFrame stamped;
      static_cast<protocols::Frame&>(stamped) = std::move(f);
      stamped.cycle = cycle;  // the byte that completed it is its last
      frames_.push_back(std::move(stamped));
    }
  });
}

UartFrameTap::~UartFrameTap() { device_.on_uart_byte({}); }

bool UartFrameTap::clean() const {
  const protocols::FrameStats& s = decoder_.stats();
  return s.skipped_bytes == 0 && s.crc_errors == 0 && s.bad_length == 0;
}

}  // namespace rig::emulator
