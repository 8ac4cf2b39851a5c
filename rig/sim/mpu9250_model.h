#pragma once
// A register-level model of the MPU-9250 and its AK8963: ideal body-frame readings in, the bytes
// the real chip would give out. Errors (rig/sim/imu_error_model.h) act on the sensing axes,
// then the digital low-pass filter (DLPF) at the internal rate, the sample-rate divider, and the
// full-scale quantisation and clipping of the output registers; the magnetometer adds hard/soft
// iron, noise, the unit's factory sensitivity (ASA) and its 16-bit output. The decoder
// (rig/devices/mpu9250_decoder.h) turns the bytes back into SI, as for a real chip.
//
// Sources: InvenSense PS-MPU-9250A-01 rev. 1.1 ("PS"), RM-MPU-9250A-00 ("RM"), AKM AK8963
// datasheet ("AK").
#include <complex>
#include <cstddef>
#include <random>
#include <vector>

#include "hikz/iir_filter.h"
#include "hikz/types.h"
#include "protocols/mpu9250_registers.h"
#include "rig/devices/mpu9250_decoder.h"
#include "rig/scenario/scenario.h"
#include "rig/sim/imu_error_model.h"

namespace rig::sim {

/// One row of the register map's DLPF tables: the 3 dB bandwidth, the delay and the rate of
/// the filter's internal sampling.
struct DlpfTiming {
  double bandwidth_hz = 0.0;
  double delay_s = 0.0;
  double internal_rate_hz = 1000.0;
};

/// Gyroscope (and temperature) DLPF, CONFIG register 26 with FCHOICE_B = 00 (RM table for
/// DLPF_CFG 0..7). Throws std::invalid_argument outside 0..7.
DlpfTiming gyro_dlpf_timing(int dlpf_cfg);
/// Accelerometer DLPF, ACCEL_CONFIG 2 register 29 with ACCEL_FCHOICE_B = 0 (RM table for
/// A_DLPFCFG 0..7). The scenario's one dlpf_config sets both, as most drivers do.
DlpfTiming accel_dlpf_timing(int a_dlpf_cfg);

/// The DLPF as modelled: a first-order low-pass with the tabulated 3 dB bandwidth (bilinear
/// transform, pre-warped so the 3 dB point is exact at the internal rate) followed by a whole
/// number of internal samples of pipeline delay. Why first order: a first-order section delays
/// a slow signal by 1 / (2 pi f_3dB), and the tabulated delays are that plus a constant, about
/// 2 ms for the gyro and 1 ms for the accelerometer, at every bandwidth from 5 to 184 Hz (e.g.
/// gyro 5 Hz: 31.8 + 2 = 33.8 vs 33.48 ms; 184 Hz: 0.86 + 2 = 2.86 vs 2.9 ms). The datasheet
/// gives no roll-off beyond the 3 dB point; -20 dB/decade is this model's assumption.
class DlpfModel {
 public:
  explicit DlpfModel(const DlpfTiming& timing);
  Vec3 step(const Vec3& x);
  /// Steady state for a constant input (a chip that has been on for a while).
  void reset_to(const Vec3& x);
  /// Modelled delay of a slow signal: the filter's group delay at DC plus the pipeline, s.
  double delay_s() const;
  std::size_t pipeline_samples() const { return pipeline_.size(); }
  /// Complex response at f_hz (filter and pipeline), at the internal rate.
  std::complex<double> response(double f_hz) const;
  const DlpfTiming& timing() const { return timing_; }

 private:
  DlpfTiming timing_;
  hikz::IirDesign design_;
  hikz::IirFilter3 filter_;
  std::vector<Vec3> pipeline_;  ///< ring buffer of the last outputs
  std::size_t head_ = 0;
};

/// Bias temperature and the chip's mount are per unit; everything else comes from the scenario.
class Mpu9250Model {
 public:
  /// Throws std::invalid_argument for a range that is not one of the chip's, a dlpf_config
  /// outside 0..7, or an output rate the sample-rate divider cannot make from the internal rate
  /// (1 kHz / (1 + SMPLRT_DIV), RM register 25; with DLPF_CFG 0 or 7 the gyro runs at 8 kHz and
  /// the host's rate must divide that), or a magnetometer rate other than 8 or 100 Hz.
  explicit Mpu9250Model(
      const scenario::ImuSettings& settings,
      const devices::ChipMount& mount = devices::ChipMount::flat_x_forward_z_up());

  /// What a host programs into the chip and reads back at start-up (full scales, the unit's ASA
  /// bytes, the mount): the decoder's configuration.
  const devices::Mpu9250Config& config() const { return config_; }

  /// The rate feed() must be called at: the gyroscope's internal rate (8 or 1 kHz).
  double internal_rate_hz() const { return gyro_timing_.internal_rate_hz; }
  /// Internal ticks between two host reads at settings.rate_hz.
  std::size_t ticks_per_output() const { return ticks_per_output_; }

  /// Advances one internal tick with the ideal body-frame readings at ideal_b.t_s (the n-th
  /// call is tick n, at n / internal_rate_hz()). The registers then hold what a read would get.
  void feed(const hikz::ImuSample& ideal_b);
  /// The 14 bytes of a burst read from ACCEL_XOUT_H now.
  const protocols::mpu9250::AccelGyroRegisters& accel_gyro_registers() const { return registers_; }

  /// One AK8963 measurement (continuous mode 2, 100 Hz) of the ideal body-frame field.
  protocols::mpu9250::Ak8963Registers measure_mag(const hikz::MagSample& ideal_b);

  /// The die temperature at t_s: settings.temperature_C + drift * t.
  double temperature_C(double t_s) const;
  const ImuErrorModel& errors() const { return errors_; }
  const DlpfModel& gyro_dlpf() const { return gyro_dlpf_; }
  const DlpfModel& accel_dlpf() const { return accel_dlpf_; }

 private:
  scenario::ImuSettings settings_;
  devices::Mpu9250Config config_;
  DlpfTiming gyro_timing_, accel_timing_;
  DlpfModel gyro_dlpf_, accel_dlpf_;
  ImuErrorModel errors_;
  std::size_t ticks_per_output_ = 1, ticks_per_accel_ = 1, tick_ = 0;
  Vec3 accel_out_ = Vec3::Zero(), gyro_out_ = Vec3::Zero();  ///< DLPF outputs, chip axes
  protocols::mpu9250::AccelGyroRegisters registers_{};
};

}  // namespace rig::sim
