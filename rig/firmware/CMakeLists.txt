# Arduino Uno firmwares (ATmega328P, 16 MHz) built with avr-gcc and the Debian Arduino core
# (packages gcc-avr, avr-libc, arduino-core-avr). The sketch folders also build unchanged with
# arduino-cli / the Arduino IDE (docs/firmware.md). Outputs:
#   ${CMAKE_BINARY_DIR}/rig/firmware/<name>.elf and <name>.hex
set(RIG_ARDUINO_ROOT "/usr/share/arduino/hardware/arduino/avr" CACHE PATH "Arduino AVR core (arduino-core-avr)")
set(AVR_MCU atmega328p)
set(AVR_F_CPU 16000000L)
set(FW_OUT ${CMAKE_CURRENT_BINARY_DIR})
set(FW_OBJ ${CMAKE_CURRENT_BINARY_DIR}/obj)

set(AVR_COMMON_FLAGS -mmcu=${AVR_MCU} -DF_CPU=${AVR_F_CPU} -DARDUINO=10819 -DARDUINO_AVR_UNO -DARDUINO_ARCH_AVR
    -Os -g -ffunction-sections -fdata-sections
    -I${RIG_ARDUINO_ROOT}/cores/arduino -I${RIG_ARDUINO_ROOT}/variants/standard)
# The Debian core needs DECIMAL_DIG for WString.cpp with this avr-gcc (DESIGN.md).
set(AVR_CXX_FLAGS -std=gnu++11 -fno-exceptions -fno-threadsafe-statics -DDECIMAL_DIG=17)
set(AVR_C_FLAGS -std=gnu11)
set(FW_WARNING_FLAGS -Wall -Wextra)
if(RIG_WARNINGS_AS_ERRORS)
  list(APPEND FW_WARNING_FLAGS -Werror)
endif()

# compile one source to an object; appends the object to the list named by OUT_LIST
function(rig_avr_compile SRC OBJ KIND WARN OUT_LIST)
  if(KIND STREQUAL "C")
    set(cmd ${AVR_GCC} ${AVR_COMMON_FLAGS} ${AVR_C_FLAGS})
  elseif(KIND STREQUAL "ASM")
    set(cmd ${AVR_GCC} ${AVR_COMMON_FLAGS} -x assembler-with-cpp)
  else()
    set(cmd ${AVR_GXX} ${AVR_COMMON_FLAGS} ${AVR_CXX_FLAGS} -x c++)
  endif()
  if(WARN)
    list(APPEND cmd ${FW_WARNING_FLAGS})
  endif()
  get_filename_component(dir ${OBJ} DIRECTORY)
  add_custom_command(OUTPUT ${OBJ}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${dir}
    COMMAND ${cmd} -MMD -MF ${OBJ}.d -c ${SRC} -o ${OBJ}
    DEPENDS ${SRC} DEPFILE ${OBJ}.d
    COMMENT "avr: ${SRC}" VERBATIM)
  set(${OUT_LIST} ${${OUT_LIST}} ${OBJ} PARENT_SCOPE)
endfunction()

# the Arduino core, once (third-party code: compiled without our warning flags)
file(GLOB CORE_C ${RIG_ARDUINO_ROOT}/cores/arduino/*.c)
file(GLOB CORE_CXX ${RIG_ARDUINO_ROOT}/cores/arduino/*.cpp)
file(GLOB CORE_S ${RIG_ARDUINO_ROOT}/cores/arduino/*.S)
set(core_objs "")
foreach(src ${CORE_C})
  get_filename_component(n ${src} NAME)
  rig_avr_compile(${src} ${FW_OBJ}/core/${n}.o C OFF core_objs)
endforeach()
foreach(src ${CORE_CXX})
  get_filename_component(n ${src} NAME)
  rig_avr_compile(${src} ${FW_OBJ}/core/${n}.o CXX OFF core_objs)
endforeach()
foreach(src ${CORE_S})
  get_filename_component(n ${src} NAME)
  rig_avr_compile(${src} ${FW_OBJ}/core/${n}.o ASM OFF core_objs)
endforeach()
set(FW_CORE_LIB ${FW_OBJ}/libarduino_core.a)
add_custom_command(OUTPUT ${FW_CORE_LIB}
  COMMAND ${CMAKE_COMMAND} -E rm -f ${FW_CORE_LIB}
  COMMAND ${AVR_AR} rcs ${FW_CORE_LIB} ${core_objs}
  DEPENDS ${core_objs} COMMENT "avr: Arduino core library" VERBATIM)

set(RIG_FIRMWARE_ELFS "" CACHE INTERNAL "")
function(rig_avr_sketch NAME)
  set(dir ${CMAKE_CURRENT_SOURCE_DIR}/${NAME})
  file(GLOB srcs CONFIGURE_DEPENDS ${dir}/*.ino ${dir}/*.cpp)
  set(objs "")
  foreach(src ${srcs})
    get_filename_component(n ${src} NAME)
    rig_avr_compile(${src} ${FW_OBJ}/${NAME}/${n}.o CXX ON objs)
  endforeach()
  set(elf ${FW_OUT}/${NAME}.elf)
  add_custom_command(OUTPUT ${elf} ${FW_OUT}/${NAME}.hex ${FW_OUT}/${NAME}.size.txt
    COMMAND ${AVR_GCC} -mmcu=${AVR_MCU} -Os -Wl,--gc-sections -o ${elf} ${objs} ${FW_CORE_LIB} -lm
    COMMAND ${AVR_OBJCOPY} -O ihex -R .eeprom ${elf} ${FW_OUT}/${NAME}.hex
    COMMAND ${AVR_SIZE} --mcu=${AVR_MCU} -C ${elf} > ${FW_OUT}/${NAME}.size.txt
    COMMAND ${AVR_SIZE} ${elf}
    DEPENDS ${objs} ${FW_CORE_LIB} COMMENT "avr: link ${NAME}.elf" VERBATIM)
  add_custom_target(firmware_${NAME} ALL DEPENDS ${elf})
endfunction()

rig_avr_sketch(table_controller)
rig_avr_sketch(imu_streamer)
add_custom_target(firmware DEPENDS firmware_table_controller firmware_imu_streamer)
