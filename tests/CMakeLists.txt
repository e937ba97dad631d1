# One GoogleTest executable per module: tests/<module>/CMakeLists.txt.
find_package(GTest REQUIRED)
include(GoogleTest)
file(GLOB PROBGRASP_TEST_DIRS LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir IN LISTS PROBGRASP_TEST_DIRS)
  # tests/common (probgrasp_test_utils) is added by the top-level CMakeLists.txt, for benches too.
  if(NOT dir STREQUAL "common" AND IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${dir}
     AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
