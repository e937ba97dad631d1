# Hostile input against the CLI contract (issue 19 item 3): the rows of cases.txt run the
# built binary; each row names the exit code, the text the message must contain and the
# files that must not exist afterwards. One CTest test per row.
if(TARGET probgrasp AND TARGET probgrasp_fusion)
  probgrasp_add_test(NAME test_cli_hostile SOURCES test_cli_hostile.cpp test_cli_contract.cpp DEPS probgrasp::fusion probgrasp::core)
  target_compile_definitions(test_cli_hostile PRIVATE PROBGRASP_CLI="$<TARGET_FILE:probgrasp>"
    PROBGRASP_HOSTILE_CASES="${CMAKE_CURRENT_SOURCE_DIR}/cases.txt")
  add_dependencies(test_cli_hostile probgrasp)
  # The table is read when the tests are listed (after each link): a changed table relinks.
  set_source_files_properties(test_cli_hostile.cpp PROPERTIES OBJECT_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cases.txt)
endif()
