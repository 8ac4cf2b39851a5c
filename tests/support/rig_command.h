#pragma once
// Runs the built `rig` binary (RIG_BINARY) the way a user's shell would, for end-to-end tests.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace rig_test {

struct CommandRun {
  int exit_code = -1;
  std::string output;
};

/// `rig ARGS` through the shell; stderr is folded into the output when asked, else discarded.
inline CommandRun run_shell(const std::string& cmd);

inline CommandRun run_rig(const std::string& args, bool with_stderr = true) {
  return run_shell(std::string(RIG_BINARY) + " " + args + (with_stderr ? " 2>&1" : " 2>/dev/null"));
}

/// `rig ARGS` with no file allowed beyond `max_file_kib` KiB (RLIMIT_FSIZE, `ulimit -f`), and
/// SIGXFSZ ignored: a write past it fails with EFBIG, as a write to a full disk fails with
/// ENOSPC. No privilege needed, unlike a small filesystem.
inline CommandRun run_rig_with_file_limit(const std::string& args, long max_file_kib) {
  return run_shell("ulimit -f " + std::to_string(max_file_kib) + "; trap '' XFSZ; exec " +
                   std::string(RIG_BINARY) + " " + args + " 2>&1");
}

/// A shell command line; its standard output (and whatever it redirects there).
inline CommandRun run_shell(const std::string& cmd) {
  CommandRun r;
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  std::array<char, 4096> buf{};
  std::size_t n = 0;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.output.append(buf.data(), n);
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

}  // namespace rig_test
