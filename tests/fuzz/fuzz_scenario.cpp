// The scenario loader (rig/scenario/scenario_loader.h) on any text: it must never throw, never
// report an internal error, and either return a scenario or diagnostics that each carry a message
// and a place inside the text (line and column within the document). A loaded scenario has a
// finite, non-negative nominal duration. Playback files are not opened (check_files off).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <variant>

#include "rig/scenario/scenario_loader.h"
#include "tests/fuzz/fuzz_check.h"

RIG_FUZZ_TARGET(scenario) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  rig::scenario::LoadOptions options;
  options.check_files = false;
  const auto result = rig::scenario::load_scenario_text(text, "fuzz/scenario.yaml", options);
  const int lines = static_cast<int>(std::count(text.begin(), text.end(), '\n')) + 1;
  if (!result) {
    RIG_FUZZ_CHECK(!result.errors().empty());
    RIG_FUZZ_CHECK(result.errors().size() <= options.limits.max_diagnostics);
    for (const auto& d : result.errors()) {
      RIG_FUZZ_CHECK(!d.message.empty());
      RIG_FUZZ_CHECK(d.message.rfind("internal error", 0) == std::string::npos);
      RIG_FUZZ_CHECK(d.line >= 0 && d.line <= lines + 1 && d.column >= 0);
      RIG_FUZZ_CHECK(d.file == "fuzz/scenario.yaml");
    }
    return 0;
  }
  const rig::scenario::Scenario& s = result.value();
  RIG_FUZZ_CHECK(!s.steps.empty() && s.steps.size() <= options.limits.max_steps);
  bool playback = false;
  for (const auto& st : s.steps)
    playback = playback || std::holds_alternative<rig::scenario::PlaybackStep>(st.action);
  if (!playback) {  // a playback's length would be read from its file
    const double d = rig::scenario::nominal_duration_s(s);
    RIG_FUZZ_CHECK(std::isfinite(d) && d >= 0.0);
  }
  return 0;
}
