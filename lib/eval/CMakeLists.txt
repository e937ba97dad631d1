# lib/eval: reconstruction metrics (thesis 3.3.1, eq 56, Tables 4-5, Fig 28), the 1 cm
# object mask, result files, table rendering (target eval_metrics: no fusion / io
# dependency, so `probgrasp table` and the metric tests stand alone), and the evaluation
# pipeline over datasets (target eval: fusion + io + synth).
set(EVAL_PIPELINE_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/pipeline.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/scene_list.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/holdout.cpp)
file(GLOB EVAL_METRIC_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
list(REMOVE_ITEM EVAL_METRIC_SOURCES ${EVAL_PIPELINE_SOURCES})

probgrasp_add_module(NAME eval_metrics
  SOURCES ${EVAL_METRIC_SOURCES}
  PUBLIC_DEPS probgrasp::core nlohmann_json::nlohmann_json
  PRIVATE_DEPS nanoflann::nanoflann CGAL::CGAL fmt::fmt TBB::tbb)

set(EVAL_PRIVATE_DEPS yaml-cpp::yaml-cpp spdlog::spdlog probgrasp::io probgrasp::sensor)
# The synthetic scenes are optional at build time (lib/synth may not exist in a partial tree).
if(TARGET probgrasp_synth)
  list(APPEND EVAL_PRIVATE_DEPS probgrasp::synth)
endif()
probgrasp_add_module(NAME eval
  SOURCES ${EVAL_PIPELINE_SOURCES}
  PUBLIC_DEPS probgrasp::eval_metrics probgrasp::core probgrasp::fusion nlohmann_json::nlohmann_json
  PRIVATE_DEPS ${EVAL_PRIVATE_DEPS})
if(TARGET probgrasp_synth)
  target_compile_definitions(probgrasp_eval PRIVATE PROBGRASP_EVAL_HAS_SYNTH=1)
endif()
