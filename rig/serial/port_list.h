#pragma once
// Real serial ports as libserialport describes them (USB VID:PID, serial number, manufacturer,
// product). libserialport only enumerates: it cannot open pseudo-terminals, so every port is
// opened with Boost.Asio (device_link.h).
#include <optional>
#include <string>
#include <vector>

namespace rig::serial {

struct PortInfo {
  std::string name;         ///< /dev/ttyACM0
  std::string description;  ///< libserialport's description
  std::string transport;    ///< usb, native, bluetooth
  std::optional<int> usb_vid, usb_pid;
  std::string serial_number, manufacturer, product;
};

/// Every port the OS lists. Throws RigError when the enumeration itself fails.
std::vector<PortInfo> list_ports();

/// A --table-port/--imu-port value: a path (/dev/..., or any existing file) is used as given;
/// anything else is a USB serial number looked up among the listed ports. Throws RigError
/// naming the value and the serial numbers seen when none matches.
std::string resolve_port(const std::string& path_or_serial);

}  // namespace rig::serial
