#include "rig/commands/rig_options.h"

namespace rig::commands {

void add_rig_options(CLI::App& cmd, rigs::RigOptions& o, bool unattended) {
  cmd.add_option(
         "--rig", o.kind,
         unattended
             ? "sim, firmware-sim or serial (one run at a time on the last two; docs/campaign.md)"
             : "sim, firmware-sim or serial (docs/serial.md)")
      ->capture_default_str();
  cmd.add_option("--table-port", o.table_port,
                 "serial rig: table controller port, a path or a USB serial number");
  cmd.add_option("--imu-port", o.imu_port,
                 "serial rig: IMU streamer port, a path or a USB serial number");
  cmd.add_option("--rig-config", o.rig_config,
                 "rig config YAML: ports and axis mechanics (docs/serial.md)");
  cmd.add_option("--fault", o.faults,
                 std::string("sim, firmware-sim: inject a fault") +
                     (unattended ? " into every run" : "") +
                     ", KIND,key=value,... e.g. silence,device=table,dir=to-device,at=step+0.5 "
                     "(docs/emulator.md; on the sim "
                     "rig: docs/reliability.md); repeatable");
  cmd.add_flag("--clear-alarm", o.clear_alarm,
               unattended
                   ? "serial: clear an alarm the table controller holds when a run starts (left by "
                     "an earlier run's "
                     "fault), so an unattended campaign goes on; without it such runs are refused"
                   : "serial: clear an alarm the table controller still holds from before (the "
                     "e-stop that ended the "
                     "last run); without it such a run is refused, or asked for at a terminal");
}

}  // namespace rig::commands
