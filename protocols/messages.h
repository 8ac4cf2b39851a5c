#pragma once
// Typed payloads of every device-to-host frame (protocols/README.md section 4), with their
// encoders (devices, fakes, tests) and decoders (the host). Little-endian fields; the MPU-9250
// accel/gyro registers stay in the chip's big-endian order.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "protocols/frame.h"
#include "protocols/rig_protocol.h"

namespace protocols {

struct HelloPayload {
  std::uint16_t protocol_version = RIG_PROTOCOL_VERSION;
  std::uint8_t device_kind = RIG_DEVICE_TABLE;
  std::uint8_t fw_major = 0, fw_minor = 0, fw_patch = 0;
  std::uint16_t config_crc = 0;
  std::uint32_t clock_hz = RIG_DEVICE_CLOCK_HZ;
  std::uint8_t rx_buffer_bytes = 0;
  std::string name;  ///< at most 16 characters
  friend bool operator==(const HelloPayload&, const HelloPayload&) = default;
};

struct AckPayload {
  std::uint8_t seq = 0;
  std::uint8_t code = RIG_CODE_OK;
  std::uint8_t next_expected_seq = 0;
  std::uint8_t reserved = 0;
  std::uint16_t info = 0;
  friend bool operator==(const AckPayload&, const AckPayload&) = default;
};

struct AxisStatus {
  std::int32_t position_steps = 0;
  std::int32_t rate_sps = 0;
  friend bool operator==(const AxisStatus&, const AxisStatus&) = default;
};

struct StatusPayload {
  std::uint32_t t_us = 0;
  std::uint8_t state = RIG_STATE_IDLE;
  std::uint8_t alarm_code = RIG_CODE_OK;
  std::uint8_t switches = 0;
  std::uint8_t flags = 0;
  std::array<AxisStatus, 2> axes{};
  friend bool operator==(const StatusPayload&, const StatusPayload&) = default;
};

struct EventPayload {
  std::uint32_t t_us = 0;
  std::uint8_t event = 0;
  std::uint8_t axis = 0;
  std::uint8_t cmd_seq = 0;
  std::uint8_t code = RIG_CODE_OK;
  std::int32_t position_steps = 0;
  std::uint32_t step_count = 0;
  friend bool operator==(const EventPayload&, const EventPayload&) = default;
};

struct ClockPayload {
  std::uint32_t t_us = 0;
  friend bool operator==(const ClockPayload&, const ClockPayload&) = default;
};

struct ImuSamplePayload {
  std::uint32_t t_us = 0;
  std::uint16_t sample_index = 0;
  std::array<std::uint8_t, 14> regs{};
  friend bool operator==(const ImuSamplePayload&, const ImuSamplePayload&) = default;
};

struct MagSamplePayload {
  std::uint32_t t_us = 0;
  std::array<std::uint8_t, 7> regs{};
  friend bool operator==(const MagSamplePayload&, const MagSamplePayload&) = default;
};

struct ImuConfigPayload {
  std::uint8_t accel_fs = 0, gyro_fs = 0, dlpf_cfg = 0, smplrt_div = 0;
  std::uint8_t ak_mode = 0, ak_bits = 16;
  std::array<std::uint8_t, 3> asa{128, 128, 128};
  std::uint8_t who_am_i = 0x71, ak_wia = 0x48;
  friend bool operator==(const ImuConfigPayload&, const ImuConfigPayload&) = default;
};

std::vector<std::uint8_t> encode_payload(const HelloPayload& p);
std::vector<std::uint8_t> encode_payload(const AckPayload& p);
std::vector<std::uint8_t> encode_payload(const StatusPayload& p);
std::vector<std::uint8_t> encode_payload(const EventPayload& p);
std::vector<std::uint8_t> encode_payload(const ClockPayload& p);
std::vector<std::uint8_t> encode_payload(const ImuSamplePayload& p);
std::vector<std::uint8_t> encode_payload(const MagSamplePayload& p);
std::vector<std::uint8_t> encode_payload(const ImuConfigPayload& p);

/// The frame type each payload travels in.
constexpr std::uint8_t frame_type_of(const HelloPayload&) { return RIG_FRAME_HELLO; }
constexpr std::uint8_t frame_type_of(const AckPayload&) { return RIG_FRAME_ACK; }
constexpr std::uint8_t frame_type_of(const StatusPayload&) { return RIG_FRAME_STATUS; }
constexpr std::uint8_t frame_type_of(const EventPayload&) { return RIG_FRAME_EVENT; }
constexpr std::uint8_t frame_type_of(const ClockPayload&) { return RIG_FRAME_CLOCK; }
constexpr std::uint8_t frame_type_of(const ImuSamplePayload&) { return RIG_FRAME_IMU_SAMPLE; }
constexpr std::uint8_t frame_type_of(const MagSamplePayload&) { return RIG_FRAME_MAG_SAMPLE; }
constexpr std::uint8_t frame_type_of(const ImuConfigPayload&) { return RIG_FRAME_IMU_CONFIG; }

/// Decoders: nullopt when the frame has another type or the wrong payload length (HELLO: at
/// least its fixed 13 bytes, a name of up to 16 after them).
std::optional<HelloPayload> decode_hello(const Frame& f);
std::optional<AckPayload> decode_ack(const Frame& f);
std::optional<StatusPayload> decode_status(const Frame& f);
std::optional<EventPayload> decode_event(const Frame& f);
std::optional<ClockPayload> decode_clock(const Frame& f);
std::optional<ImuSamplePayload> decode_imu_sample(const Frame& f);
std::optional<MagSamplePayload> decode_mag_sample(const Frame& f);
std::optional<ImuConfigPayload> decode_imu_config(const Frame& f);

/// A frame carrying a payload, with the device's SEQ.
template <typename P>
Frame make_frame(const P& payload, std::uint16_t seq) {
  return Frame{frame_type_of(payload), seq, encode_payload(payload)};
}

/// "1.0" from a protocol version (major << 8 | minor).
std::string protocol_version_string(std::uint16_t version);

}  // namespace protocols
