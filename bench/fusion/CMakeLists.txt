# Google Benchmark is not found by cmake/ProbgraspDependencies.cmake: find it here.
if(NOT TARGET benchmark::benchmark)
  find_package(benchmark REQUIRED)
endif()
probgrasp_add_bench(NAME bench_fusion
  SOURCES bench_fusion.cpp
  DEPS probgrasp::fusion probgrasp::sensor probgrasp::core)
# Ray casting on the embedded synth:bin dataset (needs the io and synth modules).
probgrasp_add_bench(NAME bench_raycast_synth
  SOURCES bench_raycast_synth.cpp
  DEPS probgrasp::fusion probgrasp::synth probgrasp::io probgrasp::sensor probgrasp::core)
