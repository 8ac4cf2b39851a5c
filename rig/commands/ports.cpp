#include "rig/commands/ports.h"

#include <fmt/core.h>

#include "rig/serial/port_list.h"

namespace rig::commands {

void add_ports_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "ports", "list serial ports: USB VID:PID, serial number, manufacturer, description");
  cmd->callback([] {
    const auto ports = serial::list_ports();
    if (ports.empty()) {
      fmt::print(
          "no serial ports found (a USB board shows as /dev/ttyACM* or /dev/ttyUSB*; see "
          "docs/serial.md)\n");
      return;
    }
    fmt::print("{:<16} {:<9} {:<10} {:<20} {:<20} {}\n", "port", "VID:PID", "transport",
               "serial number", "manufacturer", "description");
    for (const auto& p : ports) {
      const std::string vidpid =
          p.usb_vid ? fmt::format("{:04x}:{:04x}", *p.usb_vid, *p.usb_pid) : "-";
      fmt::print("{:<16} {:<9} {:<10} {:<20} {:<20} {}\n", p.name, vidpid, p.transport,
                 p.serial_number.empty() ? "-" : p.serial_number,
                 p.manufacturer.empty() ? "-" : p.manufacturer, p.description);
    }
  });
}

}  // namespace rig::commands
