#pragma once
// Pictures of a metric's history: a text sparkline for the terminal and an SVG line chart.
#include <optional>
#include <string>
#include <vector>

namespace rig::results {

/// Eight ASCII levels, lowest first.
inline constexpr const char* kSparkLevels = "_.:-=+*#";

/// One character per value, scaled linearly between the smallest and largest value (all equal:
/// the middle level); an undefined value is a space.
std::string sparkline(const std::vector<std::optional<double>>& values);

/// A line chart of the values in run order with a y axis in `unit`; `groups[i]` labels value i
/// (a firmware or software version) and a dashed line marks where it changes. Self-contained SVG.
std::string svg_chart(const std::vector<std::optional<double>>& values,
                      const std::vector<std::string>& groups, const std::string& title,
                      const std::string& unit);

}  // namespace rig::results
