#include "rig/version.h"

namespace rig {
const char* software_version() { return RIG_VERSION; }
}  // namespace rig
