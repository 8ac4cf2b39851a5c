// The IMU streamer firmware in simavr with a virtual MPU-9250 on its TWI and INT0 driven at
// 500 Hz: configuration, fuse ROM, frames at the data-ready rate with correct CRCs and stamps.
#include <gtest/gtest.h>

#include "firmware/table_device.h"
#include "support/virtual_mpu9250.h"

namespace rig_test {
namespace {

struct ImuDevice {
  ImuDevice() : sim(std::string(RIG_FIRMWARE_DIR) + "/imu_streamer.elf"), mpu(sim.avr()) {}
  /// Boots with the sensor answering `who_am_i`.
  void boot() { sim.run_for_us(20000); }
  Ack command(const std::string& body) {
    const std::size_t from = sim.frames().size();
    sim.send(command_line(seq, body));
    const auto i = sim.wait_frame(RIG_FRAME_ACK, from, 50000);
    EXPECT_TRUE(i.has_value()) << body;
    seq = (seq + 1) & 0xFF;
    return i ? parse_ack(sim.frames()[*i], *i) : Ack{};
  }
  std::vector<Frame> frames_of(std::uint8_t type, std::size_t from = 0) {
    std::vector<Frame> out;
    for (std::size_t i = from; i < sim.frames().size(); ++i)
      if (sim.frames()[i].type == type) out.push_back(sim.frames()[i]);
    return out;
  }
  AvrHarness sim;
  VirtualMpu9250 mpu;
  unsigned seq = 0;
};

std::array<std::uint8_t, 14> pattern(unsigned n) {
  std::array<std::uint8_t, 14> r{};
  for (unsigned i = 0; i < 14; ++i) r[i] = static_cast<std::uint8_t>(n * 7 + i * 13);
  return r;
}

TEST(FirmwareImuStreamer, ConfiguresTheSensorAndReadsTheFuseRom) {
  ImuDevice dev;
  dev.boot();
  ASSERT_EQ(dev.command("HELLO 256").code, RIG_CODE_OK);
  std::size_t from = dev.sim.frames().size();
  ASSERT_EQ(dev.command("IMUCFG 2 3 3 1").code, RIG_CODE_OK);
  EXPECT_EQ(dev.mpu.mpu[0x19], 1);         // SMPLRT_DIV: 1 kHz / 2 = 500 Hz
  EXPECT_EQ(dev.mpu.mpu[0x1A], 3);         // CONFIG: DLPF
  EXPECT_EQ(dev.mpu.mpu[0x1B], 3 << 3);    // GYRO_CONFIG: 2000 dps
  EXPECT_EQ(dev.mpu.mpu[0x1C], 2 << 3);    // ACCEL_CONFIG: 8 g
  EXPECT_EQ(dev.mpu.mpu[0x38], 1);         // data-ready interrupt on
  EXPECT_TRUE(dev.mpu.mpu[0x37] & 0x02);   // bypass to the AK8963
  ASSERT_EQ(dev.command("MAGCFG 6 16").code, RIG_CODE_OK);
  EXPECT_EQ(dev.mpu.ak[0x0A], 0x16);  // CNTL1: 16 bit, 100 Hz continuous
  dev.sim.run_for_us(2000);           // the IMU_CONFIG frame follows the ACK
  const auto configs = dev.frames_of(RIG_FRAME_IMU_CONFIG, from);
  ASSERT_EQ(configs.size(), 2u);
  const auto& c = configs.back().payload;
  ASSERT_EQ(c.size(), 11u);
  EXPECT_EQ(c[0], 2);
  EXPECT_EQ(c[1], 3);
  EXPECT_EQ(c[4], 6);
  EXPECT_EQ(c[5], 16);
  EXPECT_EQ(c[6], 0xB0);  // ASA read in fuse ROM mode
  EXPECT_EQ(c[7], 0xB1);
  EXPECT_EQ(c[8], 0xB2);
  EXPECT_EQ(c[9], 0x71);
  EXPECT_EQ(c[10], 0x48);
}

TEST(FirmwareImuStreamer, StreamsEveryDataReadyAt500HzWithMagAt100Hz) {
  ImuDevice dev;
  dev.boot();
  ASSERT_EQ(dev.command("HELLO 256").code, RIG_CODE_OK);
  ASSERT_EQ(dev.command("IMUCFG 1 1 3 1").code, RIG_CODE_OK);
  ASSERT_EQ(dev.command("MAGCFG 6 16").code, RIG_CODE_OK);
  ASSERT_EQ(dev.command("STREAM 1").code, RIG_CODE_OK);
  const std::size_t from = dev.sim.frames().size();
  constexpr unsigned kSamples = 100;
  std::vector<double> int_us;
  for (unsigned n = 0; n < kSamples; ++n) {
    dev.mpu.set_sample(pattern(n));
    if (n % 5 == 0) dev.mpu.set_mag({static_cast<std::uint8_t>(n), 1, 2, 3, 4, 5});
    int_us.push_back(dev.sim.now_us());
    dev.sim.set_pin('D', 2, true);  // INT: 50 us pulse
    dev.sim.run_for_us(50);
    dev.sim.set_pin('D', 2, false);
    if (n % 50 == 0) dev.sim.send_byte(RIG_RT_HEARTBEAT);
    dev.sim.run_for_us(1950);
  }
  dev.sim.run_for_us(3000);
  const auto imu = dev.frames_of(RIG_FRAME_IMU_SAMPLE, from);
  ASSERT_EQ(imu.size(), kSamples);
  for (unsigned n = 0; n < kSamples; ++n) {
    const auto& p = imu[n].payload;
    ASSERT_EQ(p.size(), 20u);
    EXPECT_EQ(le16(p, 4), n) << "sample index";
    const auto want = pattern(n);
    EXPECT_TRUE(std::equal(want.begin(), want.end(), p.begin() + 6)) << "registers of sample " << n;
    if (n > 0) {
      // stamps at the data-ready interrupt: 2000 us apart like the INT edges
      const double dt = static_cast<double>(le32(p, 0) - le32(imu[n - 1].payload, 0));
      EXPECT_NEAR(dt, int_us[n] - int_us[n - 1], 8.0);
    }
  }
  const double rate = (kSamples - 1) / ((le32(imu.back().payload, 0) - le32(imu.front().payload, 0)) * 1e-6);
  EXPECT_NEAR(rate, 500.0, 1.0);
  const auto mag = dev.frames_of(RIG_FRAME_MAG_SAMPLE, from);
  ASSERT_EQ(mag.size(), kSamples / 5);
  for (std::size_t k = 0; k < mag.size(); ++k) {
    ASSERT_EQ(mag[k].payload.size(), 11u);
    EXPECT_EQ(mag[k].payload[4], k * 5) << "HXL of measurement " << k;
    EXPECT_EQ(mag[k].payload[10], 0x10) << "ST2";
  }
  // frame counter without gaps (every frame's CRC was checked by the reader)
  const auto& all = dev.sim.frames();
  for (std::size_t i = 1; i < all.size(); ++i) EXPECT_EQ(all[i].seq, static_cast<std::uint16_t>(all[i - 1].seq + 1));
  EXPECT_EQ(dev.sim.stray_bytes(), 0u);
}

TEST(FirmwareImuStreamer, WrongWhoAmIIsNoSensor) {
  ImuDevice dev;
  dev.mpu.mpu[0x75] = 0x70;  // an MPU-6500, not a 9250
  dev.boot();
  ASSERT_EQ(dev.command("HELLO 256").code, RIG_CODE_OK);
  EXPECT_EQ(dev.command("IMUCFG 1 1 3 1").code, RIG_CODE_NO_SENSOR);
  EXPECT_EQ(dev.command("STREAM 1").code, RIG_CODE_NO_SENSOR);
  dev.mpu.mpu[0x75] = 0x71;
  dev.mpu.ak[0x00] = 0x00;  // AK8963 not answering its WIA
  EXPECT_EQ(dev.command("IMUCFG 1 1 3 1").code, RIG_CODE_OK);
  EXPECT_EQ(dev.command("MAGCFG 6 16").code, RIG_CODE_NO_SENSOR);
}

}  // namespace
}  // namespace rig_test
