# libFuzzer targets (RIG_BUILD_FUZZERS, clang only; `cmake --preset fuzz`, docs/reliability.md).
# Each target links only what its parser needs: the protocols library (pure) and, for the file
# readers, the rig sources below built into one library, so that the fuzz build does not compile
# the whole controller.
set(RIG_FUZZ_PARSER_SOURCES
  scenario/scenario_loader.cpp scenario/yaml_reader.cpp scenario/fault_spec.cpp
  replay/log_format.cpp replay/log_reader.cpp
  record/run_record.cpp scoring/scorer.cpp scoring/metrics.cpp
  io/csv_table.cpp io/files.cpp
  calibration/calibration_file.cpp analysis/sensor_log.cpp
  kinematics/motion_profile.cpp
  env/site.cpp)
list(TRANSFORM RIG_FUZZ_PARSER_SOURCES PREPEND ${PROJECT_SOURCE_DIR}/rig/)
rig_generate_embedded_wmm(${CMAKE_CURRENT_BINARY_DIR}/embedded_wmm.cpp)
add_library(rig_fuzz_parsers STATIC ${RIG_FUZZ_PARSER_SOURCES} ${CMAKE_CURRENT_BINARY_DIR}/embedded_wmm.cpp)
target_include_directories(rig_fuzz_parsers PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(rig_fuzz_parsers PUBLIC RIG_VERSION="${PROJECT_VERSION}")
target_link_libraries(rig_fuzz_parsers PUBLIC hikz protocols yaml-cpp nlohmann_json::nlohmann_json fmt::fmt Boost::boost
                      PRIVATE rig_compile_options)
rig_precompile_headers(rig_fuzz_parsers RIG)

# name -> library
set(RIG_FUZZERS command_line frame_decoder clock_sync line_window scenario log_format replay_csv calibration)
set(RIG_FUZZ_SECONDS 20 CACHE STRING "Seconds of fuzzing per target in the ctest run (the longer run: docs/reliability.md)")
add_custom_target(fuzzers)
foreach(name ${RIG_FUZZERS})
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  if(name MATCHES "^(command_line|frame_decoder|clock_sync|line_window)$")
    target_link_libraries(fuzz_${name} PRIVATE protocols rig_compile_options)
  else()
    target_link_libraries(fuzz_${name} PRIVATE rig_fuzz_parsers rig_compile_options)
  endif()
  target_compile_definitions(fuzz_${name} PRIVATE RIG_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(fuzzers fuzz_${name})
  add_test(NAME fuzz_${name}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.sh $<TARGET_FILE:fuzz_${name}>
                   ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name} ${CMAKE_CURRENT_BINARY_DIR}/work/${name} ${RIG_FUZZ_SECONDS})
  set_tests_properties(fuzz_${name} PROPERTIES LABELS fuzz TIMEOUT 600)
endforeach()
