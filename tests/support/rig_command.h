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
inline CommandRun run_rig(const std::string& args, bool with_stderr = true) {
  const std::string cmd = std::string(RIG_BINARY) + " " + args + (with_stderr ? " 2>&1" : " 2>/dev/null");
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
