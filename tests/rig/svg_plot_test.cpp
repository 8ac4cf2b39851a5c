#include "rig/report/svg_plot.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <regex>
#include <string>
#include <vector>

namespace rig::report {
namespace {

std::size_t count(const std::string& text, const std::string& needle) {
  std::size_t n = 0;
  for (auto p = text.find(needle); p != std::string::npos; p = text.find(needle, p + 1)) ++n;
  return n;
}

/// The (x, y) pixel pairs of every polyline of the series named `name`.
std::vector<std::pair<double, double>> points_of(const std::string& svg, const std::string& name) {
  std::vector<std::pair<double, double>> out;
  const auto g = svg.find("data-name=\"" + name + "\"");
  if (g == std::string::npos) return out;
  const auto end = svg.find("</g>", g);
  const std::regex pt(R"((-?[0-9.]+),(-?[0-9.]+))");
  const std::string body = svg.substr(g, end - g);
  for (std::sregex_iterator it(body.begin(), body.end(), pt), e; it != e; ++it)
    out.emplace_back(std::stod((*it)[1]), std::stod((*it)[2]));
  return out;
}

TEST(NiceTicks, CoverTheRangeInStepsOfOneTwoOrFiveTimesAPowerOfTen) {
  for (auto [lo, hi] : std::vector<std::pair<double, double>>{
           {0.0, 1.0}, {-0.0031, 0.0127}, {3.0, 9.0}, {-250.0, 10.0}, {1e-7, 3e-7}}) {
    const Ticks t = nice_ticks(lo, hi, 6);
    ASSERT_GE(t.values.size(), 3u) << lo << " " << hi;
    EXPECT_LE(t.values.size(), 13u);
    const double mantissa = t.step / std::pow(10.0, std::floor(std::log10(t.step)));
    EXPECT_TRUE(std::abs(mantissa - 1) < 1e-9 || std::abs(mantissa - 2) < 1e-9 ||
                std::abs(mantissa - 5) < 1e-9)
        << t.step;
    EXPECT_GE(t.values.front(), lo - 1e-12);
    EXPECT_LT(t.values.front() - lo, t.step);  // no tick left out at the bottom
    EXPECT_LE(t.values.back(), hi + 1e-12);
    EXPECT_LT(hi - t.values.back(), t.step);
  }
}

TEST(MinMaxDecimate, KeepsTheExtremesAndBothEnds) {
  std::vector<double> y(10000);
  for (std::size_t i = 0; i < y.size(); ++i) y[i] = std::sin(0.01 * static_cast<double>(i));
  y[4321] = 5.0;  // a spike
  y[777] = -7.0;  // and a dip
  const auto idx = minmax_decimate(y, 100);
  EXPECT_LE(idx.size(), 301u);
  EXPECT_EQ(idx.front(), 0u);
  EXPECT_EQ(idx.back(), y.size() - 1);
  EXPECT_TRUE(std::is_sorted(idx.begin(), idx.end()));
  EXPECT_NE(std::find(idx.begin(), idx.end(), 4321u), idx.end());
  EXPECT_NE(std::find(idx.begin(), idx.end(), 777u), idx.end());
  EXPECT_EQ(minmax_decimate(std::vector<double>(50, 1.0), 100).size(), 50u);
}

TEST(FlagIntervals, TurnRunsOfOnesIntoOnOffTimes) {
  const std::vector<double> t{0, 1, 2, 3, 4, 5, 6};
  const std::vector<double> f{1, 1, 0, 0, 1, 0, 1};
  const auto iv = flag_intervals(t, f);
  ASSERT_EQ(iv.size(), 3u);
  EXPECT_EQ(iv[0], std::make_pair(0.0, 2.0));
  EXPECT_EQ(iv[1], std::make_pair(4.0, 5.0));
  EXPECT_EQ(iv[2], std::make_pair(6.0, 6.0));
}

LinePlot ramp_plot() {
  LinePlot p;
  p.id = "ramp";
  p.title = "ramp <&> test";
  p.x_label = "t [s]";
  p.y_label = "y [m]";
  Series up{"truth", {0, 1, 2, 3, 4}, {0, 1, 2, 3, 4}, "truth.csv:px", "RUN-1", true};
  Series down{"hikz", {0, 1, 2, 3, 4}, {4, 3, 2, 1, 0}, "estimates_hikz.csv:px", "RUN-1", false};
  p.series = {up, down};
  return p;
}

TEST(LinePlot, DrawsEverySeriesWithItsRunAndSourceAndIsDeterministic) {
  const LinePlot p = ramp_plot();
  const std::string svg = render_line_plot(p);
  EXPECT_EQ(svg, render_line_plot(p));
  EXPECT_EQ(svg.rfind("<svg xmlns=\"http://www.w3.org/2000/svg\"", 0), 0u);
  EXPECT_EQ(count(svg, "<polyline"), 2u);
  EXPECT_NE(svg.find("data-run=\"RUN-1\" data-source=\"estimates_hikz.csv:px\""),
            std::string::npos);
  EXPECT_NE(svg.find("ramp &lt;&amp;&gt; test"), std::string::npos);  // escaped title
  EXPECT_EQ(svg.find("ramp <&>"), std::string::npos);
  // Larger y is higher on the page (smaller pixel y); larger x further right.
  const auto up = points_of(svg, "truth");
  ASSERT_EQ(up.size(), 5u);
  for (std::size_t i = 1; i < up.size(); ++i) {
    EXPECT_GT(up[i].first, up[i - 1].first);
    EXPECT_LT(up[i].second, up[i - 1].second);
  }
  // Both lines cross at the middle sample, so they share that pixel.
  const auto down = points_of(svg, "hikz");
  ASSERT_EQ(down.size(), 5u);
  EXPECT_NEAR(up[2].first, down[2].first, 1e-9);
  EXPECT_NEAR(up[2].second, down[2].second, 1e-9);
  // Inside the plot area (72 px left margin, 760 - 170 px right edge, 28 px top, 300 - 44 px).
  for (const auto& [x, y] : up) {
    EXPECT_GE(x, 72.0 - 1e-9);
    EXPECT_LE(x, 590.0 + 1e-9);
    EXPECT_GE(y, 28.0);
    EXPECT_LE(y, 256.0);
  }
}

TEST(LinePlot, ClipsASeriesThatDivergesFarBeyondTheOthers) {
  LinePlot p = ramp_plot();
  p.series.push_back({"strapdown",
                      {0, 1, 2, 3, 4},
                      {0, 100, 200, 300, 400},
                      "estimates_strapdown.csv:px",
                      "RUN-1",
                      false});
  const std::string svg = render_line_plot(p);
  EXPECT_NE(svg.find("strapdown (clipped)"), std::string::npos);
  EXPECT_EQ(svg.find("hikz (clipped)"), std::string::npos);
  // The kept series still fill the height: the truth's 0 and 4 are near the bottom and top.
  const auto up = points_of(svg, "truth");
  EXPECT_GT(up.front().second, 240.0);
  EXPECT_LT(up.back().second, 45.0);
}

TEST(LinePlot, LogAxisDropsNonPositiveValuesAndLabelsDecades) {
  LinePlot p;
  p.id = "psd";
  p.y_scale = AxisScale::kLog10;
  p.series = {{"truth", {0, 1, 2, 3}, {1e-6, 0.0, 1e-3, 1e-1}, "s", "R", false}};
  const std::string svg = render_line_plot(p);
  EXPECT_EQ(count(svg, "<polyline"), 2u);  // broken at the zero
  EXPECT_NE(svg.find(">1e-06<"), std::string::npos);
  EXPECT_NE(svg.find(">0.1<"), std::string::npos);
}

TEST(FlagStripsPlot, DrawsOneRectanglePerInterval) {
  FlagStrips f;
  f.id = "flags";
  f.x_min = 0, f.x_max = 10;
  f.rows = {{"hikz stance", {{0, 3}, {6, 10}}, "estimates_hikz.csv:stance", "R"},
            {"hikz yaw_correction", {}, "estimates_hikz.csv:yaw_correction", "R"}};
  const std::string svg = render_flag_strips(f);
  const auto g = svg.find("data-name=\"hikz stance\"");
  ASSERT_NE(g, std::string::npos);
  EXPECT_EQ(count(svg.substr(g, svg.find("</g>", g) - g), "<rect"), 2u);
  EXPECT_NE(svg.find("data-source=\"estimates_hikz.csv:yaw_correction\""), std::string::npos);
}

TEST(BoxPlotRender, DrawsEveryValueWithItsRunId) {
  BoxPlot b;
  b.id = "box";
  BoxGroup g;
  g.name = "eskf";
  g.values = {1, 2, 3, 4};
  g.run_ids = {"a", "b", "c", "d"};
  g.p05 = 1.15, g.p25 = 1.75, g.median = 2.5, g.p75 = 3.25, g.p95 = 3.85;
  b.groups = {g};
  const std::string svg = render_box_plot(b);
  EXPECT_EQ(count(svg, "<circle"), 4u);
  for (const char* id : {"a", "b", "c", "d"})
    EXPECT_NE(svg.find(std::string("data-run=\"") + id + "\""), std::string::npos);
  EXPECT_EQ(svg, render_box_plot(b));
}

TEST(LinePlot, DrawsEachAxisAsOneGridPathOneTickPathAndALabelPerTick) {
  const std::string svg = render_line_plot(ramp_plot());
  // x then y: the grid lines, the tick marks and the labels, one of each per tick
  std::size_t at = 0;
  for (int axis = 0; axis < 2; ++axis) {
    const auto grid = svg.find("<path class=\"grid\" d=\"", at);
    ASSERT_NE(grid, std::string::npos) << axis;
    const auto ticks = svg.find("<path class=\"ticks\" d=\"", grid);
    const auto labels = svg.find("<g class=\"tick-labels\"", ticks);
    ASSERT_NE(labels, std::string::npos) << axis;
    const std::string g = svg.substr(grid, svg.find("/>", grid) - grid);
    const std::string t = svg.substr(ticks, svg.find("/>", ticks) - ticks);
    const std::string l = svg.substr(labels, svg.find("</g>", labels) - labels);
    EXPECT_GE(count(g, "M"), 3u) << g;
    EXPECT_EQ(count(t, "M"), count(g, "M")) << t;
    EXPECT_EQ(count(l, "<text"), count(g, "M")) << l;
    EXPECT_NE(g.find("fill=\"none\""), std::string::npos);
    at = labels + 1;
  }
  // 0 to 4 on both axes: the labels include both ends
  EXPECT_NE(svg.find(">0</text>"), std::string::npos);
  EXPECT_NE(svg.find(">4</text>"), std::string::npos);
}

TEST(FormatNumber, IsLocaleFreeAndHandlesNonFinite) {
  EXPECT_EQ(format_number(0.2418, 4), "0.2418");
  EXPECT_EQ(format_number(-0.0, 4), "0");
  EXPECT_EQ(format_number(1234567.0, 4), "1.235e+06");
  EXPECT_EQ(format_number(std::nan(""), 4), "nan");
}

}  // namespace
}  // namespace rig::report

