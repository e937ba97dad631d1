probgrasp_add_test(NAME test_io
  SOURCES test_dataset_spec.cpp test_depth_png.cpp test_robi.cpp test_robi_bad_input.cpp test_directory.cpp
          test_3dmatch_tum.cpp test_yaml_json.cpp
  DEPS probgrasp::io probgrasp::geometry ${OpenCV_LIBS})

# The CLI contract on the fixture: runs the built binary (kept in its own executable so
# test_io builds without the whole CLI).
if(TARGET probgrasp)
  probgrasp_add_test(NAME test_io_cli SOURCES test_cli_dataset.cpp DEPS probgrasp::core)
  target_compile_definitions(test_io_cli PRIVATE PROBGRASP_CLI="$<TARGET_FILE:probgrasp>")
  add_dependencies(test_io_cli probgrasp)
  if(TARGET probgrasp_synth)
    target_compile_definitions(test_io_cli PRIVATE PROBGRASP_TEST_SYNTH=1)
  endif()
endif()
