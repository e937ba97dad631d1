# Frame-to-model tracking on the synthetic hand-held path (issue 18): ATE / RPE and time per frame.
if(NOT TARGET benchmark::benchmark)
  find_package(benchmark REQUIRED)
endif()
if(TARGET probgrasp_synth)
  probgrasp_add_bench(NAME bench_tracking
    SOURCES bench_tracking.cpp
    DEPS probgrasp::fusion probgrasp::synth probgrasp::io probgrasp::sensor probgrasp::core)
  target_compile_definitions(bench_tracking PRIVATE PROBGRASP_BENCH_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
endif()
