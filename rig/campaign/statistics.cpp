#include "rig/campaign/statistics.h"

#include <algorithm>
#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <stdexcept>

namespace rig::campaign {

double quantile_of_sorted(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) throw std::invalid_argument("quantile of an empty sample");
  const double h = (static_cast<double>(sorted.size()) - 1.0) * std::clamp(p, 0.0, 1.0);
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (h - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

double student_t_975(double dof) {
  if (!(dof >= 1.0)) throw std::invalid_argument("Student t needs at least one degree of freedom");
  return boost::math::quantile(boost::math::students_t_distribution<double>(dof), 0.975);
}

namespace {
struct MeanStd {
  double mean = 0.0;
  std::optional<double> std;
};

/// Two passes (mean, then squared deviations): accurate for samples whose spread is tiny next to
/// their mean, such as a dominant frequency.
MeanStd mean_std(const std::vector<double>& v) {
  MeanStd r;
  double sum = 0.0;
  for (double x : v) sum += x;
  r.mean = sum / static_cast<double>(v.size());
  if (v.size() >= 2) {
    double ss = 0.0;
    for (double x : v) ss += (x - r.mean) * (x - r.mean);
    r.std = std::sqrt(ss / static_cast<double>(v.size() - 1));
  }
  return r;
}
}  // namespace

SampleSummary summarize(const std::vector<double>& values) {
  SampleSummary s;
  s.n = values.size();
  if (values.empty()) return s;
  const MeanStd ms = mean_std(values);
  s.mean = ms.mean;
  s.std = ms.std;
  std::vector<double> sorted = values;
  std::sort(sorted.begin(), sorted.end());
  s.min = sorted.front();
  s.max = sorted.back();
  s.median = quantile_of_sorted(sorted, 0.50);
  s.p05 = quantile_of_sorted(sorted, 0.05);
  s.p25 = quantile_of_sorted(sorted, 0.25);
  s.p75 = quantile_of_sorted(sorted, 0.75);
  s.p95 = quantile_of_sorted(sorted, 0.95);
  if (ms.std) {
    const double half =
        student_t_975(static_cast<double>(s.n - 1)) * *ms.std / std::sqrt(static_cast<double>(s.n));
    s.ci95_low = ms.mean - half;
    s.ci95_high = ms.mean + half;
  }
  return s;
}

void VerdictCount::add(const std::string& verdict) {
  ++runs;
  if (verdict == "PASS") ++passed;
  if (verdict == "PASS" || verdict == "FAIL" || verdict == "MISSING") ++judged;
}

std::optional<double> pass_rate(const VerdictCount& count) {
  if (count.judged == 0 || count.runs == 0) return std::nullopt;
  return static_cast<double>(count.passed) / static_cast<double>(count.runs);
}

PairedSummary paired_improvement(const std::vector<double>& algorithm,
                                 const std::vector<double>& baseline) {
  if (algorithm.size() != baseline.size())
    throw std::invalid_argument("paired samples of different sizes");
  std::vector<double> d;
  d.reserve(algorithm.size());
  PairedSummary p;
  for (std::size_t i = 0; i < algorithm.size(); ++i) {
    d.push_back(std::abs(baseline[i]) - std::abs(algorithm[i]));
    if (d.back() > 0.0) ++p.wins;
  }
  const SampleSummary s = summarize(d);
  p.n = s.n;
  p.mean_improvement = s.mean;
  p.ci95_low = s.ci95_low;
  p.ci95_high = s.ci95_high;
  return p;
}

WelchTest welch_t_test(double mean_a, double std_a, std::size_t n_a, double mean_b, double std_b,
                       std::size_t n_b) {
  WelchTest w;
  if (n_a < 2 || n_b < 2) return w;
  const double va = std_a * std_a / static_cast<double>(n_a);
  const double vb = std_b * std_b / static_cast<double>(n_b);
  const double se2 = va + vb;
  if (!(se2 > 0) || !std::isfinite(se2) || !std::isfinite(mean_a) || !std::isfinite(mean_b))
    return w;
  w.defined = true;
  w.t = (mean_b - mean_a) / std::sqrt(se2);
  // Welch-Satterthwaite degrees of freedom.
  w.df =
      se2 * se2 / (va * va / static_cast<double>(n_a - 1) + vb * vb / static_cast<double>(n_b - 1));
  const boost::math::students_t dist(w.df);
  w.p_two_sided = 2.0 * boost::math::cdf(boost::math::complement(dist, std::abs(w.t)));
  return w;
}

}  // namespace rig::campaign
