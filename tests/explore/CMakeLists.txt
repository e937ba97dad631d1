# Explore unit tests (test_*.cpp) and the CLI tests of `nbv` (cli_*.cpp), which run the
# probgrasp binary.
file(GLOB EXPLORE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
if(EXPLORE_TESTS)
  probgrasp_add_test(NAME test_explore SOURCES ${EXPLORE_TESTS}
    DEPS probgrasp::explore probgrasp::fusion probgrasp::robot probgrasp::io probgrasp::core yaml-cpp::yaml-cpp)
  target_include_directories(test_explore PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
endif()
file(GLOB EXPLORE_CLI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli_*.cpp)
if(EXPLORE_CLI_TESTS AND TARGET probgrasp)
  probgrasp_add_test(NAME test_explore_cli SOURCES ${EXPLORE_CLI_TESTS} DEPS probgrasp::core)
  target_include_directories(test_explore_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(test_explore_cli PRIVATE PROBGRASP_CLI="$<TARGET_FILE:probgrasp>")
  add_dependencies(test_explore_cli probgrasp)
endif()
