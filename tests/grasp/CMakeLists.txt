# Grasp unit tests (test_*.cpp) and the CLI tests of `grasp` / `replay` (cli_*.cpp),
# which run the probgrasp binary.
file(GLOB GRASP_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
if(GRASP_TESTS)
  probgrasp_add_test(NAME test_grasp SOURCES ${GRASP_TESTS}
    DEPS probgrasp::grasp probgrasp_grasp_internal probgrasp::fusion probgrasp::stats probgrasp::robot
         probgrasp::geometry probgrasp::synth probgrasp::sensor probgrasp::io probgrasp::core)
  target_include_directories(test_grasp PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
endif()
file(GLOB GRASP_CLI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli_*.cpp)
if(GRASP_CLI_TESTS AND TARGET probgrasp)
  probgrasp_add_test(NAME test_grasp_cli SOURCES ${GRASP_CLI_TESTS} DEPS probgrasp::core)
  target_include_directories(test_grasp_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(test_grasp_cli PRIVATE PROBGRASP_CLI="$<TARGET_FILE:probgrasp>")
  add_dependencies(test_grasp_cli probgrasp)
endif()
