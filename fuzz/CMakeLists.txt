# libFuzzer harnesses for every reader of outside data (issue 19 part 2; fuzz/README.md).
# Only with -DPROBGRASP_FUZZ=ON and clang (Debian: clang-15 + libfuzzer-15-dev): the top
# CMakeLists then builds every library with -fsanitize=fuzzer-no-link,address,undefined.
set(PROBGRASP_FUZZ_HARNESSES
  depth_png=probgrasp::io
  dataset_spec=probgrasp::io
  robi=probgrasp::io
  pose_files=probgrasp::io
  bag=probgrasp::io
  volume_pgv=probgrasp::fusion
  mesh=probgrasp::geometry
  collision_map=probgrasp::robot
  fc_lut=probgrasp::stats
  handeye_files=probgrasp::calib
  montecarlo_yaml=probgrasp::stats
  dir_flavours=probgrasp::io
  config_yaml=probgrasp::robot,probgrasp::sensor)
foreach(entry IN LISTS PROBGRASP_FUZZ_HARNESSES)
  string(REPLACE "=" ";" parts ${entry})
  list(GET parts 0 name)
  list(GET parts 1 libs)
  string(REPLACE "," ";" libs ${libs})
  set(missing "")
  foreach(lib IN LISTS libs)
    if(NOT TARGET ${lib})
      set(missing ${lib})
    endif()
  endforeach()
  if(missing)
    message(STATUS "fuzz_${name}: ${missing} is not built, harness left out")
    continue()
  endif()
  add_executable(fuzz_${name} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE ${libs} probgrasp::core yaml-cpp::yaml-cpp)
  target_compile_definitions(fuzz_${name} PRIVATE PROBGRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  set_target_properties(fuzz_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
endforeach()

# The bag harness keeps one rosbag::Bag alive (fuzz_bag.cpp says why), so it sees rosbag itself.
if(TARGET fuzz_bag)
  target_include_directories(fuzz_bag SYSTEM PRIVATE ${rosbag_storage_INCLUDE_DIRS})
  target_link_libraries(fuzz_bag PRIVATE ${rosbag_storage_LIBRARIES})
endif()
