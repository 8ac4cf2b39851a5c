#include "rig/serial/port_list.h"

#include <fmt/core.h>
#include <libserialport.h>

#include <filesystem>

#include "rig/run/rig_backend.h"

namespace rig::serial {

namespace {
std::string str(const char* s) { return s ? s : ""; }
}  // namespace

std::vector<PortInfo> list_ports() {
  sp_port** ports = nullptr;
  if (sp_list_ports(&ports) != SP_OK) {
    char* msg = sp_last_error_message();
    const std::string m = str(msg);
    sp_free_error_message(msg);
    throw RigError("cannot list serial ports: " + m);
  }
  std::vector<PortInfo> out;
  for (sp_port** p = ports; *p; ++p) {
    PortInfo i;
    i.name = str(sp_get_port_name(*p));
    i.description = str(sp_get_port_description(*p));
    switch (sp_get_port_transport(*p)) {
      case SP_TRANSPORT_USB: {
        i.transport = "usb";
        int vid = 0, pid = 0;
        if (sp_get_port_usb_vid_pid(*p, &vid, &pid) == SP_OK) i.usb_vid = vid, i.usb_pid = pid;
        i.serial_number = str(sp_get_port_usb_serial(*p));
        i.manufacturer = str(sp_get_port_usb_manufacturer(*p));
        i.product = str(sp_get_port_usb_product(*p));
        break;
      }
      case SP_TRANSPORT_BLUETOOTH:
        i.transport = "bluetooth";
        break;
      default:
        i.transport = "native";
        break;
    }
    out.push_back(std::move(i));
  }
  sp_free_port_list(ports);
  return out;
}

std::string resolve_port(const std::string& v) {
  if (v.empty()) throw RigError("empty port name");
  if (v.front() == '/' || std::filesystem::exists(v)) return v;
  std::string seen;
  for (const auto& p : list_ports()) {
    if (p.serial_number == v) return p.name;
    if (!p.serial_number.empty())
      seen += (seen.empty() ? "" : ", ") + p.serial_number + " (" + p.name + ")";
  }
  throw RigError(
      fmt::format("no serial port with USB serial number '{}' (serial numbers present: {})", v,
                  seen.empty() ? "none" : seen));
}

}  // namespace rig::serial
