/// MPU-9250 / AK8963 streamer.
#include "imu.h"

#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/sleep.h>
#include <string.h>

#include "rig_link.h"
#include "rig_protocol.h"
#include "twi.h"

namespace {

// MPU-9250 registers
constexpr uint8_t kSmplrtDiv = 0x19, kConfig = 0x1A, kGyroConfig = 0x1B, kAccelConfig = 0x1C;
constexpr uint8_t kIntPinCfg = 0x37, kIntEnable = 0x38, kAccelXoutH = 0x3B, kPwrMgmt1 = 0x6B,
                  kWhoAmI = 0x75;
constexpr uint8_t kMpuWhoAmI = 0x71;
// AK8963 registers
constexpr uint8_t kAkWia = 0x00, kAkSt1 = 0x02, kAkHxl = 0x03, kAkCntl1 = 0x0A, kAkAsax = 0x10;
constexpr uint8_t kAkWiaValue = 0x48;

struct Config {
  uint8_t accel_fs = 1, gyro_fs = 1, dlpf_cfg = 3, smplrt_div = 1;
  uint8_t ak_mode = 6, ak_bits = 16;
  uint8_t asa[3] = {0, 0, 0};
  uint8_t who_am_i = 0, ak_wia = 0;
};

Config g_cfg;
bool g_mpu_ok = false;
bool g_ak_ok = false;
bool g_streaming = false;
uint8_t g_alarm = 0;
uint8_t g_alarm_to_report = 0;
uint16_t g_deadman_ms = 1000;
uint16_t g_sample_index = 0;
uint32_t g_samples_sent = 0;
uint32_t g_mag_sent = 0;
uint32_t g_missed = 0;
volatile bool g_status_requested = false;
volatile uint8_t g_ready = 0;      // data-ready interrupts not yet read
volatile uint32_t g_ready_us = 0;  // stamp of the latest one

bool configure_mpu() {
  uint8_t who = 0;
  g_mpu_ok = twi_read_registers(RIG_MPU9250_I2C_ADDRESS, kWhoAmI, &who, 1) && who == kMpuWhoAmI;
  g_cfg.who_am_i = who;
  if (!g_mpu_ok) return false;
  g_mpu_ok = twi_write_register(RIG_MPU9250_I2C_ADDRESS, kPwrMgmt1, 0x01) &&  // PLL clock
             twi_write_register(RIG_MPU9250_I2C_ADDRESS, kSmplrtDiv, g_cfg.smplrt_div) &&
             twi_write_register(RIG_MPU9250_I2C_ADDRESS, kConfig, g_cfg.dlpf_cfg) &&
             twi_write_register(RIG_MPU9250_I2C_ADDRESS, kGyroConfig,
                                static_cast<uint8_t>(g_cfg.gyro_fs << 3)) &&
             twi_write_register(RIG_MPU9250_I2C_ADDRESS, kAccelConfig,
                                static_cast<uint8_t>(g_cfg.accel_fs << 3)) &&
             // INT: 50 us pulse, active high, cleared by any read; I2C bypass to the AK8963
             twi_write_register(RIG_MPU9250_I2C_ADDRESS, kIntPinCfg, 0x12) &&
             twi_write_register(RIG_MPU9250_I2C_ADDRESS, kIntEnable, 0x01);  // RAW_RDY
  return g_mpu_ok;
}

bool configure_ak() {
  uint8_t wia = 0;
  g_ak_ok =
      g_mpu_ok && twi_read_registers(RIG_AK8963_I2C_ADDRESS, kAkWia, &wia, 1) && wia == kAkWiaValue;
  g_cfg.ak_wia = wia;
  if (!g_ak_ok) return false;
  // power down, fuse ROM access for the sensitivity adjustment, power down, then the mode
  g_ak_ok = twi_write_register(RIG_AK8963_I2C_ADDRESS, kAkCntl1, 0x00) &&
            twi_write_register(RIG_AK8963_I2C_ADDRESS, kAkCntl1, 0x0F) &&
            twi_read_registers(RIG_AK8963_I2C_ADDRESS, kAkAsax, g_cfg.asa, 3) &&
            twi_write_register(RIG_AK8963_I2C_ADDRESS, kAkCntl1, 0x00) &&
            twi_write_register(
                RIG_AK8963_I2C_ADDRESS, kAkCntl1,
                static_cast<uint8_t>((g_cfg.ak_bits == 16 ? 0x10 : 0x00) | (g_cfg.ak_mode & 0x0F)));
  return g_ak_ok;
}

void latch_alarm(uint8_t code) {
  if (g_alarm == 0) {
    g_alarm = code;
    g_alarm_to_report = code;
  }
}

void send_imu_config() {
  uint8_t p[11] = {g_cfg.accel_fs, g_cfg.gyro_fs,  g_cfg.dlpf_cfg, g_cfg.smplrt_div,
                   g_cfg.ak_mode,  g_cfg.ak_bits,  g_cfg.asa[0],   g_cfg.asa[1],
                   g_cfg.asa[2],   g_cfg.who_am_i, g_cfg.ak_wia};
  rig_send_frame(RIG_FRAME_IMU_CONFIG, p, sizeof p);
}

uint16_t config_crc() {
  const uint8_t bytes[6] = {g_cfg.accel_fs,   g_cfg.gyro_fs, g_cfg.dlpf_cfg,
                            g_cfg.smplrt_div, g_cfg.ak_mode, g_cfg.ak_bits};
  return rig_crc16(0xFFFF, bytes, sizeof bytes);
}

void send_hello() {
  rig_send_hello(RIG_DEVICE_IMU, RIG_IMU_FW_MAJOR, RIG_IMU_FW_MINOR, RIG_IMU_FW_PATCH, config_crc(),
                 "imu_streamer");
}

/// STATUS in the common layout: the two "axes" carry the stream counters (documented in
/// docs/firmware.md): axis 0 = IMU samples sent / missed data-ready interrupts, axis 1 = mag
/// samples sent / 0.
void send_status() {
  uint8_t p[24];
  rig_put_u32(p, rig_micros());
  p[4] = g_alarm != 0 ? RIG_STATE_ALARM : (g_streaming ? RIG_STATE_STREAMING : RIG_STATE_IDLE);
  p[5] = g_alarm;
  p[6] = 0;
  p[7] = static_cast<uint8_t>((g_mpu_ok ? 1 : 0) | (g_ak_ok ? 2 : 0) | (g_streaming ? 4 : 0));
  rig_put_u32(p + 8, g_samples_sent);
  rig_put_u32(p + 12, g_missed);
  rig_put_u32(p + 16, g_mag_sent);
  rig_put_u32(p + 20, 0);
  rig_send_frame(RIG_FRAME_STATUS, p, sizeof p);
}

void send_alarm_event(uint8_t code) {
  uint8_t p[16] = {};
  rig_put_u32(p, rig_micros());
  p[4] = RIG_EVENT_ALARM;
  p[5] = 0xFF;
  p[7] = code;
  rig_send_frame(RIG_FRAME_EVENT, p, sizeof p);
}

bool verb_is(const RigLine& l, const char* v) { return strcmp(l.verb, v) == 0; }

bool in_range(int32_t v, int32_t lo, int32_t hi) { return v >= lo && v <= hi; }

void execute(const RigLine& l) {
  uint8_t code = RIG_CODE_OK;
  void (*after)() = nullptr;
  if (verb_is(l, RIG_VERB_HELLO)) {
    if (!rig_link_hello(l)) return;
    after = send_hello;
  } else if (verb_is(l, RIG_VERB_CLOCK)) {
    code = l.argc == 0 ? RIG_CODE_OK : RIG_CODE_SYNTAX;
    if (code == RIG_CODE_OK) after = rig_send_clock;
  } else if (verb_is(l, RIG_VERB_STATUS)) {
    code = l.argc == 0 ? RIG_CODE_OK : RIG_CODE_SYNTAX;
    if (code == RIG_CODE_OK) after = send_status;
  } else if (verb_is(l, RIG_VERB_DEADMAN)) {
    if (l.argc != 1)
      code = RIG_CODE_SYNTAX;
    else if (!in_range(l.args[0], 0, 60000))
      code = RIG_CODE_RANGE;
    else if (l.args[0] == 0 && g_streaming)
      code = RIG_CODE_BUSY;
    else
      g_deadman_ms = static_cast<uint16_t>(l.args[0]);
  } else if (verb_is(l, RIG_VERB_IMUCFG)) {
    if (l.argc != 4)
      code = RIG_CODE_SYNTAX;
    else if (!in_range(l.args[0], 0, 3) || !in_range(l.args[1], 0, 3) ||
             !in_range(l.args[2], 0, 7) || !in_range(l.args[3], 0, 255))
      code = RIG_CODE_RANGE;
    else if (g_streaming)
      code = RIG_CODE_BUSY;
    else {
      g_cfg.accel_fs = static_cast<uint8_t>(l.args[0]);
      g_cfg.gyro_fs = static_cast<uint8_t>(l.args[1]);
      g_cfg.dlpf_cfg = static_cast<uint8_t>(l.args[2]);
      g_cfg.smplrt_div = static_cast<uint8_t>(l.args[3]);
      code = configure_mpu() ? RIG_CODE_OK : RIG_CODE_NO_SENSOR;
      after = send_imu_config;
    }
  } else if (verb_is(l, RIG_VERB_MAGCFG)) {
    if (l.argc != 2)
      code = RIG_CODE_SYNTAX;
    else if (!in_range(l.args[0], 0, 15) || (l.args[1] != 14 && l.args[1] != 16))
      code = RIG_CODE_RANGE;
    else if (g_streaming)
      code = RIG_CODE_BUSY;
    else {
      g_cfg.ak_mode = static_cast<uint8_t>(l.args[0]);
      g_cfg.ak_bits = static_cast<uint8_t>(l.args[1]);
      code = configure_ak() ? RIG_CODE_OK : RIG_CODE_NO_SENSOR;
      after = send_imu_config;
    }
  } else if (verb_is(l, RIG_VERB_STREAM)) {
    if (l.argc != 1)
      code = RIG_CODE_SYNTAX;
    else if (!in_range(l.args[0], 0, 1))
      code = RIG_CODE_RANGE;
    else if (l.args[0] == 1 && !g_mpu_ok)
      code = RIG_CODE_NO_SENSOR;
    else if (l.args[0] == 1 && g_alarm != 0)
      code = RIG_CODE_LOCKED;
    else {
      cli();
      g_ready = 0;
      sei();
      g_streaming = l.args[0] == 1;
      g_sample_index = 0;
      uint8_t scratch[14];
      if (g_streaming)
        twi_read_registers(RIG_MPU9250_I2C_ADDRESS, kAccelXoutH, scratch, 14);  // clear INT
    }
  } else if (verb_is(l, RIG_VERB_UNLOCK)) {
    if (l.argc != 0)
      code = RIG_CODE_SYNTAX;
    else
      g_alarm = 0;
  } else {
    code = RIG_CODE_SYNTAX;
  }
  rig_link_ack(l, code, 0);
  if (after != nullptr) after();
}

void stream_sample() {
  cli();
  const uint8_t ready = g_ready;
  const uint32_t t_us = g_ready_us;
  g_ready = 0;
  sei();
  if (ready == 0) return;
  if (ready > 1) g_missed += ready - 1u;
  g_sample_index = static_cast<uint16_t>(g_sample_index + (ready - 1u));
  uint8_t p[20];
  rig_put_u32(p, t_us);
  rig_put_u16(p + 4, g_sample_index);
  g_sample_index = static_cast<uint16_t>(g_sample_index + 1u);
  if (!twi_read_registers(RIG_MPU9250_I2C_ADDRESS, kAccelXoutH, p + 6, 14)) {
    g_streaming = false;
    latch_alarm(RIG_CODE_ALARM_SENSOR_LOST);
    return;
  }
  rig_send_frame(RIG_FRAME_IMU_SAMPLE, p, sizeof p);
  ++g_samples_sent;
  // the AK8963: polled after each IMU sample, read when its DRDY is set (reading ST2 ends it)
  uint8_t st1 = 0;
  if (g_ak_ok && twi_read_registers(RIG_AK8963_I2C_ADDRESS, kAkSt1, &st1, 1) && (st1 & 0x01)) {
    uint8_t m[11];
    rig_put_u32(m, rig_micros());
    if (twi_read_registers(RIG_AK8963_I2C_ADDRESS, kAkHxl, m + 4, 7)) {
      rig_send_frame(RIG_FRAME_MAG_SAMPLE, m, sizeof m);
      ++g_mag_sent;
    }
  }
}

}  // namespace

