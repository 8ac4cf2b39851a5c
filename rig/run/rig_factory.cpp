#include "rig/run/rig_factory.h"

#include <stdexcept>

#include "rig/sim/sim_rig.h"

namespace rig::run {

std::unique_ptr<RigBackend> make_rig(const std::string& kind) {
  if (kind == "sim") return std::make_unique<sim::SimRig>();
  throw std::invalid_argument("rig '" + kind + "' is not available in this build (known: sim)");
}

}  // namespace rig::run
