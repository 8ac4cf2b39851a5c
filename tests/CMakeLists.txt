include(GoogleTest)
# One test executable per library; each test file sits under the folder of what it tests.
foreach(suite hikz protocols rig)
  file(GLOB_RECURSE SUITE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${suite}/*.cpp)
  if(SUITE_SOURCES)
    add_executable(${suite}_tests ${SUITE_SOURCES})
    target_include_directories(${suite}_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(${suite}_tests PRIVATE riglib GTest::gtest GTest::gtest_main rig_compile_options)
    target_compile_definitions(${suite}_tests PRIVATE
      RIG_SOURCE_DIR="${PROJECT_SOURCE_DIR}" RIG_SHARED_DATA_DIR="${RIG_SHARED_DATA_DIR}"
      RIG_BINARY="$<TARGET_FILE:rig_cli>")
    add_dependencies(${suite}_tests rig_cli)
    gtest_discover_tests(${suite}_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
  endif()
endforeach()

# Firmware tests: the real ELFs in libsimavr (needs the firmware build and libsimavr-dev).
if(RIG_HAVE_FIRMWARE)
  pkg_check_modules(SIMAVR IMPORTED_TARGET simavr)
  if(SIMAVR_FOUND)
    file(GLOB FIRMWARE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/firmware/*.cpp)
    add_executable(firmware_tests ${FIRMWARE_TEST_SOURCES})
    target_include_directories(firmware_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR})
    # libsimavr's headers are C: keep the project's strict C++ warnings off them
    target_include_directories(firmware_tests SYSTEM PRIVATE /usr/include)
    target_link_libraries(firmware_tests PRIVATE protocols PkgConfig::SIMAVR GTest::gtest GTest::gtest_main rig_compile_options)
    target_compile_definitions(firmware_tests PRIVATE RIG_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
      RIG_FIRMWARE_DIR="${CMAKE_BINARY_DIR}/rig/firmware")
    add_dependencies(firmware_tests firmware_table_controller firmware_imu_streamer)
    gtest_discover_tests(firmware_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
  else()
    message(WARNING "libsimavr (simavr.pc) not found: firmware_tests not built")
  endif()
endif()
