#pragma once
// Replays the inputs of a fuzz target (its seeds, tests/fuzz/corpus/<target>/, and the inputs
// that once failed, tests/fuzz/regressions/<target>/) through the target's own code built with
// the normal compiler (RIG_FUZZ_REPLAY, tests/fuzz/fuzz_check.h): a property that fails or an
// exception that escapes is a test failure naming the input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "tests/support/reliability_log.h"

namespace rig_test {

struct FuzzReplay {
  std::size_t seeds = 0;
  std::size_t regressions = 0;
  std::size_t failures = 0;
};

template <typename Target>
FuzzReplay replay_fuzz_inputs(const std::string& target, Target run) {
  FuzzReplay out;
  const std::filesystem::path root = std::filesystem::path(RIG_SOURCE_DIR) / "tests" / "fuzz";
  for (const char* kind : {"corpus", "regressions"}) {
    const std::filesystem::path dir = root / kind / target;
    if (!std::filesystem::is_directory(dir)) continue;
    std::vector<std::filesystem::path> files;
    for (const auto& e : std::filesystem::directory_iterator(dir))
      if (e.is_regular_file()) files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const auto& f : files) {
      std::ifstream in(f, std::ios::binary);
      const std::vector<char> bytes((std::istreambuf_iterator<char>(in)),
                                    std::istreambuf_iterator<char>());
      try {
        run(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
      } catch (const std::exception& e) {
        ++out.failures;
        ADD_FAILURE() << f << ": " << e.what();
      } catch (...) {
        ++out.failures;
        ADD_FAILURE() << f << ": an exception that is not a std::exception";
      }
      ++(std::string(kind) == "corpus" ? out.seeds : out.regressions);
    }
  }
  return out;
}

/// Replays a target's inputs, asserts there were some and none failed, and records the outcome.
template <typename Target>
void expect_fuzz_inputs_pass(const std::string& target, Target run) {
  const FuzzReplay r = replay_fuzz_inputs(target, run);
  EXPECT_GT(r.seeds, 0u) << "no seed inputs for " << target;
  EXPECT_EQ(r.failures, 0u);
  record_outcome("fuzz", target + " seeds and regression inputs, replayed in the gcc build",
                 static_cast<long>(r.seeds + r.regressions),
                 std::to_string(r.seeds) + " seeds and " + std::to_string(r.regressions) +
                     " regression inputs, " + std::to_string(r.failures) + " failures",
                 r.failures == 0 && r.seeds > 0);
}

}  // namespace rig_test
