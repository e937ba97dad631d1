# The whole tree follows .clang-format; CI runs this with the rest of the suite.
add_test(NAME format.ClangFormat COMMAND bash ${PROJECT_SOURCE_DIR}/tools/check-format.sh)
set_tests_properties(format.ClangFormat PROPERTIES LABELS format)
