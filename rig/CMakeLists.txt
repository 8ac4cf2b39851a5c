# rig: everything with I/O, time and hardware, and the `rig` command.
file(GLOB_RECURSE RIG_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# not main.cpp (the `rig` command) and nothing under rig/firmware/ (AVR code); matched on the
# path below this folder, so a checkout whose own path contains "firmware" still builds
list(REMOVE_ITEM RIG_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
foreach(source IN LISTS RIG_SOURCES)
  file(RELATIVE_PATH relative ${CMAKE_CURRENT_SOURCE_DIR} ${source})
  if(relative MATCHES "^firmware/")
    list(REMOVE_ITEM RIG_SOURCES ${source})
  endif()
endforeach()
add_library(riglib STATIC ${RIG_SOURCES})
add_library(hikz::rig ALIAS riglib)
target_include_directories(riglib PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(riglib PUBLIC RIG_VERSION="${PROJECT_VERSION}")
target_link_libraries(riglib
  PUBLIC hikz protocols yaml-cpp nlohmann_json::nlohmann_json fmt::fmt Boost::boost
         SQLite::SQLite3 PkgConfig::SERIALPORT Threads::Threads CLI11::CLI11
  PRIVATE rig_compile_options)

add_executable(rig_cli main.cpp)
set_target_properties(rig_cli PROPERTIES OUTPUT_NAME rig)
target_link_libraries(rig_cli PRIVATE riglib CLI11::CLI11 rig_compile_options)

# Embed the WMM coefficients so that the binary carries its geomagnetic model.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/data/WMM2025.COF RIG_WMM_TEXT)
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/env/embedded_wmm.cpp.in
               ${CMAKE_CURRENT_BINARY_DIR}/embedded_wmm.cpp @ONLY)
target_sources(riglib PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/embedded_wmm.cpp)
