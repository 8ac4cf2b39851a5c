#include "rig/run/stop_request.h"

#include <sys/eventfd.h>
#include <unistd.h>

#include <csignal>
#include <cstdlib>

namespace rig::run {

namespace {
struct sigaction g_old_int {
}, g_old_term{};

extern "C" void rig_stop_signal_handler(int sig) { StopRequest::process().on_signal(sig); }
}  // namespace

StopRequest& StopRequest::process() {
  static StopRequest instance;
  return instance;
}

StopRequest::StopRequest() {
  // Non-blocking: the handler's write never waits; semaphore-less, so it stays readable.
  wake_fd_ = eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
}

void StopRequest::install_signal_handlers() {
  if (installed_) return;
  struct sigaction sa {};
  sa.sa_handler = rig_stop_signal_handler;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  sigaction(SIGINT, &sa, &g_old_int);
  sigaction(SIGTERM, &sa, &g_old_term);
  installed_ = true;
}

void StopRequest::restore_signal_handlers() {
  if (!installed_) return;
  sigaction(SIGINT, &g_old_int, nullptr);
  sigaction(SIGTERM, &g_old_term, nullptr);
  installed_ = false;
}

const char* StopRequest::cause() const {
  switch (signal_.load()) {
    case SIGINT:
      return "SIGINT";
    case SIGTERM:
      return "SIGTERM";
    default:
      return "a stop request";
  }
}

void StopRequest::on_signal(int sig) {
  // Async-signal-safe only: lock-free atomics, write(2), _exit(2).
  if (flag_.exchange(true)) {
    // The second one: the operator wants out now. Stop the tables first, then leave.
    for (auto& p : ports_) {
      const int fd = p.fd.load();
      if (fd < 0) continue;
      const std::uint8_t b = p.byte.load();
      [[maybe_unused]] const ssize_t n = ::write(fd, &b, 1);
    }
    _exit(128 + sig);
  }
  signal_.store(sig);
  const std::uint64_t one = 1;
  [[maybe_unused]] const ssize_t n = ::write(wake_fd_, &one, sizeof one);
}

void StopRequest::request() {
  if (flag_.exchange(true)) return;
  const std::uint64_t one = 1;
  [[maybe_unused]] const ssize_t n = ::write(wake_fd_, &one, sizeof one);
}

void StopRequest::reset() {
  flag_.store(false);
  signal_.store(0);
  std::uint64_t v = 0;
  [[maybe_unused]] const ssize_t n =
      ::read(wake_fd_, &v, sizeof v);  // drains it: not readable any more
}

StopRequest::EmergencyPort StopRequest::register_emergency_port(int fd, std::uint8_t byte) {
  constexpr int kReserved = -2;  // taken, not armed yet: the handler skips it
  for (int i = 0; i < kMaxEmergencyPorts; ++i) {
    int expected = -1;
    if (!ports_[i].fd.compare_exchange_strong(expected, kReserved)) continue;
    ports_[i].byte.store(byte);
    ports_[i].fd.store(fd);
    return EmergencyPort(i);
  }
  return EmergencyPort();  // full: the ESTOP on the first signal still goes out through the rig
}

StopRequest::EmergencyPort& StopRequest::EmergencyPort::operator=(EmergencyPort&& o) noexcept {
  if (this != &o) {
    if (slot_ >= 0) StopRequest::process().ports_[slot_].fd.store(-1);
    slot_ = o.slot_;
    o.slot_ = -1;
  }
  return *this;
}

StopRequest::EmergencyPort::~EmergencyPort() {
  if (slot_ >= 0) StopRequest::process().ports_[slot_].fd.store(-1);
}

}  // namespace rig::run