namespace {

TEST(SimplifyPolyline, DropsPointsOnTheLineAndKeepsAPeak) {
  // A straight ramp with one spike: the ramp's inner points go, the spike and the ends stay.
  std::vector<std::pair<double, double>> pts;
  for (int i = 0; i <= 100; ++i) pts.emplace_back(i, i == 50 ? 80.0 : 0.5 * i);
  const auto kept = rig::report::simplify_polyline(pts, 0.5);
  EXPECT_EQ(kept.front(), 0u);
  EXPECT_EQ(kept.back(), 100u);
  EXPECT_NE(std::find(kept.begin(), kept.end(), 50u), kept.end());
  EXPECT_LE(kept.size(), 5u);
  EXPECT_EQ(rig::report::simplify_polyline(pts, 0.0).size(), pts.size());  // 0: keeps all
}

TEST(BoxPlot, LogAxisWhenValuesSpanDecades) {
  using namespace rig::report;
  EXPECT_TRUE(spans_decades(5.0, 2500.0));
  EXPECT_FALSE(spans_decades(5.0, 40.0));
  EXPECT_FALSE(spans_decades(0.0, 40.0));
  BoxPlot b;
  b.id = "log";
  b.y_scale = AxisScale::kLog10;
  b.groups = {
      {"eskf", 4, 4.5, 5, 5.5, 6, {4, 5, 6}, {"A", "B", "C"}, "x"},
      {"strapdown", 1000, 2000, 2500, 3000, 4000, {1000, 2500, 4000}, {"A", "B", "C"}, "x"}};
  const std::string svg = render_box_plot(b);
  EXPECT_NE(svg.find(">10<"), std::string::npos);  // decade ticks
  EXPECT_NE(svg.find(">100<"), std::string::npos);
}

TEST(FlagStripsPlot, ManyIntervalsBecomeOnePath) {
  using namespace rig::report;
  FlagStrips f;
  f.id = "dense";
  f.x_min = 0, f.x_max = 1000;
  FlagRow row{"ikz stance", {}, "estimates_ikz.csv:stance", "R"};
  for (int i = 0; i < 200; ++i) row.intervals.emplace_back(5.0 * i, 5.0 * i + 2.0);
  f.rows = {row};
  const std::string svg = render_flag_strips(f);
  const auto g = svg.find("data-name=\"ikz stance\"");
  const std::string group = svg.substr(g, svg.find("</g>", g) - g);
  EXPECT_EQ(group.find("<rect"), std::string::npos);
  EXPECT_NE(group.find("<path d=\"M"), std::string::npos);
  // one horizontal segment per interval, stroked as high as a bar (row height 16 - 4)
  const std::string d = group.substr(
      group.find("d=\"") + 3, group.find('"', group.find("d=\"") + 3) - group.find("d=\"") - 3);
  EXPECT_EQ(count(d, "M"), 200u);
  EXPECT_EQ(count(d, "h"), 200u);
  EXPECT_NE(group.find("stroke-width=\"12\""), std::string::npos);
  EXPECT_NE(group.find("fill=\"none\""), std::string::npos);
}

}  // namespace
