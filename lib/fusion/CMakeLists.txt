# lib/fusion: volume, integrators, extraction, ray casting, volume files (thesis ch. 3).
file(GLOB FUSION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
probgrasp_add_module(NAME fusion
  SOURCES ${FUSION_SOURCES}
  PUBLIC_DEPS probgrasp::core probgrasp::sensor
  PRIVATE_DEPS TBB::tbb VTK::FiltersCore VTK::CommonDataModel pcl_common pcl_io)
target_include_directories(probgrasp_fusion PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# PCL: the point-to-plane normal-equation step of the ICP pose refinement (header template
# over pcl_common's point types).
target_include_directories(probgrasp_fusion SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})

# The Open3D peer lives in its own static library: Open3D's imported target brings
# _GLIBCXX_USE_CXX11_ABI=1, C++14 and Debian's fmt, which must not leak into our TUs
# (BUILD-NOTES). Only plain probgrasp types cross its interface.
file(GLOB FUSION_OPEN3D_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/open3d/*.cpp)
if(PROBGRASP_WITH_OPEN3D AND TARGET Open3D::Open3D AND FUSION_OPEN3D_SOURCES)
  add_library(probgrasp_fusion_open3d STATIC ${FUSION_OPEN3D_SOURCES})
  target_include_directories(probgrasp_fusion_open3d PRIVATE
    ${CMAKE_CURRENT_SOURCE_DIR}/include ${CMAKE_CURRENT_SOURCE_DIR}/src ${PROJECT_BINARY_DIR}/generated)
  target_link_libraries(probgrasp_fusion_open3d PRIVATE Open3D::Open3D probgrasp_core probgrasp_fusion)
  if(TARGET OpenMP::OpenMP_CXX)
    target_link_libraries(probgrasp_fusion_open3d PRIVATE OpenMP::OpenMP_CXX)
  endif()
  target_compile_definitions(probgrasp_fusion_open3d PRIVATE PROBGRASP_FUSION_WITH_OPEN3D=1)
  target_link_libraries(probgrasp_fusion PRIVATE probgrasp_fusion_open3d)
  target_compile_definitions(probgrasp_fusion PRIVATE PROBGRASP_FUSION_WITH_OPEN3D=1)
  set(PROBGRASP_EXPORTED_TARGETS ${PROBGRASP_EXPORTED_TARGETS} probgrasp_fusion_open3d CACHE INTERNAL "")
endif()
