if(NOT TARGET benchmark::benchmark)
  find_package(benchmark REQUIRED)
endif()
probgrasp_add_bench(NAME bench_sensor SOURCES bench_depth_noise.cpp
  DEPS probgrasp::sim probgrasp::synth probgrasp::sensor probgrasp::geometry probgrasp::core)
