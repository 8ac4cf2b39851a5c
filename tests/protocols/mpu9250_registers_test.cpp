#include "protocols/mpu9250_registers.h"

#include <gtest/gtest.h>

#include <cmath>

namespace m = protocols::mpu9250;

namespace {
constexpr double kG = m::kStandardGravity;
constexpr double kDeg = m::kDegToRad;
constexpr m::Ak8963Asa kNeutralAsa{128, 128, 128};
}  // namespace

TEST(Mpu9250Registers, BurstReadIsBigEndianInRegisterOrder) {
  // GIVEN counts with distinct high and low bytes, one negative
  const m::AccelGyroCounts c{{0x0102, -2, 0x7FFF}, 0x1234, {-32768, 0x00FF, 0x5A5A}};
  // WHEN packed
  const m::AccelGyroRegisters r = m::pack(c);
  // THEN ACCEL_XOUT_H comes first, high byte before low byte; TEMP_OUT sits between accel and gyro
  EXPECT_EQ(r[0], 0x01);
  EXPECT_EQ(r[1], 0x02);
  EXPECT_EQ(r[2], 0xFF);  // -2 = 0xFFFE
  EXPECT_EQ(r[3], 0xFE);
  EXPECT_EQ(r[6], 0x12);
  EXPECT_EQ(r[7], 0x34);
  EXPECT_EQ(r[8], 0x80);  // -32768 = 0x8000
  EXPECT_EQ(r[9], 0x00);
  EXPECT_EQ(r[13], 0x5A);
  EXPECT_EQ(m::unpack_accel_gyro(r), c);
}

TEST(Mpu9250Registers, FullScaleSensitivitiesAreTheDatasheetFigures) {
  EXPECT_EQ(m::accel_lsb_per_g(m::AccelFullScale::k2g), 16384.0);
  EXPECT_EQ(m::accel_lsb_per_g(m::AccelFullScale::k16g), 2048.0);
  EXPECT_EQ(m::gyro_lsb_per_dps(m::GyroFullScale::k250dps), 131.0);
  EXPECT_EQ(m::gyro_lsb_per_dps(m::GyroFullScale::k500dps), 65.5);
  EXPECT_EQ(m::gyro_lsb_per_dps(m::GyroFullScale::k1000dps), 32.8);
  EXPECT_EQ(m::gyro_lsb_per_dps(m::GyroFullScale::k2000dps), 16.4);
  EXPECT_EQ(m::accel_full_scale_from_range_g(8.0), m::AccelFullScale::k8g);
  EXPECT_EQ(m::gyro_full_scale_from_range_dps(1000.0), m::GyroFullScale::k1000dps);
  EXPECT_FALSE(m::accel_full_scale_from_range_g(3.0).has_value());
  EXPECT_FALSE(m::gyro_full_scale_from_range_dps(300.0).has_value());
}

TEST(Mpu9250Registers, AReadingRoundTripsToWithinHalfACount) {
  // GIVEN a reading inside every range
  m::AccelGyroReading in;
  in.specific_force_mps2 = {0.123 * kG, -1.0 * kG, 2.5 * kG};
  in.omega_radps = {10.0 * kDeg, -123.4 * kDeg, 0.02 * kDeg};
  in.temperature_C = 36.6;
  for (auto afs : {m::AccelFullScale::k4g, m::AccelFullScale::k8g, m::AccelFullScale::k16g}) {
    for (auto gfs : {m::GyroFullScale::k250dps, m::GyroFullScale::k2000dps}) {
      // WHEN encoded to registers and decoded
      const m::AccelGyroReading out = m::decode(m::encode(in, afs, gfs), afs, gfs);
      // THEN each value is within half an LSB of the input
      const double a_lsb = kG / m::accel_lsb_per_g(afs), g_lsb = kDeg / m::gyro_lsb_per_dps(gfs);
      for (std::size_t i = 0; i < 3; ++i) {
        EXPECT_NEAR(out.specific_force_mps2[i], in.specific_force_mps2[i], 0.5 * a_lsb);
        EXPECT_NEAR(out.omega_radps[i], in.omega_radps[i], 0.5 * g_lsb);
      }
      EXPECT_NEAR(out.temperature_C, in.temperature_C, 0.5 / m::kTempLsbPerC);
    }
  }
}

TEST(Mpu9250Registers, ValuesBeyondFullScaleClipAtTheInt16Limits) {
  // GIVEN +-5 g on a +-4 g range and +-600 deg/s on a +-500 deg/s range
  m::AccelGyroReading in;
  in.specific_force_mps2 = {5.0 * kG, -5.0 * kG, 4.0 * kG};
  in.omega_radps = {600.0 * kDeg, -600.0 * kDeg, 0.0};
  const auto c = m::to_counts(in, m::AccelFullScale::k4g, m::GyroFullScale::k500dps);
  // THEN the counts saturate: +32767 = 3.99988 g, -32768 = -4 g (4 g exactly is one count over)
  EXPECT_EQ(c.accel[0], 32767);
  EXPECT_EQ(c.accel[1], -32768);
  EXPECT_EQ(c.accel[2], 32767);
  EXPECT_EQ(c.gyro[0], 32767);
  EXPECT_EQ(c.gyro[1], -32768);
  const auto out = m::from_counts(c, m::AccelFullScale::k4g, m::GyroFullScale::k500dps);
  EXPECT_NEAR(out.specific_force_mps2[0] / kG, 3.99988, 1e-5);
  EXPECT_DOUBLE_EQ(out.specific_force_mps2[1] / kG, -4.0);
}

