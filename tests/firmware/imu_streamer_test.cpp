// The IMU streamer firmware on the emulated Uno with the product's virtual MPU-9250 on its TWI,
// the test loading exact register contents into it (the chip's data-ready event) at 500 Hz:
// configuration, fuse ROM, frames at the data-ready rate with correct CRCs and stamps.
#include <gtest/gtest.h>

#include "firmware/table_device.h"
#include "rig/emulator/virtual_mpu9250.h"

namespace rig_test {
namespace {

using rig::emulator::ChipEvent;
using rig::emulator::VirtualMpu9250;
using rig::emulator::ak_reg::kCntl1;
namespace mpu_reg = rig::emulator::mpu_reg;

struct ImuDevice {
  ImuDevice()
      : sim(std::string(RIG_FIRMWARE_DIR) + "/imu_streamer.elf"),
        mpu(rig::scenario::ImuSettings{}, rig::env::make_environment(rig::env::Site{}),
            [this] { return static_cast<double>(sim.cycle()) / rig::emulator::kUnoClockHz; }) {
    sim.device().attach_i2c(&mpu);
    mpu.on_int([this](bool level) { sim.set_pin(uno_pin(RIG_PIN_IMU_INT), level); });
  }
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
  /// The chip latches an accel/temp/gyro sample (0x3B..0x48) and raises its data-ready INT.
  void data_ready(const protocols::mpu9250::AccelGyroRegisters& regs) {
    ChipEvent e;
    e.kind = ChipEvent::Kind::kDataReady;
    e.t_s = static_cast<double>(sim.cycle()) / rig::emulator::kUnoClockHz;
    e.accel_gyro = regs;
    mpu.deliver(e);
  }
  /// The AK8963 completes a measurement (HXL..HZH, ST2) and sets DRDY.
  void mag_ready(const protocols::mpu9250::Ak8963Registers& regs) {
    ChipEvent e;
    e.kind = ChipEvent::Kind::kMagReady;
    e.t_s = static_cast<double>(sim.cycle()) / rig::emulator::kUnoClockHz;
    e.mag = regs;
    mpu.deliver(e);
  }
  EmulatedUno sim;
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
  EXPECT_EQ(dev.mpu.mpu_register(mpu_reg::kSmplrtDiv), 1);         // 1 kHz / 2 = 500 Hz
  EXPECT_EQ(dev.mpu.mpu_register(mpu_reg::kConfig), 3);            // DLPF
  EXPECT_EQ(dev.mpu.mpu_register(mpu_reg::kGyroConfig), 3 << 3);   // 2000 dps
  EXPECT_EQ(dev.mpu.mpu_register(mpu_reg::kAccelConfig), 2 << 3);  // 8 g
  EXPECT_EQ(dev.mpu.mpu_register(mpu_reg::kIntEnable), 1);         // data-ready interrupt on
  EXPECT_TRUE(dev.mpu.mpu_register(mpu_reg::kIntPinCfg) &
              mpu_reg::kBypassEn);  // bypass to the AK8963
  ASSERT_EQ(dev.command("MAGCFG 6 16").code, RIG_CODE_OK);
  EXPECT_EQ(dev.mpu.ak_register(kCntl1), 0x16);  // CNTL1: 16 bit, 100 Hz continuous
  dev.sim.run_for_us(2000);                      // the IMU_CONFIG frame follows the ACK
  const auto configs = dev.frames_of(RIG_FRAME_IMU_CONFIG, from);
  ASSERT_EQ(configs.size(), 2u);
  const auto& c = configs.back().payload;
  ASSERT_EQ(c.size(), 11u);
  EXPECT_EQ(c[0], 2);
  EXPECT_EQ(c[1], 3);
  EXPECT_EQ(c[4], 6);
  EXPECT_EQ(c[5], 16);
  // ASA read in fuse ROM mode (the chip's fuse ROM reads 0 in any other)
  const auto& asa = dev.mpu.model().config().asa;
  ASSERT_NE(asa, (protocols::mpu9250::Ak8963Asa{0, 0, 0}));
  EXPECT_EQ(c[6], asa[0]);
  EXPECT_EQ(c[7], asa[1]);
  EXPECT_EQ(c[8], asa[2]);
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
    if (n % 5 == 0)
      dev.mag_ready({static_cast<std::uint8_t>(n), 1, 2, 3, 4, 5, 0x10});  // ST2: BITM, 16 bit
    int_us.push_back(dev.sim.now_us());
    dev.data_ready(pattern(n));  // INT: a 50 us pulse
    dev.sim.run_for_us(VirtualMpu9250::kIntPulseS * 1e6);
    dev.mpu.end_int_pulse();
    if (n % 50 == 0) dev.sim.send_byte(RIG_RT_HEARTBEAT);
    dev.sim.run_for_us(1950);
  }
  dev.sim.run_for_us(3000);
  const auto imu = dev.frames_of(RIG_FRAME_IMU_SAMPLE, from);
  ASSERT_EQ(imu.size(), kSamples);
  for (unsigned n = 0; n < kSamples; ++n) {
    const auto p = protocols::decode_imu_sample(imu[n]);  // 20 bytes
    ASSERT_TRUE(p.has_value()) << imu[n].payload.size() << " bytes";
    EXPECT_EQ(p->sample_index, n) << "sample index";
    EXPECT_EQ(p->regs, pattern(n)) << "registers of sample " << n;
    if (n > 0) {
      // stamps at the data-ready interrupt: 2000 us apart like the INT edges
      const double dt =
          static_cast<double>(p->t_us - protocols::decode_imu_sample(imu[n - 1])->t_us);
      EXPECT_NEAR(dt, int_us[n] - int_us[n - 1], 8.0);
    }
  }
  const double rate = (kSamples - 1) / ((protocols::decode_imu_sample(imu.back())->t_us -
                                         protocols::decode_imu_sample(imu.front())->t_us) *
                                        1e-6);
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
  for (std::size_t i = 1; i < all.size(); ++i)
    EXPECT_EQ(all[i].seq, static_cast<std::uint16_t>(all[i - 1].seq + 1));
  EXPECT_EQ(dev.sim.stray_bytes(), 0u);
}

TEST(FirmwareImuStreamer, WrongWhoAmIIsNoSensor) {
  ImuDevice dev;
  dev.mpu.set_identity(0x70, rig::emulator::ak_reg::kWiaValue);  // an MPU-6500, not a 9250
  dev.boot();
  ASSERT_EQ(dev.command("HELLO 256").code, RIG_CODE_OK);
  EXPECT_EQ(dev.command("IMUCFG 1 1 3 1").code, RIG_CODE_NO_SENSOR);
  EXPECT_EQ(dev.command("STREAM 1").code, RIG_CODE_NO_SENSOR);
  dev.mpu.set_identity(mpu_reg::kWhoAmIValue, 0x00);  // AK8963 not answering its WIA
  EXPECT_EQ(dev.command("IMUCFG 1 1 3 1").code, RIG_CODE_OK);
  EXPECT_EQ(dev.command("MAGCFG 6 16").code, RIG_CODE_NO_SENSOR);
}

}  // namespace
}  // namespace rig_test
