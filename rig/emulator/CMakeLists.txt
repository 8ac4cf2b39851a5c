# The firmware emulator (simavr): its library `emulator` and the rig-firmware-sim process.
# Built only when libsimavr is there; riglib never links it.
file(GLOB EMULATOR_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER EMULATOR_SOURCES EXCLUDE REGEX "/main\\.cpp$")
add_library(emulator STATIC ${EMULATOR_SOURCES})
add_library(hikz::emulator ALIAS emulator)
target_link_libraries(emulator PUBLIC riglib PkgConfig::SIMAVR PkgConfig::LIBELF util PRIVATE rig_compile_options)
rig_precompile_headers(emulator RIG)

add_executable(rig_firmware_sim main.cpp)
set_target_properties(rig_firmware_sim PROPERTIES OUTPUT_NAME rig-firmware-sim)
target_link_libraries(rig_firmware_sim PRIVATE emulator CLI11::CLI11 rig_compile_options)
