#include "rig/campaign/progress.h"

#include <fmt/core.h>
#include <unistd.h>

#include <cmath>
#include <string>

namespace rig::campaign {

ProgressStyle progress_style_for(std::FILE* stream) {
  return ::isatty(::fileno(stream)) ? ProgressStyle::kBar : ProgressStyle::kLines;
}

std::string format_duration(double seconds) {
  if (!(seconds >= 0.0) || !std::isfinite(seconds)) return "?";
  const long s = std::lround(seconds);
  if (s >= 3600) return fmt::format("{}:{:02}:{:02}", s / 3600, (s / 60) % 60, s % 60);
  return fmt::format("{}:{:02}", s / 60, s % 60);
}

ProgressFn make_progress_display(std::FILE* stream, ProgressStyle style) {
  return [stream, style](const ProgressUpdate& u) {
    const double fraction =
        u.total ? static_cast<double>(u.done) / static_cast<double>(u.total) : 1.0;
    const std::string eta = u.stopping ? "stopping" : "ETA " + format_duration(u.eta_s);
    if (style == ProgressStyle::kLines) {
      fmt::print(stream, "[{}/{}] {} ({})\n", u.done, u.total, u.last, eta);
    } else {
      constexpr int kWidth = 30;
      const int filled = static_cast<int>(fraction * kWidth);
      const std::string bar = std::string(static_cast<std::size_t>(filled), '#') +
                              std::string(static_cast<std::size_t>(kWidth - filled), '-');
      // \r and "erase line": the bar redraws in place; `rig campaign` ends the line when it stops.
      fmt::print(stream, "\r\033[K[{}] {}/{} {:3.0f}%  {}  {}", bar, u.done, u.total,
                 100.0 * fraction, eta, u.last);
    }
    std::fflush(stream);
  };
}

}  // namespace rig::campaign
