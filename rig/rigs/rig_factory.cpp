#include "rig/rigs/rig_factory.h"

#include <unistd.h>

#include <iostream>
#include <stdexcept>
#include <string>

#include "rig/serial/firmware_sim_rig.h"
#include "rig/serial/serial_rig.h"
#include "rig/sim/sim_faults.h"
#include "rig/sim/sim_rig.h"

namespace rig::rigs {

std::unique_ptr<RigBackend> make_rig(const RigOptions& a) {
  if (!a.faults.empty() && a.kind == "serial")
    throw std::invalid_argument(
        "--fault needs --rig sim or firmware-sim: real hardware is not faulted on purpose");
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
    if (a.clear_alarm) {
      o.clear_latched_alarm = [](const std::string&) { return true; };
    } else if (a.ask_at_terminal && ::isatty(STDIN_FILENO) != 0) {
      o.clear_latched_alarm = [](const std::string& alarm) {
        std::cerr << "rig: the table controller holds " << alarm
                  << " latched from before this run. Is the bench safe to move? Clear it and go on "
                     "[y/N]: "
                  << std::flush;
        std::string answer;
        std::getline(std::cin, answer);
        return answer == "y" || answer == "Y" || answer == "yes";
      };
    }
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

}  // namespace rig::rigs
