#pragma once
// The operator's stop: one per process, set by SIGINT or SIGTERM (Ctrl-C, Slurm's scancel) or
// by request(), and read by everything that moves or plans motion:
//   - the campaign takes no new run once it is set;
//   - a rig that drives tables (serial, firmware-sim) ends the running step with ESTOP and
//     throws RigAbort with stopped_by_operator, so the run's record says ABORTED and how far
//     it got;
//   - a second signal while the first is being honoured writes the ESTOP byte straight to every
//     registered table port from the signal handler (write(2) is async-signal-safe) and exits
//     with 128 + the signal at once.
// The command that runs tables installs the handlers once (`rig run`, `rig campaign`), so that
// no run replaces them (a per-run handler used to restore the default action after the run:
// a Ctrl-C between two runs of a campaign then killed the process without a safe stop).
#include <atomic>
#include <cstdint>

namespace rig::run {

class StopRequest {
 public:
  /// The process's one stop request.
  static StopRequest& process();

  /// Installs the SIGINT and SIGTERM handlers (idempotent); restore_signal_handlers() puts the
  /// previous ones back.
  void install_signal_handlers();
  void restore_signal_handlers();

  bool requested() const { return flag_.load(); }
  /// The flag itself, for code that takes a std::atomic<bool> (the campaign's workers).
  const std::atomic<bool>& flag() const { return flag_; }
  /// The signal that set it (SIGINT, SIGTERM), 0 for request() or none.
  int signal() const { return signal_.load(); }
  /// "SIGINT", "SIGTERM" or "a stop request".
  const char* cause() const;
  /// Sets the stop from code (tests, a supervisor) as a signal would, without exiting on a second.
  void request();
  /// Clears it (a new command in the same process, tests).
  void reset();
  /// A file descriptor that becomes readable when the stop is set and stays so until reset():
  /// an event loop waits on it (boost::asio::posix::stream_descriptor, poll) instead of polling.
  int wake_fd() const { return wake_fd_; }

  /// While the returned guard lives, a second signal writes `byte` to `fd` before exiting.
  class EmergencyPort {
   public:
    EmergencyPort() = default;
    EmergencyPort(EmergencyPort&& o) noexcept : slot_(o.slot_) { o.slot_ = -1; }
    EmergencyPort& operator=(EmergencyPort&& o) noexcept;
    EmergencyPort(const EmergencyPort&) = delete;
    EmergencyPort& operator=(const EmergencyPort&) = delete;
    ~EmergencyPort();

   private:
    friend class StopRequest;
    explicit EmergencyPort(int slot) : slot_(slot) {}
    int slot_ = -1;
  };
  EmergencyPort register_emergency_port(int fd, std::uint8_t byte);

  /// The signal handler's work (public for the extern "C" trampoline).
  void on_signal(int sig);

  static constexpr int kMaxEmergencyPorts = 8;

 private:
  StopRequest();
  std::atomic<bool> flag_{false};
  std::atomic<int> signal_{0};
  int wake_fd_ = -1;
  bool installed_ = false;
  struct Port {
    std::atomic<int> fd{-1};
    std::atomic<std::uint8_t> byte{0};
  };
  Port ports_[kMaxEmergencyPorts];
};

}  // namespace rig::run