TEST(Mpu9250Registers, RoundingIsToTheNearestCount) {
  // 1000.4 and 1000.6 counts of +-2 g; -0.6 counts
  m::AccelGyroReading in;
  in.specific_force_mps2 = {1000.4 * kG / 16384.0, 1000.6 * kG / 16384.0, -0.6 * kG / 16384.0};
  const auto c = m::to_counts(in, m::AccelFullScale::k2g, m::GyroFullScale::k250dps);
  EXPECT_EQ(c.accel[0], 1000);
  EXPECT_EQ(c.accel[1], 1001);
  EXPECT_EQ(c.accel[2], -1);
}

TEST(Mpu9250Registers, TemperatureFollowsTheRegisterMapFormula) {
  // TEMP_degC = TEMP_OUT / 333.87 + 21
  EXPECT_EQ(m::temperature_to_counts(21.0), 0);
  EXPECT_EQ(m::temperature_to_counts(31.0), 3339);  // 3338.7
  EXPECT_EQ(m::temperature_to_counts(11.0), -3339);
  EXPECT_NEAR(m::temperature_from_counts(3339), 31.0009, 1e-4);
}

TEST(Ak8963Registers, ValuesAreLittleEndianFollowedBySt2) {
  const m::Ak8963Counts c{{0x0102, -2, -32760}, m::kSt2Bitm};
  const m::Ak8963Registers r = m::pack(c);
  EXPECT_EQ(r[0], 0x02);  // HXL
  EXPECT_EQ(r[1], 0x01);  // HXH
  EXPECT_EQ(r[2], 0xFE);
  EXPECT_EQ(r[3], 0xFF);
  EXPECT_EQ(r[4], 0x08);  // -32760 = 0x8008
  EXPECT_EQ(r[5], 0x80);
  EXPECT_EQ(r[6], 0x10);  // ST2: BITM set, HOFL clear
  EXPECT_EQ(m::unpack_ak8963(r), c);
}

TEST(Ak8963Registers, AFieldAlongAccelPlusXShowsOnTheMagnetometersYRegister) {
  // GIVEN 45 uT along the accel/gyro +X axis (the package's +X edge pointing North, say)
  const std::array<double, 3> b{45e-6, 0.0, 0.0};
  // WHEN the AK8963 measures it
  const m::Ak8963Counts c = m::to_counts(b, kNeutralAsa);
  // THEN it appears on HY, positive (AK's Y is the accel's X), at 0.15 uT/LSB: 300 counts
  EXPECT_EQ(c.h[0], 0);
  EXPECT_EQ(c.h[1], 300);
  EXPECT_EQ(c.h[2], 0);
  // AND a field along accel +Y appears on HX, one along accel +Z (out of the top) on -HZ
  EXPECT_EQ(m::to_counts({0.0, 45e-6, 0.0}, kNeutralAsa).h[0], 300);
  EXPECT_EQ(m::to_counts({0.0, 0.0, 45e-6}, kNeutralAsa).h[2], -300);
}

TEST(Ak8963Registers, TheAxisMapIsItsOwnInverse) {
  const std::array<double, 3> v{1.0, -2.0, 3.0};
  EXPECT_EQ(m::swap_ak8963_and_accel_axes(m::swap_ak8963_and_accel_axes(v)), v);
}

TEST(Ak8963Registers, SensitivityAdjustmentFollowsTheDatasheetFormula) {
  // H_adj = H ((ASA - 128) 0.5 / 128 + 1)
  EXPECT_DOUBLE_EQ(m::ak8963_sensitivity_adjustment(128), 1.0);
  EXPECT_DOUBLE_EQ(m::ak8963_sensitivity_adjustment(0), 0.5);
  EXPECT_DOUBLE_EQ(m::ak8963_sensitivity_adjustment(176), 1.1875);
  // GIVEN a unit whose X element is 18.75 % less sensitive than nominal (ASAX = 176)
  const m::Ak8963Asa asa{176, 128, 100};
  const std::array<double, 3> b{20e-6, -30e-6, 40e-6};
  // WHEN a field is measured
  const m::Ak8963Counts c = m::to_counts(b, asa);
  // THEN the raw HX (accel Y: -30 uT) is the adjusted count / 1.1875
  EXPECT_EQ(c.h[0], static_cast<std::int16_t>(std::lround(-200.0 / 1.1875)));
  // AND decoding with the same ASA recovers the field within one adjusted LSB
  const m::MagReading out = m::from_counts(c, asa);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_NEAR(out.b_T[i], b[i], 0.5 * 0.15e-6 * 1.1875);
  EXPECT_EQ(out.status, m::MagStatus::kOk);
}

TEST(Ak8963Registers, AFieldOutsideTheMeasurementRangeSetsHofl) {
  // |X| + |Y| + |Z| >= 4912 uT
  const m::Ak8963Counts c = m::to_counts({3000e-6, 2000e-6, 0.0}, kNeutralAsa);
  EXPECT_TRUE(c.st2 & m::kSt2Hofl);
  EXPECT_EQ(c.h[1], 20000);
  EXPECT_EQ(m::from_counts(c, kNeutralAsa).status, m::MagStatus::kOverflow);
  // AND a single axis beyond 32760 counts clips there
  EXPECT_EQ(m::to_counts({6000e-6, 0.0, 0.0}, kNeutralAsa).h[1], 32760);
}

TEST(Ak8963Registers, FourteenBitOutputIsDecodedFromBitm) {
  const m::Ak8963Counts c =
      m::to_counts({0.0, 60e-6, 0.0}, kNeutralAsa, m::Ak8963Resolution::k14Bit);
  EXPECT_EQ(c.st2 & m::kSt2Bitm, 0);
  EXPECT_EQ(c.h[0], 100);  // 0.6 uT/LSB
  EXPECT_NEAR(m::from_counts(c, kNeutralAsa).b_T[1], 60e-6, 1e-12);
}
