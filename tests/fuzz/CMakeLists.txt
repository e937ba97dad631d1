# Declared sizes refused before allocating (issue 19 part 2) and the fuzzers' reproducers
# (fuzz/README.md): every reader of outside data, fed from files in tests/fuzz/.
file(GLOB FUZZ_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
probgrasp_add_test(NAME test_fuzz_regressions SOURCES ${FUZZ_TESTS}
  DEPS probgrasp::io probgrasp::fusion probgrasp::geometry probgrasp::robot probgrasp::stats probgrasp::calib
       probgrasp::sensor probgrasp::core yaml-cpp::yaml-cpp)
