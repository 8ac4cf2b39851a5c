#pragma once
// Makes the rig a scenario runs on from its name on the command line.
#include <memory>
#include <string>

#include "rig/run/rig_backend.h"

namespace rig::run {

/// `sim` (the only rig of this build). Throws std::invalid_argument naming the known rigs.
std::unique_ptr<RigBackend> make_rig(const std::string& kind);

}  // namespace rig::run
