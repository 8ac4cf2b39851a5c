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
    # The serial link tests run a Boost.Asio io_context: see rig/CMakeLists.txt.
    set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/rig/serial_link_test.cpp PROPERTIES COMPILE_OPTIONS "-Wno-null-dereference")
    gtest_discover_tests(${suite}_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
  endif()
endforeach()