void rig_realtime_byte(uint8_t byte) {
  if (byte == RIG_RT_STATUS) g_status_requested = true;
  // ESTOP / HOLD / RESUME concern the tables; HEARTBEAT already reset the dead-man timer
}

/// MPU-9250 data ready (INT0 on D2, rising edge): stamp it.
ISR(INT0_vect) {
  g_ready_us = rig_micros();
  if (g_ready < 255) g_ready = static_cast<uint8_t>(g_ready + 1u);
}

void imu_setup() {
  rig_link_begin();
  twi_begin();
  static_assert(RIG_PIN_IMU_INT == 2, "the data-ready line is INT0, D2 (protocols/rig_protocol.h)");
  DDRD &= static_cast<uint8_t>(~_BV(RIG_UNO_BIT(RIG_PIN_IMU_INT)));
  EICRA = _BV(ISC01) | _BV(ISC00);  // INT0 on the rising edge
  EIFR = _BV(INTF0);
  EIMSK = _BV(INT0);
  set_sleep_mode(SLEEP_MODE_IDLE);
  sei();
  if (configure_mpu()) configure_ak();
}

void imu_loop() {
  RigLine line;
  if (rig_link_poll(line) && rig_link_accept(line)) execute(line);
  if (g_streaming) {
    stream_sample();
    if (g_deadman_ms != 0 && rig_link_silent_us() > static_cast<uint32_t>(g_deadman_ms) * 1000u) {
      g_streaming = false;
      latch_alarm(RIG_CODE_ALARM_DEADMAN);
    }
  }
  if (g_alarm_to_report != 0) {
    send_alarm_event(g_alarm_to_report);
    g_alarm_to_report = 0;
  }
  if (g_status_requested) {
    g_status_requested = false;
    send_status();
  }
  cli();
  if (!rig_link_rx_pending() && !g_status_requested && (g_ready == 0 || !g_streaming)) {
    sleep_enable();
    sei();
    sleep_cpu();
    sleep_disable();
  }
  sei();
}
