# probgrasp_test_utils: headers shared by the tests (every probgrasp_add_test links it) and
# the benches (link it by name). Include them by name: "repo_data.hpp", "cli_run.hpp",
# "simulation_fusion.hpp", "planner_test_scenes.hpp", "grasp_test_volumes.hpp". Not installed.
add_library(probgrasp_test_utils INTERFACE)
target_include_directories(probgrasp_test_utils INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(probgrasp_test_utils INTERFACE probgrasp::core)
