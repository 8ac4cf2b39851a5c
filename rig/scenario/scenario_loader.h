#pragma once
// Loads a scenario YAML file into a Scenario and validates it before anything moves: schema
// (keys, types, units), the tables' limits and travel (the step list is simulated), the
// MPU-9250's settings, the algorithms and the judging limits. Never throws: the result holds
// either the Scenario or every problem found, each with file, line and column.
//
// The schema, with every key, unit, default and limit, is documented in scenarios/README.md.
// Hostile input is refused before it can hurt: documents larger than LoadLimits::max_bytes,
// nesting deeper than LoadLimits::max_depth, and YAML anchors and aliases (which would let a
// small file expand into a huge one) are errors, not expanded.
#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "rig/scenario/diagnostic.h"
#include "rig/scenario/scenario.h"

namespace rig::scenario {

namespace yaml {
class Reader;
struct Node;
}  // namespace yaml

/// Whether the file that names a site uses a magnetometer, and so needs the geomagnetic field.
enum class SiteField { kNeeded, kNotNeeded };

/// Reads a `site:` map (name, latitude_deg, longitude_deg, height_m, date or decimal_year, each
/// checked; with kNeeded the date must lie inside one of the built-in WMMs, env::magnetic_models)
/// into `site`; shared by every loader whose files name a site. Problems go to the reader's
/// diagnostics.
void read_site(yaml::Reader& reader, const yaml::Node* node, env::Site& site,
               SiteField field = SiteField::kNeeded);

using LoadResult = Result<Scenario>;

/// Limits against hostile or runaway input.
struct LoadLimits {
  std::size_t max_bytes = 1u << 20;  ///< 1 MiB: a scenario is a page of text, not a data set
  int max_depth = 16;                ///< nested maps/lists; the schema itself needs 5
  std::size_t max_steps = 10000;
  std::size_t max_diagnostics = 100;  ///< stop reporting after this many
};

struct LoadOptions {
  LoadLimits limits;
  /// Check that playback files exist and are readable (off: only their paths are resolved).
  bool check_files = true;
};

/// Reads and validates a scenario file. Relative playback paths resolve against its folder.
LoadResult load_scenario_file(const std::filesystem::path& file, const LoadOptions& options = {});

/// Validates YAML text; `file_name` names it in diagnostics, and its folder is where relative
/// playback paths resolve (the current folder when it has none).
LoadResult load_scenario_text(std::string_view text, const std::string& file_name,
                              const LoadOptions& options = {});

/// Sum of the steps' durations as commanded (profiles, sine cycles, playback duration_s; a
/// playback of the whole record counts the record's length when the file tells it, else 0).
double nominal_duration_s(const Scenario& scenario);

/// The algorithms a scenario may list: every navigation pipeline (hikz::pipeline_names()) and
/// "shm", the structural monitoring chain of thesis section 3.4 on the raw accelerometer.
const std::vector<std::string>& algorithm_names();

}  // namespace rig::scenario
