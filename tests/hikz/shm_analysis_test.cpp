#include "hikz/shm_analysis.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "support/shaking_table.h"

using namespace hikz;
using test_support::make_shaking_table_record;
using test_support::ShakingTableOptions;

namespace {
constexpr double kFs = 500.0;

// Table 4.3 frequencies with the Table 4.4 structure strokes (4.87 Hz has no stroke in the
// table; 12 mm continues its trend of larger strokes at lower frequency).
struct ThesisRun {
  double frequency_hz;
  double stroke_m;
};
constexpr ThesisRun kThesisRuns[] = {
    {4.87, 0.0120}, {6.25, 0.0116}, {6.94, 0.0113}, {7.81, 0.0109}, {8.92, 0.0104}};

ShakingTableOptions thesis_options(const ThesisRun& run, std::uint64_t seed) {
  ShakingTableOptions o;
  o.frequency_hz = run.frequency_hz;
  o.stroke_m = run.stroke_m;
  o.seed = seed;
  return o;
}
}  // namespace

TEST(ShmAnalysis, RecoversFrequencyAndStrokeOfEveryThesisRunWithMpu9250NoiseAndBias) {
  // GIVEN 5 s of whole cycles then 5 s at rest, 500 Hz, 300 ug/sqrt(Hz) noise and a 20 mg bias
  for (const ThesisRun& run : kThesisRuns)
    for (std::uint64_t seed : {1u, 2u, 3u}) {
      const auto rec = make_shaking_table_record(thesis_options(run, seed));
      // WHEN analysed with the default settings
      const ShmResult r = analyze_shm(rec.acceleration_mps2, kFs);
      // THEN the frequency is within 0.05 % and the stroke within 1 %
      ASSERT_EQ(r.status, ShmStatus::kOk);
      EXPECT_LT(std::abs(r.dominant_frequency_hz - run.frequency_hz) / run.frequency_hz, 5e-4)
          << run.frequency_hz;
      EXPECT_LT(std::abs(r.peak_to_peak_m - run.stroke_m) / run.stroke_m, 0.01) << run.frequency_hz;
      EXPECT_DOUBLE_EQ(r.dominant_frequency_hz, r.measured_frequency_hz);  // identity calibration
      // AND the oscillating part covers the motion (the causal chain may extend it by a period)
      const double t_stop = static_cast<double>(rec.cycles) / run.frequency_hz;
      EXPECT_LT(static_cast<double>(r.active_begin) / kFs, 0.5 / run.frequency_hz);
      EXPECT_NEAR(static_cast<double>(r.active_end) / kFs, t_stop, 1.0 / run.frequency_hz);
      // AND nearly every cycle is reported, each one period long
      EXPECT_GE(r.cycles.size() + 1, rec.cycles);
      EXPECT_LE(r.cycles.size(), rec.cycles + 1);
      for (const ShmCycle& c : r.cycles) {
        EXPECT_NEAR(c.t_end_s - c.t_begin_s, 1.0 / run.frequency_hz, 1.0 / kFs);
        EXPECT_GT(c.peak_to_peak_m, 0.0);
      }
      // AND the RMS of p over the oscillation is that of a sine of the stroke, S / (2 sqrt 2)
      EXPECT_NEAR(r.displacement_rms_m, run.stroke_m / (2.0 * std::numbers::sqrt2),
                  0.03 * run.stroke_m);
      EXPECT_EQ(r.displacement_m.size(), rec.acceleration_mps2.size());
      EXPECT_EQ(r.velocity_mps.size(), rec.acceleration_mps2.size());
    }
}

TEST(ShmAnalysis, GravityAlongTheAxisIsRemovedByTheGravityFilter) {
  // GIVEN the shaking axis vertical (specific force includes +g) WHEN analysed THEN same bounds
  for (const ThesisRun& run : kThesisRuns) {
    ShakingTableOptions o = thesis_options(run, 7);
    o.static_mps2 = 9.80665;
    const ShmResult r = analyze_shm(make_shaking_table_record(o).acceleration_mps2, kFs);
    EXPECT_LT(std::abs(r.dominant_frequency_hz - run.frequency_hz) / run.frequency_hz, 5e-4);
    EXPECT_LT(std::abs(r.peak_to_peak_m - run.stroke_m) / run.stroke_m, 0.01);
  }
}

TEST(ShmAnalysis, GainCorrectionUndoesTheKnownAttenuationOfTheChain) {
  // GIVEN a clean run WHEN analysed without correction THEN the stroke is short by the chain
  // gain, which is < 1 (high-passes) and tends to 1 well above the cutoffs
  const ThesisRun run = kThesisRuns[0];
  ShakingTableOptions o = thesis_options(run, 1);
  o.noise_density_g_per_rthz = 0.0;
  const auto rec = make_shaking_table_record(o);
  ShmSettings s;
  const ShmResult corrected = analyze_shm(rec.acceleration_mps2, kFs, s);
  s.gain_correction = FilterGainCorrection::kNone;
  const ShmResult raw = analyze_shm(rec.acceleration_mps2, kFs, s);
  EXPECT_DOUBLE_EQ(raw.chain_gain, 1.0);
  EXPECT_LT(corrected.chain_gain, 1.0);
  EXPECT_NEAR(raw.peak_to_peak_m / corrected.peak_to_peak_m, corrected.chain_gain, 1e-12);
  EXPECT_GT(corrected.chain_gain, 0.98);  // 4.87 Hz is in every passband: a small correction
}

