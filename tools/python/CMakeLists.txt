# The `probgrasp` Python module (pybind11): the libraries' datasets, fusion, grasps and robot
# with NumPy arrays, for Debian's /usr/bin/python3. Built when PROBGRASP_PYTHON is ON (the
# top CMakeLists turns it on when pybind11 and /usr/bin/python3 are found).
file(GLOB PROBGRASP_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# The CLI's option resolution (fuse_options.hpp, grasp_options.hpp), dataset-kind
# registration and config lookup are compiled in as they are, so a Python call resolves its
# parameters exactly as the matching subcommand does (no second copy of that logic).
pybind11_add_module(probgrasp_python MODULE
  ${PROBGRASP_PYTHON_SOURCES}
  ${PROJECT_SOURCE_DIR}/tools/probgrasp/cli_common.cpp
  ${PROJECT_SOURCE_DIR}/tools/probgrasp/dataset_kinds.cpp)
target_include_directories(probgrasp_python PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/tools/probgrasp)
set(PROBGRASP_PYTHON_LIBS "")
foreach(module IN LISTS PROBGRASP_MODULES)
  if(TARGET probgrasp_${module})
    list(APPEND PROBGRASP_PYTHON_LIBS probgrasp_${module})
    string(TOUPPER ${module} MODULE_UPPER)
    target_compile_definitions(probgrasp_python PRIVATE PROBGRASP_HAS_${MODULE_UPPER}=1)
  endif()
endforeach()
target_link_libraries(probgrasp_python PRIVATE ${PROBGRASP_PYTHON_LIBS} CLI11::CLI11 yaml-cpp::yaml-cpp
  spdlog::spdlog probgrasp_warnings)
set_target_properties(probgrasp_python PROPERTIES
  OUTPUT_NAME probgrasp
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)

# Relative to the prefix; Debian's python3 reads /usr/lib/python3/dist-packages and
# /usr/local/lib/python3/dist-packages.
set(PROBGRASP_PYTHON_INSTALL_DIR "lib/python3/dist-packages" CACHE STRING "Where cmake --install puts the probgrasp module")
install(TARGETS probgrasp_python LIBRARY DESTINATION ${PROBGRASP_PYTHON_INSTALL_DIR})

if(PROBGRASP_BUILD_TESTS)
  # The pytest suite: bindings against the CLI, the examples. `-p no:cacheprovider` keeps
  # the source tree clean; the conftest fails the run when fewer tests than expected are
  # collected (pytest's exit 5, "no tests collected", is a CTest failure as well).
  add_test(NAME python.pytest
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests
    WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
  set_tests_properties(python.pytest PROPERTIES TIMEOUT 900 ENVIRONMENT
    "PYTHONPATH=${PROJECT_BINARY_DIR}/python;PROBGRASP_PYTEST_MIN_TESTS=30;PROBGRASP_CLI=$<TARGET_FILE:probgrasp>;PROBGRASP_TEST_TMP=${PROJECT_BINARY_DIR}/test-tmp/python;PROBGRASP_CACHE_DIR=${PROJECT_BINARY_DIR}/test-cache;MPLBACKEND=Agg")
endif()
