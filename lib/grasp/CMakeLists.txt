# lib/grasp: contacts, force-closure pairs, gripper model, pose resolution, the grasp
# planner and its baselines (thesis 5.1-5.3, 2.1.6, 2.2.6).
file(GLOB GRASP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
probgrasp_add_module(NAME grasp
  SOURCES ${GRASP_SOURCES}
  PUBLIC_DEPS probgrasp::core probgrasp::fusion probgrasp::stats probgrasp::robot Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE_DEPS yaml-cpp::yaml-cpp TBB::tbb VTK::CommonDataModel pcl_common pcl_sample_consensus pcl_segmentation)
target_include_directories(probgrasp_grasp PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# The grasp module's private headers for its own tests and benches (the pose resolution's
# tuning switches, IncrementalSort): a target instead of relative includes into src/; not
# installed or exported.
add_library(probgrasp_grasp_internal INTERFACE)
target_include_directories(probgrasp_grasp_internal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(probgrasp_grasp_internal INTERFACE probgrasp::grasp)
