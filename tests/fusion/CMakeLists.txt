file(GLOB FUSION_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
probgrasp_add_test(NAME test_fusion
  SOURCES ${FUSION_TEST_SOURCES}
  DEPS probgrasp::fusion probgrasp::fusion_internals probgrasp::sensor probgrasp::core)
# The CLI tests of `fuse/replay --track` (cli_*.cpp), which run the probgrasp binary.
file(GLOB FUSION_CLI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli_*.cpp)
if(FUSION_CLI_TESTS AND TARGET probgrasp AND TARGET probgrasp_synth)
  probgrasp_add_test(NAME test_fusion_cli SOURCES ${FUSION_CLI_TESTS}
    DEPS probgrasp::fusion probgrasp::synth probgrasp::io probgrasp::core)
  target_compile_definitions(test_fusion_cli PRIVATE PROBGRASP_CLI="$<TARGET_FILE:probgrasp>")
  add_dependencies(test_fusion_cli probgrasp)
endif()
