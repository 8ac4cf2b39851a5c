#include "hikz/shm_analysis.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <string>
#include <tuple>

#include "hikz/first_order_filter.h"
#include "hikz/iir_filter.h"

namespace hikz {
namespace {

using cplx = std::complex<double>;
constexpr double kTwoPi = 2.0 * std::numbers::pi;

void check(const ShmSettings& s, std::span<const double> a, double fs_hz) {
  if (!(fs_hz > 0.0) || !std::isfinite(fs_hz))
    throw ShmError("shm analysis: sample rate must be positive");
  if (a.size() < kShmMinimumSamples)
    throw ShmError("shm analysis: need at least " + std::to_string(kShmMinimumSamples) +
                   " samples, got " + std::to_string(a.size()));
  for (std::size_t i = 0; i < a.size(); ++i)
    if (!std::isfinite(a[i]))
      throw ShmError("shm analysis: sample " + std::to_string(i) + " is not finite");
  if (!(s.gravity_time_constant_s > 0.0))
    throw ShmError("shm analysis: gravity time constant must be > 0");
  if (!(s.integration_time_constant_s > 0.0))
    throw ShmError("shm analysis: integration time constant must be > 0");
  if (s.highpass_order < 1) throw ShmError("shm analysis: high-pass order must be >= 1");
  if (!(s.highpass_cutoff_hz > 0.0) || s.highpass_cutoff_hz >= 0.5 * fs_hz)
    throw ShmError("shm analysis: high-pass cutoff must be inside (0, fs/2)");
  if (!(s.highpass_ripple_db > 0.0)) throw ShmError("shm analysis: ripple must be > 0 dB");
  if (!(s.active_threshold > 0.0 && s.active_threshold < 1.0))
    throw ShmError("shm analysis: active threshold must be inside (0, 1)");
}

// gamma = RC / (RC + dt), eq. 2.93.
double rc_gamma(double rc_s, double fs_hz) { return rc_s / (rc_s + 1.0 / fs_hz); }

double gravity_lambda(const ShmSettings& s, double fs_hz) {
  const double dt = 1.0 / fs_hz;
  return s.gravity_time_constant_s / (s.gravity_time_constant_s + dt);  // same form as eq. 2.91
}

// Every signal the high-pass sees (a_I, v, p) is zero at rest by construction, so the filter
// starts from the rest state: a record that begins mid-motion then shows the true onset, not a
// fictitious constant history at the first value.
std::vector<double> run(const IirDesign& design, std::vector<double> x) {
  IirFilter f(design);
  for (double& v : x) v = f.step(v);
  return x;
}

// y[n] = gamma (y[n-1] + x[n] - x[n-1]) (eq. 2.92-2.93) from a zero history, like run().
std::vector<double> rc_highpass(const std::vector<double>& x, double gamma) {
  std::vector<double> y(x.size());
  double y_prev = 0.0, x_prev = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    y_prev = gamma * (y_prev + x[i] - x_prev);
    x_prev = x[i];
    y[i] = y_prev;
  }
  return y;
}

// For a record that starts and ends at rest the velocity change is zero, so the mean specific
// force is exactly the static component: the best initial state of the gravity filter (priming
// on the first sample would start it off by the first sample's dynamic acceleration).
double mean(std::span<const double> x) {
  double sum = 0.0;
  for (double v : x) sum += v;
  return sum / static_cast<double>(x.size());
}

// Trapezoidal rule: the thesis's rectangle rule (2.66-2.70) has a half-sample delay and a gain
// error of (wT/2)/sin(wT/2); the trapezoid is exact in phase and its gain is known
// ((wT/2)/tan(wT/2), in shm_chain_gain), so the correction stays exact. The first step
// integrates from the zero history that the filters assume (x[-1] = 0): starting at y[0] = 0
// instead would add dt x[0] / 2 for ever, a constant velocity that ramps the displacement.
std::vector<double> integrate(const std::vector<double>& x, double dt) {
  std::vector<double> y(x.size(), 0.0);
  if (x.empty()) return y;
  y[0] = 0.5 * dt * x[0];
  for (std::size_t i = 1; i < x.size(); ++i) y[i] = y[i - 1] + 0.5 * dt * (x[i] + x[i - 1]);
  return y;
}

// Longest run where the centred one-period moving RMS is above threshold * max.
std::pair<std::size_t, std::size_t> oscillating_part(const std::vector<double>& a,
                                                     std::size_t period, double threshold) {
  const std::size_t n = a.size();
  std::vector<double> prefix(n + 1, 0.0);
  for (std::size_t i = 0; i < n; ++i) prefix[i + 1] = prefix[i] + a[i] * a[i];
  const std::size_t half = period / 2;
  std::vector<double> rms(n);
  double peak = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t lo = i >= half ? i - half : 0;
    const std::size_t hi = std::min(n, lo + std::max<std::size_t>(period, 1));
    rms[i] = std::sqrt((prefix[hi] - prefix[lo]) / static_cast<double>(hi - lo));
    peak = std::max(peak, rms[i]);
  }
  std::size_t best_begin = 0, best_end = 0;
  for (std::size_t i = 0; i < n;) {
    if (rms[i] <= threshold * peak) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < n && rms[j] > threshold * peak) ++j;
    if (j - i > best_end - best_begin) {
      best_begin = i;
      best_end = j;
    }
    i = j;
  }
  return {best_begin, best_end};
}

