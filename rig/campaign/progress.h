#pragma once
// The progress display of a campaign: a bar with the ETA redrawn in place on a terminal, one
// plain line per run otherwise (logs, CI, Slurm output files).
#include <cstdio>

#include "rig/campaign/campaign.h"

namespace rig::campaign {

enum class ProgressStyle { kBar, kLines };

/// The style for a stream: a bar when it is a terminal.
ProgressStyle progress_style_for(std::FILE* stream);

/// A progress callback that writes to `stream` in the given style.
ProgressFn make_progress_display(std::FILE* stream, ProgressStyle style);

/// "1:05" / "1:02:03" for a duration in seconds; "?" when not known.
std::string format_duration(double seconds);

}  // namespace rig::campaign
