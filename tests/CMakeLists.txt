include(GoogleTest)
# The fuzz targets' regression inputs are replayed by the suites (fuzz_regressions_test.cpp) with
# the targets' own code, which reads its input through clang's header-only FuzzedDataProvider.
file(GLOB RIG_CLANG_INCLUDE_DIRS /usr/lib/llvm-*/lib/clang/*/include)
find_path(RIG_FUZZED_DATA_PROVIDER_DIR fuzzer/FuzzedDataProvider.h PATHS ${RIG_CLANG_INCLUDE_DIRS})
if(RIG_FUZZED_DATA_PROVIDER_DIR)
  # That folder also holds clang's own stddef.h and intrinsics headers: copy the one header only.
  configure_file(${RIG_FUZZED_DATA_PROVIDER_DIR}/fuzzer/FuzzedDataProvider.h
                 ${CMAKE_CURRENT_BINARY_DIR}/fuzz_include/fuzzer/FuzzedDataProvider.h COPYONLY)
else()
  message(WARNING "fuzzer/FuzzedDataProvider.h (Debian: clang) not found: the fuzz regression inputs are not replayed")
endif()
# One test executable per library; each test file sits under the folder of what it tests.
foreach(suite hikz protocols rig real_data)
  file(GLOB_RECURSE SUITE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${suite}/*.cpp)
  if(NOT RIG_FUZZED_DATA_PROVIDER_DIR)
    list(FILTER SUITE_SOURCES EXCLUDE REGEX "/fuzz_regressions_test\\.cpp$")
  endif()
  if(SUITE_SOURCES)
    add_executable(${suite}_tests ${SUITE_SOURCES})
    target_include_directories(${suite}_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    if(RIG_FUZZED_DATA_PROVIDER_DIR)
      target_include_directories(${suite}_tests SYSTEM PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/fuzz_include)
    endif()
    # The hikz tests check the navigation library against closed-form motions and noise of their
    # own (tests/support/synthetic_motion.h): they link hikz only, so that a bug in the rig's
    # simulation or scoring cannot hide one in an estimator. Tests that run the sim rig on the
    # estimators live in tests/rig.
    if(suite STREQUAL "hikz")
      target_link_libraries(${suite}_tests PRIVATE hikz GTest::gtest GTest::gtest_main rig_compile_options)
    else()
      target_link_libraries(${suite}_tests PRIVATE riglib GTest::gtest GTest::gtest_main rig_compile_options)
    endif()
    target_compile_definitions(${suite}_tests PRIVATE
      RIG_SOURCE_DIR="${PROJECT_SOURCE_DIR}" RIG_SHARED_DATA_DIR="${RIG_SHARED_DATA_DIR}"
      RIG_BINARY="$<TARGET_FILE:rig_cli>")
    add_dependencies(${suite}_tests rig_cli)
    # The serial link tests run a Boost.Asio io_context: see rig/CMakeLists.txt.
    set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/rig/serial_link_test.cpp PROPERTIES COMPILE_OPTIONS "-Wno-null-dereference")
    # GCC 12's false -Wrestrict on assigning a short literal to a std::string member (PR 105329)
    set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/rig/report_statistics_test.cpp PROPERTIES COMPILE_OPTIONS "-Wno-restrict")
    # real_data: the public data sets replayed through the rig binary (tests/real_data/; docs/real-data.md)
    gtest_discover_tests(${suite}_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 LABELS ${suite})
  endif()
endforeach()

# The layers of rig/ (tests/tools/check_layers.py, docs/architecture.md): an include that climbs
# a layer, or folders that include each other, fail the build's tests.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME rig_layers COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/tools/check_layers.py ${PROJECT_SOURCE_DIR})
  set_tests_properties(rig_layers PROPERTIES LABELS lint TIMEOUT 60)
else()
  message(WARNING "python3 not found: the layer check of rig/ (tests/tools/check_layers.py) does not run")
endif()

# Every tracked C++ file formatted as .clang-format says (about 10 s).
find_program(RIG_CLANG_FORMAT clang-format)
if(Python3_Interpreter_FOUND AND RIG_CLANG_FORMAT)
  add_test(NAME rig_format COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/tools/check_format.py
           ${PROJECT_SOURCE_DIR} --clang-format ${RIG_CLANG_FORMAT})
  set_tests_properties(rig_format PROPERTIES LABELS lint TIMEOUT 300)
else()
  message(WARNING "clang-format or python3 not found: the format check (tests/tools/check_format.py) does not run")
endif()

# clang-tidy (.clang-tidy's checks) over what changed since RIG_TIDY_BASE: tens of minutes over
# the whole tree on two cores, so behind an option (tests/tools/tidy_changed.sh runs it alone).
option(RIG_TIDY_CHANGED "ctest runs clang-tidy over the C++ sources changed since RIG_TIDY_BASE" OFF)
set(RIG_TIDY_BASE "HEAD~1" CACHE STRING "the commit tests/tools/tidy_changed.sh compares with")
if(RIG_TIDY_CHANGED)
  add_test(NAME rig_tidy_changed COMMAND ${PROJECT_SOURCE_DIR}/tests/tools/tidy_changed.sh
           ${CMAKE_BINARY_DIR} ${RIG_TIDY_BASE})
  set_tests_properties(rig_tidy_changed PROPERTIES LABELS "lint;tidy" TIMEOUT 3600)
endif()

# The README's main job (the thesis pack x 30 seeds, 450 runs) and its report, made in the build
# folder by the fixture test main_job_report, then measured in headless Chromium by
# ReportInChromium.MainJobReportIsSmallAndOpensFast (docs/report.md, "Size and speed"); the
# same test, discovered above without RIG_MAIN_JOB_REPORT, skips. It times page loads: RUN_SERIAL,
# so that no other test of the suite competes for the cores meanwhile. Label main_job: the asan
# preset leaves both out (the campaign would take many minutes under the sanitizers).
if(TARGET rig_tests)
  set(RIG_MAIN_JOB_DIR ${CMAKE_BINARY_DIR}/main-job)
  add_test(NAME main_job_report
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/rig/main_job_report.sh $<TARGET_FILE:rig_cli> ${PROJECT_SOURCE_DIR} ${RIG_MAIN_JOB_DIR})
  set_tests_properties(main_job_report PROPERTIES FIXTURES_SETUP main_job LABELS main_job TIMEOUT 900)
  add_test(NAME main_job_report_in_chromium
           COMMAND rig_tests --gtest_filter=ReportInChromium.MainJobReportIsSmallAndOpensFast)
  set_tests_properties(main_job_report_in_chromium PROPERTIES
    FIXTURES_REQUIRED main_job LABELS main_job TIMEOUT 300 RUN_SERIAL TRUE
    ENVIRONMENT RIG_MAIN_JOB_REPORT=${RIG_MAIN_JOB_DIR}/campaign/report/report.html
    SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
endif()

# The firmware emulator's tests: fixture firmwares built with avr-gcc, the emulator library,
# and the rig-firmware-sim process on pseudo-terminals.
find_program(AVR_GCC avr-gcc)
if(TARGET emulator AND AVR_GCC)
  file(GLOB EMULATOR_FIXTURES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/emulator/fixtures/*.c)
  set(EMULATOR_FIXTURE_DIR ${CMAKE_CURRENT_BINARY_DIR}/emulator_fixtures)
  set(EMULATOR_FIXTURE_ELFS)
  foreach(src ${EMULATOR_FIXTURES})
    get_filename_component(stem ${src} NAME_WE)
    set(elf ${EMULATOR_FIXTURE_DIR}/${stem}.elf)
    add_custom_command(OUTPUT ${elf}
      COMMAND ${CMAKE_COMMAND} -E make_directory ${EMULATOR_FIXTURE_DIR}
      COMMAND ${AVR_GCC} -mmcu=atmega328p -DF_CPU=16000000UL -Os -Wall -Werror -o ${elf} ${src}
      DEPENDS ${src} COMMENT "avr-gcc ${stem}.c" VERBATIM)
    list(APPEND EMULATOR_FIXTURE_ELFS ${elf})
  endforeach()
  add_custom_target(emulator_fixtures DEPENDS ${EMULATOR_FIXTURE_ELFS})
  file(GLOB EMULATOR_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/emulator/*.cpp)
  add_executable(emulator_tests ${EMULATOR_TEST_SOURCES})
  target_include_directories(emulator_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(emulator_tests PRIVATE emulator GTest::gtest GTest::gtest_main rig_compile_options)
  target_compile_definitions(emulator_tests PRIVATE
    RIG_SOURCE_DIR="${PROJECT_SOURCE_DIR}" EMULATOR_FIXTURE_DIR="${EMULATOR_FIXTURE_DIR}"
    RIG_FIRMWARE_SIM_BINARY="$<TARGET_FILE:rig_firmware_sim>")
  add_dependencies(emulator_tests emulator_fixtures rig_firmware_sim rig_cli)
  target_compile_definitions(emulator_tests PRIVATE RIG_BINARY="$<TARGET_FILE:rig_cli>")
  if(RIG_SHARED_DATA_DIR)
    # the ground-motion records of the playback runs (not in this repository)
    target_compile_definitions(emulator_tests PRIVATE RIG_SHARED_DATA_DIR="${RIG_SHARED_DATA_DIR}")
  endif()
  if(TARGET firmware_table_controller AND TARGET firmware_imu_streamer)
    # the end-to-end runs need the real firmware next to the rig binary's build folder
    add_dependencies(emulator_tests firmware_table_controller firmware_imu_streamer)
    target_compile_definitions(emulator_tests PRIVATE RIG_HAVE_FIRMWARE_ELFS=1)
  endif()
  # RUN_SERIAL: the end-to-end runs are paced to the wall clock and need a core of their own.
  gtest_discover_tests(emulator_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE LABELS emulator)
endif()

# Firmware tests: the real ELFs on the product's emulated Uno (avr_sim) and virtual MPU-9250
# (emulator); needs the firmware build and libsimavr-dev.
if(RIG_HAVE_FIRMWARE)
  if(TARGET emulator)
    file(GLOB FIRMWARE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/firmware/*.cpp)
    add_executable(firmware_tests ${FIRMWARE_TEST_SOURCES})
    target_include_directories(firmware_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR})
    target_link_libraries(firmware_tests PRIVATE avr_sim emulator GTest::gtest GTest::gtest_main rig_compile_options)
    target_compile_definitions(firmware_tests PRIVATE RIG_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
      RIG_FIRMWARE_DIR="${CMAKE_BINARY_DIR}/rig/firmware")
    add_dependencies(firmware_tests firmware_table_controller firmware_imu_streamer)
    gtest_discover_tests(firmware_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 LABELS firmware)
  else()
    message(WARNING "libsimavr or libelf not found (no emulator target): firmware_tests not built")
  endif()
endif()
