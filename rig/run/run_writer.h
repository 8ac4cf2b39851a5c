#pragma once
// Files of a run under results/<run-id>/: time series as CSV and the run record as JSON, each
// written to a temporary name and renamed into place, so a reader never sees half a file.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hikz/types.h"
#include "rig/sim/recording.h"

namespace rig::run {

/// Writes `text` to `path` atomically (temporary file in the same folder, flush, rename).
void write_file_atomically(const std::filesystem::path& path, const std::string& text);

/// The estimate CSV: t,px,py,pz,vx,vy,vz,qw,qx,qy,qz,roll,pitch,yaw then one 0/1 column per flag
/// (SI units, radians, body-to-navigation quaternion).
std::string estimates_csv(const std::vector<hikz::Estimate>& track);
/// The samples as the estimators saw them, every number in the shortest form that reads back to
/// the same double, so that replaying a run (rig replay) feeds the estimators identical samples.
std::string imu_csv(const Recording& r);
std::string mag_csv(const Recording& r);
std::string truth_csv(const Recording& r);

/// A run id that sorts by time: 20261214T001500Z-<scenario>-r<repetition>-s<seed>; a numeric
/// suffix is added when the folder (or its staging folder) already exists.
std::string make_run_id(const std::filesystem::path& results_dir, const std::string& scenario,
                        int repetition, std::uint64_t seed);

/// Where a run's files are written before the whole folder is renamed to its run id:
/// `.<run-id>.partial` beside it. A folder with this name is an unfinished run and can be removed.
std::string staging_dir_name(const std::string& run_id);
bool is_staging_dir_name(const std::string& name);
/// The current time, ISO 8601 UTC ("2026-12-14T00:57:30Z"), for the records' timestamps.
std::string utc_now_iso8601();

/// Checks that a name used in a path cannot leave its folder (no separators, no "..").
bool is_safe_path_component(const std::string& name);

}  // namespace rig::run
