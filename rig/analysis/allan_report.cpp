#include "rig/analysis/allan_report.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "rig/report/svg_plot.h"

namespace rig::analysis {
namespace {
/// IEEE 952 annex C: the bias-instability floor is B sqrt(2 ln 2 / pi) (hikz/allan_variance.h).
const double kFloor = std::sqrt(2.0 * std::log(2.0) / 3.14159265358979323846);

}  // namespace

AllanAnalysis analyse_allan(std::span<const hikz::ImuSample> x, double rate_hz,
                            const hikz::AllanFitSettings& s) {
  if (x.size() < 4) throw std::invalid_argument("Allan deviation: needs at least 4 samples");
  if (!(rate_hz > 0.0)) throw std::invalid_argument("Allan deviation: the rate must be positive");
  AllanAnalysis a;
  a.rate_hz = rate_hz;
  a.samples = x.size();
  a.duration_s = static_cast<double>(x.size()) / rate_hz;
  const char* axes = "xyz";
  for (int c = 0; c < 6; ++c) {
    std::vector<double> y(x.size());
    for (std::size_t i = 0; i < x.size(); ++i)
      y[i] = c < 3 ? x[i].omega_b(c) : x[i].specific_force_b(c - 3);
    AllanChannel& ch = a.channels[static_cast<std::size_t>(c)];
    ch.name = std::string(c < 3 ? "gyro_" : "accel_") + axes[c % 3];
    ch.unit = c < 3 ? "rad/s" : "m/s^2";
    ch.points = hikz::allan_deviation(y, rate_hz);
    ch.fit = hikz::fit_allan_noise(ch.points, s);
  }
  return a;
}

std::string allan_csv(const AllanAnalysis& a) {
  std::string out =
      "tau_s,clusters,gyro_x_radps,gyro_y_radps,gyro_z_radps,accel_x_mps2,accel_y_mps2,accel_z_"
      "mps2\n";
  const auto& ref = a.channels[0].points;
  for (std::size_t i = 0; i < ref.size(); ++i) {
    out += fmt::format("{:.9g},{}", ref[i].tau_s, ref[i].clusters);
    for (const AllanChannel& ch : a.channels) out += fmt::format(",{:.9g}", ch.points[i].deviation);
    out += "\n";
  }
  return out;
}

std::string allan_svg(const AllanAnalysis& a, const std::string& title) {
  const double W = 900, panel_h = 360, left = 90, right = 20, top = 50, gap = 70;
  const double plot_w = W - left - right, plot_h = panel_h - 40;
  const double H = top + 2 * panel_h + gap;
  std::string svg = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0}\" height=\"{1}\" viewBox=\"0 0 {0} "
      "{1}\" "
      "font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" "
      "fill=\"white\"/>\n"
      "<text x=\"{2}\" y=\"24\" font-size=\"15\">{3}</text>\n",
      W, H, left, report::xml_escape(title));
  const char* colours[3] = {"#d62728", "#2ca02c", "#1f77b4"};
  for (int p = 0; p < 2; ++p) {
    const double y0 = top + p * (panel_h + gap);
    // Axis ranges: whole decades around the data.
    double tmin = std::numeric_limits<double>::max(), tmax = 0,
           smin = std::numeric_limits<double>::max(), smax = 0;
    for (int c = 3 * p; c < 3 * p + 3; ++c)
      for (const auto& pt : a.channels[static_cast<std::size_t>(c)].points)
        if (pt.deviation > 0) {
          tmin = std::min(tmin, pt.tau_s);
          tmax = std::max(tmax, pt.tau_s);
          smin = std::min(smin, pt.deviation);
          smax = std::max(smax, pt.deviation);
        }
    if (!(tmax > 0)) continue;
    const double lt0 = std::floor(std::log10(tmin)),
                 lt1 = std::max(lt0 + 1, std::ceil(std::log10(tmax)));
    const double ls0 = std::floor(std::log10(smin)),
                 ls1 = std::max(ls0 + 1, std::ceil(std::log10(smax)));
    const auto X = [&](double tau) {
      return left + (std::log10(tau) - lt0) / (lt1 - lt0) * plot_w;
    };
    const auto Y = [&](double s) {
      return y0 + plot_h - (std::log10(s) - ls0) / (ls1 - ls0) * plot_h;
    };
    svg += fmt::format(
        "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"black\"/>\n",
        left, y0, plot_w, plot_h);
    for (double d = lt0; d <= lt1; d += 1) {
      const double x = X(std::pow(10.0, d));
      svg += fmt::format(
          "<line x1=\"{0}\" y1=\"{1}\" x2=\"{0}\" y2=\"{2}\" stroke=\"#ddd\"/>"
          "<text x=\"{0}\" y=\"{3}\" text-anchor=\"middle\">1e{4}</text>\n",
          x, y0, y0 + plot_h, y0 + plot_h + 16, d);
    }
    for (double d = ls0; d <= ls1; d += 1) {
      const double y = Y(std::pow(10.0, d));
      svg += fmt::format(
          "<line x1=\"{0}\" y1=\"{1}\" x2=\"{2}\" y2=\"{1}\" stroke=\"#ddd\"/>"
          "<text x=\"{3}\" y=\"{4}\" text-anchor=\"end\">1e{5}</text>\n",
          left, y, left + plot_w, left - 6, y + 4, d);
    }
    svg += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">tau (s)</text>\n",
                       left + plot_w / 2, y0 + plot_h + 34);
    svg += fmt::format(
        "<text x=\"20\" y=\"{0}\" transform=\"rotate(-90 20 {0})\" text-anchor=\"middle\">"
        "{1} Allan deviation ({2})</text>\n",
        y0 + plot_h / 2, p == 0 ? "gyroscope" : "accelerometer", p == 0 ? "rad/s" : "m/s^2");
    const auto clip = [&](double tau, double s) {
      return tau >= std::pow(10.0, lt0) && tau <= std::pow(10.0, lt1) && s >= std::pow(10.0, ls0) &&
             s <= std::pow(10.0, ls1);
    };
    for (int k = 0; k < 3; ++k) {
      const AllanChannel& ch = a.channels[static_cast<std::size_t>(3 * p + k)];
      std::string pts;
      for (const auto& pt : ch.points)
        if (pt.deviation > 0) pts += fmt::format("{:.1f},{:.1f} ", X(pt.tau_s), Y(pt.deviation));
      svg += fmt::format(
          "<polyline points=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"1.8\"/>\n", pts,
          colours[k]);
      // Fitted lines: sigma = N_ieee / sqrt(tau), K_ieee sqrt(tau / 3), and the floor 0.664 B.
      const auto line = [&](auto sigma, double t_from, double t_to) {
        std::string l;
        for (int i = 0; i <= 40; ++i) {
          const double tau = t_from * std::pow(t_to / t_from, i / 40.0);
          const double s = sigma(tau);
          if (clip(tau, s)) l += fmt::format("{:.1f},{:.1f} ", X(tau), Y(s));
        }
        if (!l.empty())
          svg += fmt::format(
              "<polyline points=\"{}\" fill=\"none\" stroke=\"{}\" stroke-dasharray=\"5,4\"/>\n", l,
              colours[k]);
      };
      const double t_lo = std::pow(10.0, lt0), t_hi = std::pow(10.0, lt1);
      if (ch.fit.white_ieee)
        line([&](double tau) { return *ch.fit.white_ieee / std::sqrt(tau); }, t_lo, t_hi);
      if (ch.fit.rate_random_walk_ieee)
        line([&](double tau) { return *ch.fit.rate_random_walk_ieee * std::sqrt(tau / 3.0); }, t_lo,
             t_hi);
      if (ch.fit.bias_instability && ch.fit.bias_instability_tau_s) {
        const double tb = *ch.fit.bias_instability_tau_s;
        line([&](double) { return kFloor * *ch.fit.bias_instability; }, tb / 4, tb * 4);
      }
      std::string legend = ch.name;
      if (ch.fit.white_ieee) legend += fmt::format("  N {:.3g}", *ch.fit.white_ieee);
      if (ch.fit.bias_instability) legend += fmt::format("  B {:.3g}", *ch.fit.bias_instability);
      if (ch.fit.rate_random_walk_ieee)
        legend += fmt::format("  K {:.3g}", *ch.fit.rate_random_walk_ieee);
      svg += fmt::format("<text x=\"{}\" y=\"{}\" fill=\"{}\">{}</text>\n", left + plot_w - 330,
                         y0 + 18 + 16 * k, colours[k], report::xml_escape(legend));
    }
  }
  svg += fmt::format(
      "<text x=\"{}\" y=\"{}\" fill=\"#555\">dashed: fitted white noise (slope -1/2), rate random "
      "walk (+1/2), bias-instability floor 0.664 B; N, K in IEEE 952 form ({} samples at {:.4g} "
      "Hz)</text>\n",
      left, H - 10, a.samples, a.rate_hz);
  svg += "</svg>\n";
  return svg;
}

}  // namespace rig::analysis
