#pragma once
// Structural monitoring of a shaken structure (thesis 3.4, fig. 3.7): from the acceleration along
// the shaking axis to the dominant frequency (Table 4.3) and the peak-to-peak stroke of a full
// cycle (Table 4.4). A pure function of one record: samples in, estimates out.
//
// Chain, every stage linear and time invariant:
//   a -> gravity filter removes the static part (eq. 2.72: a_I = a - g_f)
//     -> Chebyshev high-pass removes low-frequency drift (eq. 2.76-2.82)
//     -> dominant frequency from the power spectrum, calibrated by eq. 3.7
//     -> trapezoidal integration to v, RC high-pass; integration to p, RC high-pass
//     -> peak-to-peak of each full cycle in the oscillating part, median over cycles.
//
// Deviations from fig. 3.7, on purpose: ZVOB and the Kalman filter are not used. Their job here
// is to stop the integrators drifting; the high-pass after each integration does that with a
// known transfer function, so the stroke can be corrected by the chain's exact gain at the
// dominant frequency (FilterGainCorrection), which a threshold detector and a KF cannot offer.
// The thesis applies the "inertial acceleration" of eq. 2.64 on three axes with the gyroscope;
// on a translating table (no rotation) it reduces to a - g_f along the shaking axis.
#include <cstddef>
#include <span>
#include <stdexcept>
#include <vector>

#include "hikz/chebyshev.h"
#include "hikz/spectrum.h"

namespace hikz {

enum class ChebyshevType { kTypeI, kTypeII };

/// What removes the drift of the two integrators.
enum class DriftRemoval {
  kNone,  ///< rely on the acceleration high-pass alone (order >= 3 keeps p bounded)
  /// First-order RC high-pass (eq. 2.92-2.93 form) after each integration: a single real pole
  /// does not ring, and it keeps v and p bounded whatever the Chebyshev order.
  kFirstOrderHighPass,
};

/// Whether the stroke is divided by the gain of the filter chain at the dominant frequency.
enum class FilterGainCorrection { kNone, kAtDominantFrequency };

/// Which signal's spectrum gives the dominant frequency.
enum class SpectrumSource {
  kAcceleration,  ///< the high-passed acceleration, as in fig. 3.7
  kDisplacement,  ///< the displacement: harmonics of the drive are suppressed by 1/(k f)^2
};

struct ShmSettings {
  /// Gravity filter (eq. 2.72) as a time constant, so it does not change with the sample rate:
  /// L = tau / (tau + dt), the same form as eq. 2.91. 2 s is the project's gravity filter
  /// (L = 0.999 at 500 Hz, docs/deviations.md); its corner, 0.08 Hz, is far below the slowest
  /// thesis frequency (4.87 Hz), where it passes 99.99 %.
  double gravity_time_constant_s = 2.0;

  /// Drift high-pass (eq. 2.76-2.82). Type I with 0.1 dB ripple: a low ripple gives low-Q poles,
  /// hence little ringing after the oscillation starts and stops. Order 4: the chain then has
  /// more zeros at DC (4) than the integrators have poles (2), so a constant bias cannot leave a
  /// ramp in p even without DriftRemoval. 2 Hz: attenuation of 23 dB one octave below, and the
  /// slowest thesis frequency (4.87 Hz) is well in the passband.
  ChebyshevType highpass_type = ChebyshevType::kTypeI;
  int highpass_order = 4;
  double highpass_ripple_db = 0.1;  ///< type I: passband ripple; type II: stopband attenuation
  double highpass_cutoff_hz = 2.0;  ///< type I: passband edge; type II: stopband edge

  DriftRemoval drift_removal = DriftRemoval::kFirstOrderHighPass;
  /// RC of the post-integration high-pass: 1 s puts its corner (0.16 Hz) a decade below the
  /// Chebyshev cutoff, so it only removes integration constants and what leaks below 2 Hz.
  double integration_time_constant_s = 1.0;
  FilterGainCorrection gain_correction = FilterGainCorrection::kAtDominantFrequency;