TEST(ShmAnalysis, ChainGainMatchesTheSteadyStateAmplitudeOfALongSine) {
  // Independent check of shm_chain_gain: run 40 s of a sine through the chain (no correction)
  // and compare the steady peak-to-peak of the last cycles with the ideal double integral.
  const double f = 5.3, a_amp = 2.0;
  std::vector<double> a(static_cast<std::size_t>(40.0 * kFs));
  for (std::size_t i = 0; i < a.size(); ++i)
    a[i] = a_amp * std::sin(2.0 * std::numbers::pi * f * static_cast<double>(i) / kFs);
  for (DriftRemoval drift : {DriftRemoval::kNone, DriftRemoval::kFirstOrderHighPass}) {
    ShmSettings s;
    s.drift_removal = drift;
    s.gain_correction = FilterGainCorrection::kNone;
    const ShmResult r = analyze_shm(a, kFs, s);
    const double ideal_pp = 2.0 * a_amp / std::pow(2.0 * std::numbers::pi * f, 2);
    const ShmCycle& last = r.cycles.at(r.cycles.size() - 2);
    // The per-cycle max-min samples the peak at 500 Hz: within 1 - cos(pi f / fs) ~ 5e-4.
    EXPECT_NEAR(last.peak_to_peak_m / ideal_pp, shm_chain_gain(s, kFs, f), 1e-3);
  }
}

TEST(ShmAnalysis, CubicCalibrationOfEq3p7IsAppliedToTheMeasuredFrequency) {
  ShmSettings s;
  EXPECT_DOUBLE_EQ(calibrate_frequency(s, 6.25), 6.25);  // identity default: c3 = 1
  s.c1 = 0.001;
  s.c2 = -0.02;
  s.c3 = 1.1;
  s.c4 = -0.05;
  EXPECT_NEAR(calibrate_frequency(s, 2.0), 0.008 - 0.08 + 2.2 - 0.05, 1e-15);
  const auto rec = make_shaking_table_record(thesis_options(kThesisRuns[1], 1));
  const ShmResult r = analyze_shm(rec.acceleration_mps2, kFs, s);
  EXPECT_NEAR(r.dominant_frequency_hz, calibrate_frequency(s, r.measured_frequency_hz), 1e-12);
  EXPECT_NEAR(r.measured_frequency_hz, 6.25, 6.25 * 5e-4);
}

TEST(ShmAnalysis, DisplacementSpectrumGivesTheSameFrequency) {
  ShmSettings s;
  s.spectrum_source = SpectrumSource::kDisplacement;
  for (const ThesisRun& run : kThesisRuns) {
    const ShmResult r =
        analyze_shm(make_shaking_table_record(thesis_options(run, 4)).acceleration_mps2, kFs, s);
    EXPECT_LT(std::abs(r.dominant_frequency_hz - run.frequency_hz) / run.frequency_hz, 5e-4);
    EXPECT_LT(std::abs(r.peak_to_peak_m - run.stroke_m) / run.stroke_m, 0.01);
  }
}

TEST(ShmAnalysis, ABiasStepAtRestLeavesTheDisplacementBounded) {
  // GIVEN a bias that jumps by 0.5 m/s^2 (50 mg) during the rest (a sensor offset shift) WHEN
  // integrated twice THEN p stays bounded: the high-passes put more zeros at DC than the
  // integrators have poles. Bound: the step's low-frequency content scaled by 1/(2 pi fc)^2,
  // 0.5 / (2 pi 2 Hz)^2 = 3.2 mm, is the size of the transient; it must decay, not ramp.
  for (DriftRemoval drift : {DriftRemoval::kNone, DriftRemoval::kFirstOrderHighPass}) {
    ShakingTableOptions o = thesis_options(kThesisRuns[2], 5);
    o.rest_s = 15.0;
    auto rec = make_shaking_table_record(o);
    for (std::size_t i = static_cast<std::size_t>(7.0 * kFs); i < rec.acceleration_mps2.size(); ++i)
      rec.acceleration_mps2[i] += 0.5;
    ShmSettings s;
    s.drift_removal = drift;
    const ShmResult r = analyze_shm(rec.acceleration_mps2, kFs, s);
    double worst_late = 0.0;
    for (std::size_t i = static_cast<std::size_t>(15.0 * kFs); i < r.displacement_m.size(); ++i)
      worst_late = std::max(worst_late, std::abs(r.displacement_m[i]));
    EXPECT_LT(worst_late, 0.5e-3) << static_cast<int>(drift);
    EXPECT_LT(std::abs(r.peak_to_peak_m - o.stroke_m) / o.stroke_m, 0.01);
  }
}

TEST(ShmAnalysis, RejectsUnusableInputAndReportsAFlatRecord) {
  const std::vector<double> short_record(kShmMinimumSamples - 1, 0.0);
  EXPECT_THROW((void)analyze_shm(short_record, kFs), ShmError);
  std::vector<double> with_nan(100, 0.0);
  with_nan[50] = std::nan("");
  EXPECT_THROW((void)analyze_shm(with_nan, kFs), ShmError);
  const std::vector<double> flat(1000, 9.81);
  EXPECT_THROW((void)analyze_shm(flat, 0.0), ShmError);
  ShmSettings bad;
  bad.highpass_cutoff_hz = 300.0;
  EXPECT_THROW((void)analyze_shm(flat, kFs, bad), ShmError);
  // A record that is exactly zero: nothing to find, flagged rather than thrown. (A constant
  // non-zero record leaves rounding noise after the gravity filter, whose peak is "found";
  // callers judge it by acceleration_rms_mps2.)
  const std::vector<double> zeros(1000, 0.0);
  EXPECT_EQ(analyze_shm(zeros, kFs).status, ShmStatus::kNoDominantFrequency);
}
