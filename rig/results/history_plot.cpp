#include "rig/results/history_plot.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "rig/io/xml_text.h"

namespace rig::results {

using io::xml_escape;

namespace {
struct Range {
  double lo = 0.0, hi = 0.0;
  bool any = false;
};

Range range_of(const std::vector<std::optional<double>>& values) {
  Range r;
  for (const auto& v : values) {
    if (!v) continue;
    if (!r.any) r.lo = r.hi = *v;
    r.lo = std::min(r.lo, *v);
    r.hi = std::max(r.hi, *v);
    r.any = true;
  }
  return r;
}

}  // namespace

std::string sparkline(const std::vector<std::optional<double>>& values) {
  const Range r = range_of(values);
  const int levels = static_cast<int>(std::strlen(kSparkLevels));
  std::string out;
  for (const auto& v : values) {
    if (!v) {
      out += ' ';
      continue;
    }
    int k = levels / 2;
    if (r.hi > r.lo)
      k = std::clamp(static_cast<int>(std::floor((*v - r.lo) / (r.hi - r.lo) * levels)), 0,
                     levels - 1);
    out += kSparkLevels[k];
  }
  return out;
}

std::string svg_chart(const std::vector<std::optional<double>>& values,
                      const std::vector<std::string>& groups, const std::string& title,
                      const std::string& unit) {
  constexpr double kW = 800, kH = 320, kLeft = 80, kRight = 20, kTop = 40, kBottom = 50;
  Range r = range_of(values);
  if (!r.any) r = {0.0, 1.0, true};
  if (r.hi == r.lo) {
    const double pad = r.lo == 0.0 ? 1.0 : std::abs(r.lo) * 0.1;
    r.lo -= pad;
    r.hi += pad;
  }
  const std::size_t n = values.size();
  auto x_of = [&](std::size_t i) {
    return n <= 1 ? kLeft + (kW - kLeft - kRight) / 2
                  : kLeft +
                        (kW - kLeft - kRight) * static_cast<double>(i) / static_cast<double>(n - 1);
  };
  auto y_of = [&](double v) { return kTop + (kH - kTop - kBottom) * (r.hi - v) / (r.hi - r.lo); };
  std::string s = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0}\" height=\"{1}\" viewBox=\"0 0 {0} "
      "{1}\" "
      "font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" "
      "fill=\"white\"/>\n"
      "<text x=\"{2}\" y=\"20\" font-size=\"14\">{3}</text>\n",
      kW, kH, kLeft, xml_escape(title));
  // Axes with the extreme values and the run count.
  s += fmt::format("<line x1=\"{0}\" y1=\"{1}\" x2=\"{0}\" y2=\"{2}\" stroke=\"black\"/>\n", kLeft,
                   kTop, kH - kBottom);
  s += fmt::format("<line x1=\"{0}\" y1=\"{1}\" x2=\"{2}\" y2=\"{1}\" stroke=\"black\"/>\n", kLeft,
                   kH - kBottom, kW - kRight);
  for (double v : {r.lo, (r.lo + r.hi) / 2, r.hi})
    s += fmt::format("<text x=\"{}\" y=\"{:.1f}\" text-anchor=\"end\">{:.4g}</text>\n", kLeft - 6,
                     y_of(v) + 4, v);
  s += fmt::format(
      "<text x=\"14\" y=\"{:.1f}\" transform=\"rotate(-90 14 {:.1f})\" "
      "text-anchor=\"middle\">{}</text>\n",
      (kH) / 2, (kH) / 2, xml_escape(unit));
  s += fmt::format(
      "<text x=\"{:.1f}\" y=\"{}\" text-anchor=\"middle\">run (oldest to newest, {} runs)</text>\n",
      (kLeft + kW - kRight) / 2, kH - 12, n);
  // Where the group (version) changes.
  for (std::size_t i = 0; i < groups.size() && i < n; ++i) {
    if (i > 0 && groups[i] == groups[i - 1]) continue;
    const double x = i == 0 ? x_of(0) : (x_of(i - 1) + x_of(i)) / 2;
    if (i > 0)
      s += fmt::format(
          "<line x1=\"{0:.1f}\" y1=\"{1}\" x2=\"{0:.1f}\" y2=\"{2}\" stroke=\"gray\" "
          "stroke-dasharray=\"4 3\"/>\n",
          x, kTop, kH - kBottom);
    s += fmt::format("<text x=\"{:.1f}\" y=\"{}\" fill=\"gray\">{}</text>\n", x + 3, kTop - 4,
                     xml_escape(groups[i]));
  }
  std::string path;
  for (std::size_t i = 0; i < n; ++i) {
    if (!values[i]) continue;
    path += fmt::format("{}{:.1f},{:.1f} ", path.empty() ? "M" : "L", x_of(i), y_of(*values[i]));
    s += fmt::format("<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"2\" fill=\"steelblue\"/>\n", x_of(i),
                     y_of(*values[i]));
  }
  if (!path.empty()) s += "<path d=\"" + path + "\" fill=\"none\" stroke=\"steelblue\"/>\n";
  s += "</svg>\n";
  return s;
}

}  // namespace rig::results
