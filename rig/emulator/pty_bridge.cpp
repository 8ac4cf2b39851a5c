#include "rig/emulator/pty_bridge.h"

#include <fcntl.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "rig/emulator/avr_device.h"

namespace rig::emulator {

PtyBridge::PtyBridge() { open_pty(); }

void PtyBridge::open_pty() {
  char name[256] = {};
  termios raw{};
  cfmakeraw(&raw);
  if (openpty(&master_, &slave_keep_, name, &raw, nullptr) != 0)
    throw EmulatorError(std::string("openpty: ") + std::strerror(errno));
  slave_name_ = name;
  // The slave stays open here too: without it the master reads EIO whenever the host has
  // closed its side, and bytes the firmware sends before the host opens the port are kept
  // in the pty (a real Uno's would be lost; the host starts the handshake either way).
  const int fl = fcntl(master_, F_GETFL);
  fcntl(master_, F_SETFL, fl | O_NONBLOCK);
}

PtyBridge::~PtyBridge() {
  if (master_ >= 0) close(master_);
  if (slave_keep_ >= 0) close(slave_keep_);
}

void PtyBridge::unplug() {
  if (master_ >= 0) close(master_);
  if (slave_keep_ >= 0) close(slave_keep_);
  master_ = slave_keep_ = -1;
  to_host_.clear();
  filtered_ = 0;
}

void PtyBridge::replug() {
  if (master_ < 0) open_pty();
}

void PtyBridge::connect(AvrDevice& device) {
  device_ = &device;
  device.on_uart_byte([this](std::uint64_t, std::uint8_t b) { to_host_.push_back(b); });
}

void PtyBridge::pump(std::size_t max_pending) {
  if (!device_) return;
  if (master_ < 0) {  // unplugged: the device talks to nobody
    to_host_.clear();
    filtered_ = 0;
    return;
  }
  std::uint8_t buf[1024];
  while (device_->uart_pending() < max_pending) {
    const ssize_t n = read(master_, buf, sizeof buf);
    if (n <= 0) break;  // EAGAIN: nothing more now
    if (to_device_filter_) {
      std::vector<std::uint8_t> v(buf, buf + n);
      to_device_filter_(v);
      if (!v.empty()) device_->uart_send(v.data(), v.size());
    } else {
      device_->uart_send(buf, static_cast<std::size_t>(n));
    }
  }
  if (to_host_filter_ && !to_host_.empty()) {
    // Only bytes not yet offered to the pty pass the filter: a partial write keeps the rest,
    // which were filtered already, at the front.
    std::vector<std::uint8_t> fresh(to_host_.begin() + static_cast<std::ptrdiff_t>(filtered_),
                                    to_host_.end());
    to_host_.resize(filtered_);
    to_host_filter_(fresh);
    to_host_.insert(to_host_.end(), fresh.begin(), fresh.end());
  }
  filtered_ = to_host_.size();
  std::size_t done = 0;
  while (done < to_host_.size()) {
    const ssize_t n = write(master_, to_host_.data() + done, to_host_.size() - done);
    if (n <= 0) break;  // pty buffer full: keep the rest for the next pump
    done += static_cast<std::size_t>(n);
  }
  to_host_.erase(to_host_.begin(), to_host_.begin() + static_cast<std::ptrdiff_t>(done));
  filtered_ = to_host_.size();
  // Nobody reading: a real USB adapter drops what it cannot deliver; keep at most 1 MiB.
  constexpr std::size_t kMaxBacklog = 1u << 20;
  if (to_host_.size() > kMaxBacklog) {
    to_host_.erase(to_host_.begin(),
                   to_host_.begin() + static_cast<std::ptrdiff_t>(to_host_.size() - kMaxBacklog));
    filtered_ = to_host_.size();
  }
}

}  // namespace rig::emulator
