# lib/io: dataset specs, readers and writers. src/bag_*.cpp (RealSense / ROS bag v2) only
# build with PROBGRASP_WITH_ROSBAG.
file(GLOB IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
file(GLOB IO_BAG_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/bag_*.cpp)
if(IO_BAG_SOURCES)
  list(REMOVE_ITEM IO_SOURCES ${IO_BAG_SOURCES})
endif()
set(IO_PRIVATE_DEPS ${OpenCV_LIBS} probgrasp::geometry PkgConfig::LIBZIP)
if(PROBGRASP_WITH_ROSBAG AND IO_BAG_SOURCES)
  list(APPEND IO_SOURCES ${IO_BAG_SOURCES})
endif()
probgrasp_add_module(NAME io
  SOURCES ${IO_SOURCES}
  PUBLIC_DEPS probgrasp::core yaml-cpp::yaml-cpp nlohmann_json::nlohmann_json
  PRIVATE_DEPS ${IO_PRIVATE_DEPS})
if(PROBGRASP_WITH_ROSBAG AND IO_BAG_SOURCES)
  target_include_directories(probgrasp_io SYSTEM PRIVATE ${rosbag_storage_INCLUDE_DIRS} ${sensor_msgs_INCLUDE_DIRS} ${roslz4_INCLUDE_DIRS})
  target_link_libraries(probgrasp_io PRIVATE ${rosbag_storage_LIBRARIES} ${roslz4_LIBRARIES}
    ${PROBGRASP_ROSTIME} ${PROBGRASP_ROSCPP_SERIALIZATION} ${PROBGRASP_CPP_COMMON})
  target_compile_definitions(probgrasp_io PUBLIC PROBGRASP_HAS_ROSBAG=1)
endif()
