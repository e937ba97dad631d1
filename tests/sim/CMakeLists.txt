# Sim unit tests (test_*.cpp) and the CLI tests of `sim` / `table --kind sim` (cli_*.cpp).
file(GLOB SIM_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
probgrasp_add_test(NAME test_sim SOURCES ${SIM_TESTS}
  DEPS probgrasp::sim probgrasp::explore probgrasp::eval_metrics probgrasp::grasp probgrasp::geometry probgrasp::fusion probgrasp::sensor
       probgrasp::synth probgrasp::io probgrasp::core)
file(GLOB SIM_CLI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli_*.cpp)
if(SIM_CLI_TESTS AND TARGET probgrasp)
  probgrasp_add_test(NAME test_sim_cli SOURCES ${SIM_CLI_TESTS} DEPS probgrasp::core)
  target_compile_definitions(test_sim_cli PRIVATE PROBGRASP_CLI="$<TARGET_FILE:probgrasp>")
  add_dependencies(test_sim_cli probgrasp)
endif()
