# rig: everything with I/O, time and hardware, and the `rig` command.
file(GLOB_RECURSE RIG_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# Anchored at this folder: a checkout path containing "/firmware/" or "/emulator/" must not
# empty the library.
list(FILTER RIG_SOURCES EXCLUDE REGEX "^${CMAKE_CURRENT_SOURCE_DIR}/(main\\.cpp|firmware/|emulator/)")
add_library(riglib STATIC ${RIG_SOURCES})
add_library(hikz::rig ALIAS riglib)
target_include_directories(riglib PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(riglib PUBLIC RIG_VERSION="${PROJECT_VERSION}")
target_link_libraries(riglib
  PUBLIC hikz protocols yaml-cpp nlohmann_json::nlohmann_json fmt::fmt Boost::boost
         SQLite::SQLite3 PkgConfig::SERIALPORT Threads::Threads CLI11::CLI11
  PRIVATE rig_compile_options)
rig_precompile_headers(riglib RIG)

add_executable(rig_cli main.cpp)
set_target_properties(rig_cli PROPERTIES OUTPUT_NAME rig)
target_link_libraries(rig_cli PRIVATE riglib CLI11::CLI11 rig_compile_options)

# Embed the WMM coefficients (2015v2, 2020, 2025: 2015.0-2030.0) so that the binary carries its
# geomagnetic models; env::magnetic_model_at picks the one valid at a site's date.
rig_generate_embedded_wmm(${CMAKE_CURRENT_BINARY_DIR}/embedded_wmm.cpp)
target_sources(riglib PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/embedded_wmm.cpp)

# Boost.Asio's scheduler (op_queue in scheduler.ipp), inlined at -O2, trips GCC 12's
# -Wnull-dereference: a false positive inside the library. The files that instantiate the
# io_context are built without that one warning.
file(GLOB RIG_ASIO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/serial/*.cpp)
set_source_files_properties(${RIG_ASIO_SOURCES} PROPERTIES COMPILE_OPTIONS "-Wno-null-dereference")
# The firmware emulator needs simavr (Debian: libsimavr-dev, libelf-dev); without it the rest
# of the project builds as before.
pkg_check_modules(SIMAVR IMPORTED_TARGET simavr)
pkg_check_modules(LIBELF IMPORTED_TARGET libelf)
if(SIMAVR_FOUND AND LIBELF_FOUND)
  add_subdirectory(emulator)
else()
  message(STATUS "simavr not found: rig-firmware-sim and emulator_tests are not built")
endif()
