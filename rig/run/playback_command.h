#pragma once
// A playback step's table command, the same on every rig: the ground-acceleration record read
// (CSV or PEER NGA .AT2), filtered, double-integrated and scaled to the step's stroke.
#include "rig/io/ground_motion.h"
#include "rig/scenario/scenario.h"

namespace rig::run {

/// Throws RigError naming the file (and line) when the record cannot be read or converted.
io::TableCommand playback_command(const scenario::PlaybackStep& step);

}  // namespace rig::run
