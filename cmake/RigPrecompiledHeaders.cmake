# Precompiled headers for the libraries. Most of their translation units include Eigen, and the
# rig's also nlohmann/json, fmt and yaml-cpp (each costs 1-3 s of a core to parse, measured with
# an empty file that includes only it). A target's PCH is built once and loaded by each of its
# files: measured on six riglib files, 41.6 -> 35.0 s of compile time (-16 %); their time is
# mostly code generation, not parsing. Not on the test executables: with GCC 12 a PCH
# lets its false -Warray-bounds / -Wstringop-overflow on inlined std::string code (PR 105329,
# normally silenced as a system header's) through in five test files. Only third-party and standard headers go in, never the project's own, so
# that a change to a project header rebuilds what includes it and nothing else. Headers a file
# does not include are still visible to it through the PCH: the build without PCH
# (-DRIG_PRECOMPILED_HEADERS=OFF) is the check that every file includes what it uses.
option(RIG_PRECOMPILED_HEADERS "Precompile the third-party headers of each target" ON)

set(RIG_PCH_STD <algorithm> <array> <cmath> <cstdint> <functional> <map> <memory> <optional>
                <span> <string> <string_view> <utility> <vector>)
set(RIG_PCH_EIGEN <Eigen/Core> <Eigen/Geometry>)
set(RIG_PCH_RIG <nlohmann/json.hpp> <fmt/format.h> <yaml-cpp/yaml.h>)

# rig_precompile_headers(target [EIGEN] [RIG]): the standard headers and the named groups.
function(rig_precompile_headers target)
  if(NOT RIG_PRECOMPILED_HEADERS)
    return()
  endif()
  cmake_parse_arguments(PCH "EIGEN;RIG" "" "" ${ARGN})
  set(headers ${RIG_PCH_STD})
  if(PCH_EIGEN OR PCH_RIG)
    list(APPEND headers ${RIG_PCH_EIGEN})
  endif()
  if(PCH_RIG)
    list(APPEND headers ${RIG_PCH_RIG})
  endif()
  # C++ only: a C file of the target (none today) must not be given C++ headers.
  list(TRANSFORM headers REPLACE "^(.+)$" "$<$<COMPILE_LANGUAGE:CXX>:\\1>")
  target_precompile_headers(${target} PRIVATE ${headers})
endfunction()
