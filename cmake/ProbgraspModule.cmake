# probgrasp_add_module(NAME name SOURCES ... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
# Creates the library target probgrasp_<name> (alias probgrasp::<name>) from lib/<name>/,
# with lib/<name>/include as its public include directory.
set(PROBGRASP_EXPORTED_TARGETS "" CACHE INTERNAL "")
function(probgrasp_add_module)
  cmake_parse_arguments(M "" "NAME" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  set(target probgrasp_${M_NAME})
  if(M_SOURCES)
    add_library(${target} STATIC ${M_SOURCES})
    target_include_directories(${target} PUBLIC
      $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
      $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>
      $<INSTALL_INTERFACE:include>)
    target_link_libraries(${target} PUBLIC ${M_PUBLIC_DEPS} PRIVATE ${M_PRIVATE_DEPS} probgrasp_warnings)
  else()
    add_library(${target} INTERFACE)
    target_include_directories(${target} INTERFACE
      $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
      $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>
      $<INSTALL_INTERFACE:include>)
    target_link_libraries(${target} INTERFACE ${M_PUBLIC_DEPS})
  endif()
  add_library(probgrasp::${M_NAME} ALIAS ${target})
  # For tests and benches only (not installed): the module's private headers in src/, so
  # that they include them by name instead of by a relative path into lib/<name>/src.
  add_library(${target}_internals INTERFACE)
  target_include_directories(${target}_internals INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(${target}_internals INTERFACE ${target})
  add_library(probgrasp::${M_NAME}_internals ALIAS ${target}_internals)
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${M_NAME})
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION include)
  set(PROBGRASP_EXPORTED_TARGETS ${PROBGRASP_EXPORTED_TARGETS} ${target} CACHE INTERNAL "")
endfunction()

# probgrasp_add_test(NAME test_x SOURCES ... DEPS ...): one GoogleTest executable, its
# tests discovered by CTest. The source dir reaches tests as a compile definition: the
# data they read is in the repository (datasets/, tests/data/) and a missing file fails.
function(probgrasp_add_test)
  cmake_parse_arguments(T "" "NAME" "SOURCES;DEPS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_DEPS} probgrasp_test_utils GTest::gtest GTest::gtest_main probgrasp_warnings)
  target_compile_definitions(${T_NAME} PRIVATE
    PROBGRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    PROBGRASP_TEST_TMP="${PROJECT_BINARY_DIR}/test-tmp")
  gtest_discover_tests(${T_NAME} DISCOVERY_TIMEOUT 120 WORKING_DIRECTORY ${PROJECT_BINARY_DIR}
    PROPERTIES ENVIRONMENT "PROBGRASP_CACHE_DIR=${PROJECT_BINARY_DIR}/test-cache")
endfunction()

# probgrasp_add_bench(NAME bench_x SOURCES ... DEPS ...)
function(probgrasp_add_bench)
  cmake_parse_arguments(B "" "NAME" "SOURCES;DEPS" ${ARGN})
  add_executable(${B_NAME} ${B_SOURCES})
  target_link_libraries(${B_NAME} PRIVATE ${B_DEPS} benchmark::benchmark probgrasp_warnings)
  target_compile_definitions(${B_NAME} PRIVATE PROBGRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endfunction()
