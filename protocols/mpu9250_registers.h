#pragma once
// The MPU-9250's register image as a host reads it, and its conversion to physical units and
// back. A pure codec: no I/O, no Eigen; plain arrays in the chip's own axes, SI units.
//
// Sources: InvenSense PS-MPU-9250A-01 rev. 1.1 (product specification, "PS"), RM-MPU-9250A-00
// (register map, "RM"), AKM AK8963 datasheet ("AK"); cited by register name and address.
//
// Accel/gyro/temperature: a burst read of 14 bytes from ACCEL_XOUT_H (0x3B) to GYRO_ZOUT_L
// (0x48), each value a big-endian two's-complement int16 (RM registers 59-72).
// Magnetometer: the AK8963 gives HXL..HZH (0x03-0x08), each value little-endian int16, and
// ST2 (0x09), which must be read to end a read and release the data protection (AK, "Normal
// read sequence"), and carries the overflow flag HOFL (bit 3) and the output width BITM (bit 4).
#include <array>
#include <cstdint>
#include <optional>

namespace protocols::mpu9250 {

/// Register addresses the codec's byte images start at.
inline constexpr std::uint8_t kRegAccelXoutH = 0x3B;  ///< RM register 59, first of 14 bytes
inline constexpr std::uint8_t kAk8963I2cAddress = 0x0C;
inline constexpr std::uint8_t kAk8963RegHxl = 0x03;   ///< AK HXL, first of 7 bytes (to ST2)
inline constexpr std::uint8_t kAk8963RegAsax = 0x10;  ///< AK ASAX, fuse ROM, 3 bytes

inline constexpr double kStandardGravity = 9.80665;  ///< the "g" of the LSB/g sensitivities
inline constexpr double kDegToRad = 0.017453292519943295;

// ---------------------------------------------------------------- full scales

/// ACCEL_FS_SEL (ACCEL_CONFIG, register 28, bits 4:3); the enumerator value is the field value.
enum class AccelFullScale : std::uint8_t { k2g = 0, k4g = 1, k8g = 2, k16g = 3 };
/// GYRO_FS_SEL (GYRO_CONFIG, register 27, bits 4:3).
enum class GyroFullScale : std::uint8_t { k250dps = 0, k500dps = 1, k1000dps = 2, k2000dps = 3 };

/// Sensitivity scale factor, PS table 2: 16384 / 8192 / 4096 / 2048 LSB/g.
double accel_lsb_per_g(AccelFullScale fs);
/// Sensitivity scale factor, PS table 1: 131 / 65.5 / 32.8 / 16.4 LSB/(deg/s). The last two are
/// the datasheet's rounded figures, not 32768/1000 and 32768/2000; drivers use them as printed.
double gyro_lsb_per_dps(GyroFullScale fs);
/// The range a full scale is named after: 2, 4, 8, 16 g; 250, 500, 1000, 2000 deg/s.
double accel_range_g(AccelFullScale fs);
double gyro_range_dps(GyroFullScale fs);
/// The full scale named by a range (exactly one of the datasheet's values), else nullopt.
std::optional<AccelFullScale> accel_full_scale_from_range_g(double range_g);
std::optional<GyroFullScale> gyro_full_scale_from_range_dps(double range_dps);

// ---------------------------------------------------------------- accel, temperature, gyro

using AccelGyroRegisters = std::array<std::uint8_t, 14>;  ///< 0x3B..0x48 as read

/// The seven int16 values of the burst read, in register order.
struct AccelGyroCounts {
  std::array<std::int16_t, 3> accel{};
  std::int16_t temperature = 0;
  std::array<std::int16_t, 3> gyro{};
  friend bool operator==(const AccelGyroCounts&, const AccelGyroCounts&) = default;
};

/// Physical values in the accel/gyro axes of the chip (PS figure "orientation of axes").
struct AccelGyroReading {
  std::array<double, 3> specific_force_mps2{};  ///< +1 g on an axis pointing up, at rest
  double temperature_C = 21.0;
  std::array<double, 3> omega_radps{};
};

AccelGyroRegisters pack(const AccelGyroCounts& counts);
AccelGyroCounts unpack_accel_gyro(const AccelGyroRegisters& registers);

/// Rounds to the nearest count and saturates at the int16 limits, as the chip's output does
/// at full scale (+-4 g: +32767 counts = 3.99988 g, -32768 = -4 g).
AccelGyroCounts to_counts(const AccelGyroReading& reading, AccelFullScale accel_fs,
                          GyroFullScale gyro_fs);
AccelGyroReading from_counts(const AccelGyroCounts& counts, AccelFullScale accel_fs,
                             GyroFullScale gyro_fs);

/// Temperature: TEMP_degC = (TEMP_OUT - RoomTemp_Offset) / 333.87 + 21 (RM registers 65-66),
/// with the PS temperature-sensor figures: sensitivity 333.87 LSB/degC, 0 LSB at 21 degC.
inline constexpr double kTempLsbPerC = 333.87;
inline constexpr double kTempOffsetC = 21.0;
std::int16_t temperature_to_counts(double temperature_C);
double temperature_from_counts(std::int16_t counts);

inline AccelGyroRegisters encode(const AccelGyroReading& reading, AccelFullScale accel_fs,
                                 GyroFullScale gyro_fs) {
  return pack(to_counts(reading, accel_fs, gyro_fs));
}
inline AccelGyroReading decode(const AccelGyroRegisters& registers, AccelFullScale accel_fs,
                               GyroFullScale gyro_fs) {
  return from_counts(unpack_accel_gyro(registers), accel_fs, gyro_fs);
}

// ---------------------------------------------------------------- AK8963 magnetometer

using Ak8963Registers = std::array<std::uint8_t, 7>;  ///< HXL, HXH, HYL, HYH, HZL, HZH, ST2
/// Sensitivity adjustment values ASAX, ASAY, ASAZ from the fuse ROM (AK registers 10H-12H).
using Ak8963Asa = std::array<std::uint8_t, 3>;

inline constexpr std::uint8_t kSt2Hofl = 1u << 3;  ///< magnetic sensor overflow (AK ST2)
inline constexpr std::uint8_t kSt2Bitm = 1u << 4;  ///< 1: 16-bit output, 0: 14-bit

/// Output width, CNTL1 (0AH) bit 4; echoed in ST2's BITM.
enum class Ak8963Resolution : std::uint8_t { k14Bit = 0, k16Bit = 1 };

/// 0.6 uT/LSB at 14 bits, 0.15 uT/LSB at 16 bits (AK, "Magnetic sensor specifications"), in T.
double ak8963_tesla_per_lsb(Ak8963Resolution resolution);
/// Largest output magnitude: 8190 (14-bit) or 32760 (16-bit) counts (AK, HXL to HZH: measurement
/// data range).
std::int16_t ak8963_max_count(Ak8963Resolution resolution);
/// The measurement range: |X| + |Y| + |Z| >= 4912 uT sets HOFL (AK, "Magnetic sensor overflow").
inline constexpr double kAk8963OverflowSumT = 4912e-6;

/// H_adj = H * ((ASA - 128) * 0.5 / 128 + 1) (AK, "Sensitivity adjustment data"): 0.5 .. 1.496.
double ak8963_sensitivity_adjustment(std::uint8_t asa);

/// The AK8963's axes against the accel/gyro axes (PS, "Orientation of Axes"; docs/conventions.md):
/// its X is the accel's Y, its Y is the accel's X, its Z is the accel's -Z. The map is its own
/// inverse, so this one function converts in both directions: every encoder and decoder must call
/// it rather than swap axes by hand.
std::array<double, 3> swap_ak8963_and_accel_axes(const std::array<double, 3>& v);

struct Ak8963Counts {
  std::array<std::int16_t, 3> h{};  ///< HX, HY, HZ as read, before sensitivity adjustment
  std::uint8_t st2 = kSt2Bitm;
  friend bool operator==(const Ak8963Counts&, const Ak8963Counts&) = default;
};

enum class MagStatus : std::uint8_t { kOk, kOverflow };

/// A field in the accel/gyro axes of the chip.
struct MagReading {
  std::array<double, 3> b_T{};
  MagStatus status = MagStatus::kOk;
};

Ak8963Registers pack(const Ak8963Counts& counts);
Ak8963Counts unpack_ak8963(const Ak8963Registers& registers);

/// What the AK8963 reports for a true field b_T (accel/gyro axes): mapped to its own axes, the
/// raw count is the adjusted value divided by the unit's adjustment (the ASA corrects exactly
/// the raw sensitivity spread it was trimmed for), rounded, and clipped at the output range;
/// HOFL is set when the field is outside the measurement range.
Ak8963Counts to_counts(const std::array<double, 3>& b_T, const Ak8963Asa& asa,
                       Ak8963Resolution resolution = Ak8963Resolution::k16Bit);
/// Counts -> adjusted field in the accel/gyro axes. The output width comes from ST2's BITM.
MagReading from_counts(const Ak8963Counts& counts, const Ak8963Asa& asa);

inline Ak8963Registers encode(const std::array<double, 3>& b_T, const Ak8963Asa& asa,
                              Ak8963Resolution resolution = Ak8963Resolution::k16Bit) {
  return pack(to_counts(b_T, asa, resolution));
}
inline MagReading decode(const Ak8963Registers& registers, const Ak8963Asa& asa) {
  return from_counts(unpack_ak8963(registers), asa);
}

}  // namespace protocols::mpu9250
