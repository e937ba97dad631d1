# bag: reader tests; fixtures are written with rosbag_storage's own writer.
if(PROBGRASP_WITH_ROSBAG AND TARGET probgrasp_io)
  file(GLOB BAG_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
  probgrasp_add_test(NAME test_bag SOURCES ${BAG_TESTS} DEPS probgrasp::io probgrasp::core
    ${rosbag_storage_LIBRARIES} ${roslz4_LIBRARIES} ${PROBGRASP_ROSTIME} ${PROBGRASP_ROSCPP_SERIALIZATION} ${PROBGRASP_CPP_COMMON})
  target_include_directories(test_bag SYSTEM PRIVATE ${rosbag_storage_INCLUDE_DIRS} ${sensor_msgs_INCLUDE_DIRS} ${roslz4_INCLUDE_DIRS})
endif()

# The CLI's joint-angle pose resolver (tools/probgrasp/dataset_kinds.cpp) end to end: runs
# the built binary, so it is its own executable and needs lib/robot for the expected poses.
if(PROBGRASP_WITH_ROSBAG AND TARGET probgrasp AND TARGET probgrasp_robot)
  probgrasp_add_test(NAME test_bag_cli SOURCES cli_joint_poses.cpp cli_bag_presets.cpp DEPS probgrasp::robot probgrasp::core
    ${rosbag_storage_LIBRARIES} ${roslz4_LIBRARIES} ${PROBGRASP_ROSTIME} ${PROBGRASP_ROSCPP_SERIALIZATION} ${PROBGRASP_CPP_COMMON})
  target_include_directories(test_bag_cli SYSTEM PRIVATE ${rosbag_storage_INCLUDE_DIRS} ${sensor_msgs_INCLUDE_DIRS} ${roslz4_INCLUDE_DIRS})
  target_compile_definitions(test_bag_cli PRIVATE PROBGRASP_CLI="$<TARGET_FILE:probgrasp>")
  add_dependencies(test_bag_cli probgrasp)
endif()