double median(std::vector<double> v) {
  const std::size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
  if (v.size() % 2 == 1) return v[mid];
  const double upper = v[mid];
  return 0.5 * (upper + *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid)));
}

double rms_about_mean(std::span<const double> x) {
  const double m = mean(x);
  double ss = 0.0;
  for (double v : x) ss += (v - m) * (v - m);
  return std::sqrt(ss / static_cast<double>(x.size()));
}

}  // namespace

double calibrate_frequency(const ShmSettings& s, double f) {
  return ((s.c1 * f + s.c2) * f + s.c3) * f + s.c4;  // eq. 3.7 in Horner form
}

IirDesign shm_highpass_design(const ShmSettings& s, double fs_hz) {
  ChebyshevSettings c;
  c.order = s.highpass_order;
  c.ripple_db = s.highpass_ripple_db;
  c.cutoff_hz = s.highpass_cutoff_hz;
  c.sample_rate_hz = fs_hz;
  c.band = FilterBand::kHighPass;
  return s.highpass_type == ChebyshevType::kTypeI ? design_chebyshev1(c) : design_chebyshev2(c);
}

double shm_chain_gain(const ShmSettings& s, double fs_hz, double f_hz) {
  const double dt = 1.0 / fs_hz;
  const double w = kTwoPi * f_hz;
  const cplx z_inv = std::polar(1.0, -w * dt);
  // a - g_f with g_f from eq. 2.72: H = L (1 - z^-1) / (1 - L z^-1).
  const double lambda = gravity_lambda(s, fs_hz);
  const cplx gravity = lambda * (1.0 - z_inv) / (1.0 - lambda * z_inv);
  const cplx highpass = shm_highpass_design(s, fs_hz).response(f_hz, fs_hz);
  const cplx trapezoid = 0.5 * dt * (1.0 + z_inv) / (1.0 - z_inv);
  cplx h = gravity * highpass * trapezoid * trapezoid;
  if (s.drift_removal == DriftRemoval::kFirstOrderHighPass) {
    const double gamma = rc_gamma(s.integration_time_constant_s, fs_hz);
    const cplx rc = gamma * (1.0 - z_inv) / (1.0 - gamma * z_inv);
    h *= rc * rc;
  }
  return std::abs(h) * w * w;
}

