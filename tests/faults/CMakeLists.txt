# Faults during runs (issue 19 part 4): interrupts, unwritable outputs, a full disk, and
# outputs committed together. Runs the built binary, so only with the CLI in the build.
if(TARGET probgrasp)
  probgrasp_add_test(NAME test_faults_cli SOURCES test_faults_cli.cpp DEPS probgrasp::core nlohmann_json::nlohmann_json)
  target_compile_definitions(test_faults_cli PRIVATE PROBGRASP_CLI="$<TARGET_FILE:probgrasp>")
  add_dependencies(test_faults_cli probgrasp)
endif()
