# hikz: pure navigation algorithms. Samples in, estimates out; Eigen only, no I/O.
file(GLOB HIKZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(hikz STATIC ${HIKZ_SOURCES})
add_library(hikz::hikz ALIAS hikz)
target_include_directories(hikz PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hikz PUBLIC Eigen3::Eigen PRIVATE rig_compile_options)
