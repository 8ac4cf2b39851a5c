#pragma once
// A pseudo-terminal standing in for the Uno's USB serial port: the host opens the slave side
// (/dev/pts/N) like any serial port; the emulator moves bytes between the master side and the
// emulated UART0. Each bridge has its own pty and makes no fixed symlink, so several emulators
// run side by side (simavr's uart_pty part links /tmp/simavr-uart0 to whichever started last).
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace rig::emulator {

class AvrDevice;

class PtyBridge {
 public:
  /// Opens a pty in raw mode (no echo, no line discipline: binary frames pass untouched).
  /// Throws EmulatorError when the system has none to give.
  PtyBridge();
  ~PtyBridge();
  PtyBridge(const PtyBridge&) = delete;
  PtyBridge& operator=(const PtyBridge&) = delete;

  /// The slave's path, what the host opens.
  const std::string& port() const { return slave_name_; }
  /// Connects the device's UART0: its output goes to the host, the host's bytes to it.
  void connect(AvrDevice& device);
  /// Moves what is waiting both ways without blocking. Reads from the host only while the
  /// device has fewer than `max_pending` bytes queued, so a fast writer is held back by the
  /// pty's own buffer (as by a USB serial adapter's) instead of piling up here.
  void pump(std::size_t max_pending = 4096);

  /// Applied to each batch of bytes on its way (fault injection, rig/emulator/fault_injector.h):
  /// the filter may change, remove or add bytes. Empty: bytes pass untouched.
  using Filter = std::function<void(std::vector<std::uint8_t>&)>;
  void set_filters(Filter to_host, Filter to_device) {
    to_host_filter_ = std::move(to_host);
    to_device_filter_ = std::move(to_device);
  }
  /// The cable pulled: the pty closes (the host's reads and writes fail) and what the device
  /// sends meanwhile is lost.
  void unplug();
  /// Plugged back: a new pty (a new name, as a USB port may get); port() names it.
  void replug();
  bool plugged() const { return master_ >= 0; }

 private:
  void open_pty();
  int master_ = -1, slave_keep_ = -1;
  std::string slave_name_;
  AvrDevice* device_ = nullptr;
  std::vector<std::uint8_t> to_host_;
  Filter to_host_filter_, to_device_filter_;
  std::size_t filtered_ = 0;  ///< bytes at the front of to_host_ that have passed the filter
};

}  // namespace rig::emulator
