# probgrasp: probabilistic TSDF fusion and assistive 6-DOF grasping (C++17).
cmake_minimum_required(VERSION 3.22)
# C is enabled on purpose: PCL pulls VTK 9.1 whose CMake files need MPI::MPI_C.
project(probgrasp VERSION 0.1.0 LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(PROBGRASP_BUILD_TESTS "Build the GoogleTest suite" ON)
option(PROBGRASP_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(PROBGRASP_WITH_OPEN3D "Build the Open3D 0.16 peer fusion variant" ON)
option(PROBGRASP_WITH_ROSBAG "Read ROS bag v2 / RealSense recordings (rosbag_storage)" ON)
option(PROBGRASP_SANITIZE "AddressSanitizer + UndefinedBehaviorSanitizer build" OFF)
option(PROBGRASP_FUZZ "libFuzzer harnesses in fuzz/ (clang; libraries built with ASan + UBSan): tools/fuzz.sh" OFF)
# The Python module (tools/python): ON by default when pybind11 and Debian's /usr/bin/python3
# (with its headers) are found; the first python3 on PATH may not be Debian's.
if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Debian's python3 (numpy, matplotlib, pytest)")
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
if(Python3_FOUND)
  find_package(pybind11 2.6 CONFIG QUIET)
endif()
# Not with the sanitizers: an ASan-linked module cannot load into an uninstrumented python3.
if(Python3_FOUND AND pybind11_FOUND AND Python3_EXECUTABLE STREQUAL "/usr/bin/python3" AND NOT PROBGRASP_SANITIZE)
  set(PROBGRASP_PYTHON_DEFAULT ON)
else()
  set(PROBGRASP_PYTHON_DEFAULT OFF)
endif()
option(PROBGRASP_PYTHON "Build the probgrasp Python module (pybind11, tools/python)" ${PROBGRASP_PYTHON_DEFAULT})
option(PROBGRASP_CLANG_TIDY "Run clang-tidy (.clang-tidy) on every C++ translation unit while building" OFF)
if(PROBGRASP_CLANG_TIDY)
  find_program(PROBGRASP_CLANG_TIDY_EXE NAMES clang-tidy clang-tidy-14 clang-tidy-15 REQUIRED)
  set(CMAKE_CXX_CLANG_TIDY ${PROBGRASP_CLANG_TIDY_EXE})
endif()
# Where `cmake --install` puts the data features read (datasets/ycb), below the prefix.
set(PROBGRASP_INSTALL_DATASETS "share/probgrasp/datasets")

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(ProbgraspWarnings)
include(ProbgraspDependencies)
include(ProbgraspModule)

if(PROBGRASP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  # Installed sanitized static libraries need the runtimes in a downstream link too:
  # every module links probgrasp_warnings, so its interface carries the flag to consumers.
  target_link_options(probgrasp_warnings INTERFACE -fsanitize=address,undefined)
endif()

if(PROBGRASP_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "PROBGRASP_FUZZ needs clang (CXX=clang++-15): libFuzzer is part of LLVM")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

configure_file(cmake/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/probgrasp/version.hpp @ONLY)

# One folder and target per capability; order does not matter for linking.
set(PROBGRASP_MODULES core geometry sensor io synth fusion eval stats robot control grasp explore calib sim report)
foreach(module IN LISTS PROBGRASP_MODULES)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/lib/${module}/CMakeLists.txt)
    add_subdirectory(lib/${module})
  endif()
endforeach()

add_subdirectory(tools)
if(PROBGRASP_FUZZ)
  add_subdirectory(fuzz)
endif()

# probgrasp_test_utils: the helpers that tests and benches share (tests/common).
if(PROBGRASP_BUILD_TESTS OR PROBGRASP_BUILD_BENCH)
  add_subdirectory(tests/common)
endif()
if(PROBGRASP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PROBGRASP_PYTHON)
  if(NOT pybind11_FOUND)
    message(FATAL_ERROR "PROBGRASP_PYTHON=ON needs pybind11 (Debian: pybind11-dev python3-dev)")
  endif()
  add_subdirectory(tools/python)
endif()
if(PROBGRASP_BUILD_BENCH)
  add_subdirectory(bench)
endif()

include(ProbgraspInstall)
