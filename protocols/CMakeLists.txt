# protocols: pure wire codecs (bytes in, messages out). No I/O.
file(GLOB PROTOCOLS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(protocols STATIC ${PROTOCOLS_SOURCES})
add_library(hikz::protocols ALIAS protocols)
target_include_directories(protocols PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(protocols PRIVATE rig_compile_options)
