#pragma once
// What the fuzz targets share. Built with libFuzzer (tests/fuzz/CMakeLists.txt), a target is
// LLVMFuzzerTestOneInput and a failed property aborts, so that libFuzzer keeps the input as a
// crash. Built into the GoogleTest suites with RIG_FUZZ_REPLAY (tests/*/fuzz_regressions_test.cpp),
// a target is rig_fuzz_<name>() and a failed property throws, so that the suites replay the
// regression inputs of tests/fuzz/regressions/ with the normal compiler.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

#ifdef RIG_FUZZ_REPLAY
#define RIG_FUZZ_TARGET(name) int rig_fuzz_##name(const std::uint8_t* data, std::size_t size)
#define RIG_FUZZ_INIT(name) int rig_fuzz_init_##name()
#define RIG_FUZZ_CHECK(cond)                                                          \
  do {                                                                                \
    if (!(cond))                                                                      \
      throw std::logic_error(std::string(__FILE__) + ":" + std::to_string(__LINE__) + \
                             ": fuzz property failed: " #cond);                       \
  } while (0)
#else
#define RIG_FUZZ_TARGET(name) \
  extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
#define RIG_FUZZ_INIT(name) extern "C" int LLVMFuzzerInitialize(int*, char***)
#define RIG_FUZZ_CHECK(cond)                                                                \
  do {                                                                                      \
    if (!(cond)) {                                                                          \
      std::fprintf(stderr, "%s:%d: fuzz property failed: %s\n", __FILE__, __LINE__, #cond); \
      std::abort();                                                                         \
    }                                                                                       \
  } while (0)
#endif
