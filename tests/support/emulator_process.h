#pragma once
// One rig-firmware-sim child process for the emulator tests, with a pipe on its standard input
// and one on its standard output (its first line names the two ports).
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <stdexcept>
#include <string>
#include <vector>

namespace rig_test {

class EmulatorProcess {
 public:
  using Clock = std::chrono::steady_clock;
  /// Runs RIG_FIRMWARE_SIM_BINARY with `args` (its options after the program name).
  explicit EmulatorProcess(const std::vector<std::string>& args) {
    int in[2], out[2];
    if (pipe(in) != 0 || pipe(out) != 0) throw std::runtime_error("pipe");
    std::vector<std::string> argv{RIG_FIRMWARE_SIM_BINARY};
    argv.insert(argv.end(), args.begin(), args.end());
    std::vector<char*> cargv;
    for (auto& a : argv) cargv.push_back(a.data());
    cargv.push_back(nullptr);
    pid_ = fork();
    if (pid_ == 0) {
      dup2(in[0], STDIN_FILENO);
      dup2(out[1], STDOUT_FILENO);
      close(in[1]);
      close(out[0]);
      execv(cargv[0], cargv.data());
      _exit(127);
    }
    close(in[0]);
    close(out[1]);
    stdin_ = in[1];
    stdout_ = out[0];
  }
  /// The echo or the real firmwares with a scenario, as `rig run --rig firmware-sim` starts it.
  EmulatorProcess(const std::string& table_elf, const std::string& imu_elf,
                  const std::string& scenario, std::vector<std::string> more = {})
      : EmulatorProcess(with(table_elf, imu_elf, scenario, std::move(more))) {}
  EmulatorProcess(const EmulatorProcess&) = delete;
  EmulatorProcess& operator=(const EmulatorProcess&) = delete;
  ~EmulatorProcess() {
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
    if (stdin_ >= 0) close(stdin_);
    close(stdout_);
  }
  /// The first line it prints, within `timeout`.
  std::string first_line(std::chrono::milliseconds timeout = std::chrono::seconds(5)) {
    std::string line;
    const auto end = Clock::now() + timeout;
    while (Clock::now() < end) {
      pollfd p{stdout_, POLLIN, 0};
      if (poll(&p, 1, 100) <= 0) continue;
      char c;
      if (read(stdout_, &c, 1) != 1) break;
      if (c == '\n') return line;
      line += c;
    }
    return line;
  }
  void close_stdin() {
    close(stdin_);
    stdin_ = -1;
  }
  /// Exit status after waiting up to timeout, or -1 if still running.
  int wait_exit(std::chrono::milliseconds timeout) {
    const auto end = Clock::now() + timeout;
    while (Clock::now() < end) {
      int status = 0;
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      }
      usleep(10000);
    }
    return -1;
  }
  void terminate() { kill(pid_, SIGTERM); }

 private:
  static std::vector<std::string> with(const std::string& table_elf, const std::string& imu_elf,
                                       const std::string& scenario, std::vector<std::string> more) {
    std::vector<std::string> a{"--table-elf", table_elf, "--imu-elf", imu_elf,
                               "--scenario",  scenario,  "--seed",    "7"};
    a.insert(a.end(), more.begin(), more.end());
    return a;
  }
  pid_t pid_ = -1;
  int stdin_ = -1, stdout_ = -1;
};

}  // namespace rig_test