  /// Dominant-frequency search: Hann, DTFT refinement; 1-50 Hz spans the table (<= ~10 Hz) and
  /// the first modes of small test structures while excluding what the high-pass removed.
  DominantFrequencySettings spectrum = [] {
    DominantFrequencySettings s;
    s.min_hz = 1.0;
    s.max_hz = 50.0;
    return s;
  }();
  SpectrumSource spectrum_source = SpectrumSource::kAcceleration;

  /// The oscillating part is where the one-period moving RMS of the filtered acceleration is
  /// above this fraction of its maximum: half the steady level (the usual half-maximum width)
  /// is far above the rest noise and excludes the start/stop ramps from the cycle statistics.
  double active_threshold = 0.5;

  /// Eq. 3.7, Df(f_m) = c1 f^3 + c2 f^2 + c3 f + c4 on the measured frequency; identity default.
  double c1 = 0.0, c2 = 0.0, c3 = 1.0, c4 = 0.0;
};

/// One full cycle of the oscillating part.
struct ShmCycle {
  std::size_t begin = 0, end = 0;  ///< sample indices [begin, end)
  double t_begin_s = 0.0, t_end_s = 0.0;
  double peak_to_peak_m = 0.0;  ///< max - min of the displacement, gain corrected
};

enum class ShmStatus {
  kOk,
  kNoDominantFrequency,  ///< no spectral peak in the search range (flat or zero record)
  kNoFullCycle,          ///< a frequency, but the oscillating part is shorter than one period
};

struct ShmResult {
  ShmStatus status = ShmStatus::kOk;
  double measured_frequency_hz = 0.0;  ///< f_m, from the spectrum
  double dominant_frequency_hz = 0.0;  ///< Df(f_m), eq. 3.7
  double peak_to_peak_m = 0.0;         ///< median over full cycles, gain corrected
  double displacement_rms_m =
      0.0;  ///< RMS of p about its mean over the oscillating part, corrected
  double acceleration_rms_mps2 =
      0.0;                  ///< RMS of the filtered acceleration over the oscillating part
  double chain_gain = 1.0;  ///< |H(f_m)| omega^2: chain gain relative to ideal double integration
  std::size_t active_begin = 0, active_end = 0;  ///< oscillating part, sample indices [begin, end)
  std::vector<ShmCycle> cycles;
  double sample_rate_hz = 0.0;
  /// Time series, one value per input sample (t = i / fs). Not gain corrected: these are the
  /// filter outputs, delayed by the causal chain's phase.
  std::vector<double> acceleration_filtered_mps2;
  std::vector<double> velocity_mps;
  std::vector<double> displacement_m;
  PowerSpectrum spectrum;  ///< of the oscillating part of the spectrum source
};

/// A caller's mistake that makes the analysis impossible (too few samples, bad settings).
class ShmError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// Minimum record length accepted by analyze_shm.
inline constexpr std::size_t kShmMinimumSamples = 16;

/// Runs the chain on acceleration along the shaking axis (m/s^2, with or without gravity)
/// sampled uniformly at sample_rate_hz. Throws ShmError for a record shorter than
/// kShmMinimumSamples, non-finite samples or invalid settings.
ShmResult analyze_shm(std::span<const double> acceleration_mps2, double sample_rate_hz,
                      const ShmSettings& settings = {});

/// Eq. 3.7.
double calibrate_frequency(const ShmSettings& s, double f_measured_hz);

/// The drift high-pass that analyze_shm uses, for the given sample rate.
IirDesign shm_highpass_design(const ShmSettings& s, double sample_rate_hz);

/// |H(f)| omega^2 of the whole chain from acceleration to displacement: 1 for an ideal double
/// integrator. analyze_shm divides strokes by this at f_m.
double shm_chain_gain(const ShmSettings& s, double sample_rate_hz, double f_hz);

}  // namespace hikz
