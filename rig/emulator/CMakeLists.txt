# The firmware emulator (simavr): its AVR layer `avr_sim`, its library `emulator` and the
# rig-firmware-sim process. Built only when libsimavr is there; riglib never links it.

# avr_sim: one emulated ATmega328P (avr_device) and the frames it sends through the protocol
# codecs (uart_frames). No rig code: the firmware tests use it as the emulator does.
set(AVR_SIM_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/avr_device.cpp ${CMAKE_CURRENT_SOURCE_DIR}/uart_frames.cpp)
add_library(avr_sim STATIC ${AVR_SIM_SOURCES})
add_library(hikz::avr_sim ALIAS avr_sim)
target_include_directories(avr_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(avr_sim PUBLIC protocols PkgConfig::SIMAVR PkgConfig::LIBELF PRIVATE rig_compile_options)

file(GLOB EMULATOR_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER EMULATOR_SOURCES EXCLUDE REGEX "/main\\.cpp$")
list(REMOVE_ITEM EMULATOR_SOURCES ${AVR_SIM_SOURCES})
add_library(emulator STATIC ${EMULATOR_SOURCES})
add_library(hikz::emulator ALIAS emulator)
target_link_libraries(emulator PUBLIC avr_sim riglib util PRIVATE rig_compile_options)
rig_precompile_headers(emulator RIG)

add_executable(rig_firmware_sim main.cpp)
set_target_properties(rig_firmware_sim PROPERTIES OUTPUT_NAME rig-firmware-sim)
target_link_libraries(rig_firmware_sim PRIVATE emulator CLI11::CLI11 rig_compile_options)
