if(NOT TARGET benchmark::benchmark)
  find_package(benchmark REQUIRED)
endif()
file(GLOB GRASP_BENCHES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
if(GRASP_BENCHES)
  probgrasp_add_bench(NAME bench_grasp SOURCES ${GRASP_BENCHES}
    DEPS probgrasp::grasp probgrasp_grasp_internal probgrasp::fusion probgrasp::stats probgrasp::robot probgrasp::geometry
         probgrasp::sensor probgrasp::io probgrasp::core probgrasp_test_utils)
endif()
