#include "rig/run/rig_factory.h"

#include <stdexcept>

#include "rig/serial/firmware_sim_rig.h"
#include "rig/serial/serial_rig.h"
#include "rig/sim/sim_faults.h"
#include "rig/sim/sim_rig.h"

namespace rig::run {

std::unique_ptr<RigBackend> make_rig(const RigOptions& a) {
  if (!a.faults.empty() && a.kind == "serial")
    throw std::invalid_argument("--fault needs --rig sim or firmware-sim: real hardware is not faulted on purpose");
  std::vector<scenario::FaultSpec> faults;
  for (const auto& t : a.faults) {
    auto f = scenario::parse_fault(t);
    if (auto* msg = std::get_if<std::string>(&f)) throw std::invalid_argument("--fault: " + *msg);
    faults.push_back(std::get<scenario::FaultSpec>(f));
    if (a.kind == "sim")
      if (const std::string why = sim::sim_fault_refusal(faults.back()); !why.empty())
        throw std::invalid_argument("--fault: " + why);
  }
  if (a.kind == "sim") return std::make_unique<sim::SimRig>(std::move(faults));
  if (a.kind == "serial") {
    serial::SerialRigOptions o;
    o.table_port = a.table_port;
    o.imu_port = a.imu_port;
    o.rig_config = a.rig_config;
    return std::make_unique<serial::SerialRig>(o);
  }
  if (a.kind == "firmware-sim") {
    serial::FirmwareSimOptions o;
    o.rig_config = a.rig_config;
    o.faults = std::move(faults);
    return std::make_unique<serial::FirmwareSimRig>(o);
  }
  throw std::invalid_argument("unknown rig '" + a.kind + "' (known: sim, firmware-sim, serial)");
}

}  // namespace rig::run
