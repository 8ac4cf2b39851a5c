#pragma once
// Files of a run under results/<run-id>/: time series as CSV and the run record as JSON, each
// written to a temporary name and renamed into place, so a reader never sees half a file.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "hikz/types.h"
#include "rig/io/files.h"
#include "rig/run/recording.h"

namespace rig::run {

/// Bytes a run of `imu_samples` and `mag_samples` with `algorithms` estimate tracks puts in its
/// folder (series, raw captures, record), from the measured size of each file's row; about 1.5x
/// over, so that a run that starts has the room to finish.
std::uintmax_t estimated_run_bytes(double imu_samples, double mag_samples, std::size_t algorithms);

/// The estimate CSV: t,px,py,pz,vx,vy,vz,qw,qx,qy,qz,roll,pitch,yaw then one 0/1 column per flag
/// (SI units, radians, body-to-navigation quaternion).
void format_estimates_csv(io::TextSink& out, std::span<const hikz::Estimate> track);
/// The samples as the estimators saw them, every number in the shortest form that reads back to
/// the same double, so that replaying a run (rig replay) feeds the estimators identical samples.
void format_imu_csv(io::TextSink& out, std::span<const hikz::ImuSample> imu);
void format_mag_csv(io::TextSink& out, std::span<const hikz::MagSample> mag);
void format_truth_csv(io::TextSink& out, std::span<const hikz::MotionState> truth);

/// The same as whole strings (small files, tests).
std::string estimates_csv(std::span<const hikz::Estimate> track);
std::string imu_csv(const Recording& r);
std::string mag_csv(const Recording& r);
std::string truth_csv(const Recording& r);

/// Formats a series straight into `path`, atomically, a chunk at a time.
template <class Rows>
void write_series_atomically(const std::filesystem::path& path, void (*format)(io::TextSink&, Rows),
                             Rows rows) {
  io::AtomicFile f(path);
  format(f, rows);
  f.commit();
}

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

}  // namespace rig::run
