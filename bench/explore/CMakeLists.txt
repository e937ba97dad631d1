if(NOT TARGET benchmark::benchmark)
  find_package(benchmark REQUIRED)
endif()
file(GLOB EXPLORE_BENCHES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
if(EXPLORE_BENCHES)
  probgrasp_add_bench(NAME bench_explore SOURCES ${EXPLORE_BENCHES}
    DEPS probgrasp::explore probgrasp::fusion probgrasp::synth probgrasp::io probgrasp::sensor probgrasp::core probgrasp_test_utils)
endif()
