# bench/CMakeLists.txt does not find Google Benchmark (yet); find it here if needed.
if(NOT TARGET benchmark::benchmark)
  find_package(benchmark REQUIRED)
endif()
probgrasp_add_bench(NAME bench_renderer SOURCES bench_renderer.cpp DEPS probgrasp::geometry)
# Digests of every render output (bench scene and synth:bin), to check bit-identity.
probgrasp_add_bench(NAME render_digest SOURCES render_digest.cpp DEPS probgrasp::geometry probgrasp::synth)
