# test_eval: metrics, mask, results, tables (no fusion needed).
# test_eval_pipeline: the 3.3.1 protocol end to end on a small ROBI-layout fixture.
set(EVAL_PIPELINE_TEST_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_pipeline.cpp)
set(EVAL_HOLDOUT_TEST_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_holdout.cpp)
file(GLOB EVAL_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
list(REMOVE_ITEM EVAL_TEST_SOURCES ${EVAL_PIPELINE_TEST_SOURCES} ${EVAL_HOLDOUT_TEST_SOURCES})
probgrasp_add_test(NAME test_eval
  SOURCES ${EVAL_TEST_SOURCES}
  DEPS probgrasp::eval_metrics probgrasp::core)
if(EXISTS ${EVAL_PIPELINE_TEST_SOURCES})
  probgrasp_add_test(NAME test_eval_pipeline
    SOURCES ${EVAL_PIPELINE_TEST_SOURCES}
    DEPS probgrasp::eval probgrasp::io probgrasp::fusion probgrasp::geometry probgrasp::core)
endif()

# test_eval_holdout: eval --holdout in the library on an analytic noise-free scene.
probgrasp_add_test(NAME test_eval_holdout
  SOURCES ${EVAL_HOLDOUT_TEST_SOURCES}
  DEPS probgrasp::eval probgrasp::fusion probgrasp::core)
# test_eval_holdout_cli: eval --holdout, its shards + merge and raycast --spec/--frame through
# the built binary, on dir: datasets the test writes.
if(TARGET probgrasp)
  probgrasp_add_test(NAME test_eval_holdout_cli
    SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/cli_holdout.cpp
    DEPS probgrasp::io probgrasp::core)
  target_compile_definitions(test_eval_holdout_cli PRIVATE PROBGRASP_CLI="$<TARGET_FILE:probgrasp>")
  add_dependencies(test_eval_holdout_cli probgrasp)
endif()
