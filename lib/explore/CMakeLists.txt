# lib/explore: view candidates, visible-voxel ray casting, information gain, utility and
# the next best view (thesis 4.3).
file(GLOB EXPLORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
probgrasp_add_module(NAME explore
  SOURCES ${EXPLORE_SOURCES}
  PUBLIC_DEPS probgrasp::core probgrasp::fusion probgrasp::robot Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE_DEPS TBB::tbb)
target_include_directories(probgrasp_explore PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
