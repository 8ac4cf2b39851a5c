# hikz: pure navigation algorithms. Samples in, estimates out; Eigen only, no I/O.
file(GLOB HIKZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(hikz STATIC ${HIKZ_SOURCES})
add_library(hikz::hikz ALIAS hikz)
target_include_directories(hikz PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hikz PUBLIC Eigen3::Eigen PRIVATE rig_compile_options)
rig_precompile_headers(hikz EIGEN)
# Products of the fixed-size 15x15 filter matrices go through Eigen's blocked GEMM (packing and
# cache blocking) unless rows + cols + depth is below this threshold; for these sizes the
# coefficient-based product is several times faster (measured: docs/performance.md). PUBLIC so that
# every translation unit sees the same definition.
target_compile_definitions(hikz PUBLIC EIGEN_GEMM_TO_COEFFBASED_THRESHOLD=48)
