#pragma once
// The device-to-host frames an emulated device transmits, decoded as its bytes leave UART0 by
// the host's codec (protocols/frame.h), each stamped with the cycle its last byte was written
// to UDR0. A tap on the line, not a host: every frame is kept as sent, a repeated SEQ too (the
// device's counter restarts at HELLO), and the SEQ accounting is left to its reader.
#include <cstdint>
#include <vector>

#include "protocols/frame.h"
#include "rig/emulator/avr_device.h"

namespace rig::emulator {

/// A frame as it left the device, with the cycle of its last byte.
struct UartFrame : protocols::Frame {
  std::uint64_t cycle = 0;
};

class UartFrameTap {
 public:
  /// Takes the device's on_uart_byte for itself (until destroyed).
  explicit UartFrameTap(AvrDevice& device);
  ~UartFrameTap();
  UartFrameTap(const UartFrameTap&) = delete;
  UartFrameTap& operator=(const UartFrameTap&) = delete;

  /// Every frame so far, in the order sent.
  const std::vector<UartFrame>& frames() const { return frames_; }
  /// What the decoder saw: bytes outside frames (skipped_bytes), CRC and length failures.
  const protocols::FrameStats& stats() const { return decoder_.stats(); }
  /// True while every byte sent so far belonged to a well-formed frame (or to the one under way).
  bool clean() const;

 private:
  AvrDevice& device_;
  protocols::FrameDecoder decoder_{protocols::RepeatedSeq::kDeliver};
  std::vector<UartFrame> frames_;
};

}  // namespace rig::emulator
