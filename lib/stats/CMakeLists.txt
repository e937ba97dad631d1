file(GLOB STATS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
probgrasp_add_module(NAME stats
  SOURCES ${STATS_SOURCES}
  PUBLIC_DEPS probgrasp::core probgrasp::fusion probgrasp::sensor Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE_DEPS yaml-cpp::yaml-cpp)
# No FMA contraction: the scalar, SSE2 and AVX2 paths of the hot loops (stats_kernels*.cpp,
# core/cpu_dispatch) and every compiler then round identically: the same bytes on every machine.
target_compile_options(probgrasp_stats PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-ffp-contract=off>)