ShmResult analyze_shm(std::span<const double> a_in, double fs_hz, const ShmSettings& s) {
  check(s, a_in, fs_hz);
  const double dt = 1.0 / fs_hz;
  ShmResult r;
  r.sample_rate_hz = fs_hz;

  // Static component (gravity, bias, tilt) out: a_I = a - g_f, eq. 2.72 on the shaking axis.
  GravityFilter gravity(gravity_lambda(s, fs_hz));
  gravity.reset(Vec3(mean(a_in), 0.0, 0.0));
  std::vector<double> a(a_in.size());
  for (std::size_t i = 0; i < a.size(); ++i)
    a[i] = a_in[i] - gravity.step(Vec3(a_in[i], 0.0, 0.0)).x();

  const IirDesign highpass = shm_highpass_design(s, fs_hz);
  r.acceleration_filtered_mps2 = run(highpass, std::move(a));
  r.velocity_mps = integrate(r.acceleration_filtered_mps2, dt);
  const double gamma = rc_gamma(s.integration_time_constant_s, fs_hz);
  if (s.drift_removal == DriftRemoval::kFirstOrderHighPass)
    r.velocity_mps = rc_highpass(r.velocity_mps, gamma);
  r.displacement_m = integrate(r.velocity_mps, dt);
  if (s.drift_removal == DriftRemoval::kFirstOrderHighPass)
    r.displacement_m = rc_highpass(r.displacement_m, gamma);

  const std::vector<double>& source = s.spectrum_source == SpectrumSource::kAcceleration
                                          ? r.acceleration_filtered_mps2
                                          : r.displacement_m;
  // First pass on the whole record: the frequency sets the moving-RMS window that finds the
  // oscillating part; the second pass on that part alone leaves the rest noise out.
  DominantFrequency d = dominant_frequency(source, fs_hz, s.spectrum);
  if (!d.found) {
    r.status = ShmStatus::kNoDominantFrequency;
    r.spectrum = power_spectrum(source, fs_hz, s.spectrum.spectrum);
    return r;
  }
  auto period = static_cast<std::size_t>(std::lround(fs_hz / d.frequency_hz));
  std::tie(r.active_begin, r.active_end) = oscillating_part(
      r.acceleration_filtered_mps2, std::max<std::size_t>(period, 1), s.active_threshold);
  const std::span<const double> active(source.data() + r.active_begin,
                                       r.active_end - r.active_begin);
  if (active.size() >= kShmMinimumSamples) {
    const DominantFrequency d2 = dominant_frequency(active, fs_hz, s.spectrum);
    if (d2.found) d = d2;
    r.spectrum = power_spectrum(active, fs_hz, s.spectrum.spectrum);
  } else {
    r.spectrum = power_spectrum(source, fs_hz, s.spectrum.spectrum);
  }
  r.measured_frequency_hz = d.frequency_hz;
  r.dominant_frequency_hz = calibrate_frequency(s, d.frequency_hz);

  // The signal in the record oscillates at f_m (the calibration maps f_m to the truth), so the
  // chain gain and the cycle length are taken at f_m.
  r.chain_gain = s.gain_correction == FilterGainCorrection::kAtDominantFrequency
                     ? shm_chain_gain(s, fs_hz, d.frequency_hz)
                     : 1.0;
  const double samples_per_cycle = fs_hz / d.frequency_hz;
  for (std::size_t k = 0;; ++k) {
    const auto begin =
        r.active_begin +
        static_cast<std::size_t>(std::llround(static_cast<double>(k) * samples_per_cycle));
    const auto end =
        r.active_begin +
        static_cast<std::size_t>(std::llround(static_cast<double>(k + 1) * samples_per_cycle));
    if (end > r.active_end || end <= begin) break;
    // Any window one period long holds exactly one maximum and one minimum of a steady
    // oscillation, whatever its phase, so the windows need not start at a zero crossing.
    const auto [lo, hi] =
        std::minmax_element(r.displacement_m.begin() + static_cast<std::ptrdiff_t>(begin),
                            r.displacement_m.begin() + static_cast<std::ptrdiff_t>(end));
    r.cycles.push_back({begin, end, static_cast<double>(begin) * dt, static_cast<double>(end) * dt,
                        (*hi - *lo) / r.chain_gain});
  }
  if (r.cycles.empty()) {
    r.status = ShmStatus::kNoFullCycle;
    return r;
  }
  std::vector<double> strokes;
  strokes.reserve(r.cycles.size());
  for (const ShmCycle& c : r.cycles) strokes.push_back(c.peak_to_peak_m);
  r.peak_to_peak_m = median(std::move(strokes));
  const std::size_t n_active = r.active_end - r.active_begin;
  r.displacement_rms_m =
      rms_about_mean({r.displacement_m.data() + r.active_begin, n_active}) / r.chain_gain;
  r.acceleration_rms_mps2 =
      rms_about_mean({r.acceleration_filtered_mps2.data() + r.active_begin, n_active});
  return r;
}

}  // namespace hikz
