# lib/synth: synthetic datasets (synth:bin). Bullet settles the parts when available;
# without it, settle=reject (stacked bounding boxes) is the only placement.
file(GLOB SYNTH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
probgrasp_add_module(NAME synth
  SOURCES ${SYNTH_SOURCES}
  PUBLIC_DEPS probgrasp::core probgrasp::io probgrasp::sensor
  PRIVATE_DEPS probgrasp::geometry yaml-cpp::yaml-cpp)
if(BULLET_FOUND)
  target_include_directories(probgrasp_synth SYSTEM PRIVATE ${BULLET_INCLUDE_DIRS})
  target_link_libraries(probgrasp_synth PRIVATE ${BULLET_LIBRARIES})
  target_compile_definitions(probgrasp_synth PRIVATE PROBGRASP_SYNTH_HAS_BULLET=1)
endif()
# synth:tabletop reads YCB model.urdf files (urdfdom) from the repository's datasets/ycb,
# or the installed copy (cmake/ProbgraspInstall.cmake) when the source tree is gone.
target_include_directories(probgrasp_synth SYSTEM PRIVATE ${urdfdom_INCLUDE_DIRS})
target_link_libraries(probgrasp_synth PRIVATE ${urdfdom_LIBRARIES})
target_compile_definitions(probgrasp_synth PRIVATE
  PROBGRASP_SOURCE_DATASETS_DIR="${PROJECT_SOURCE_DIR}/datasets"
  PROBGRASP_INSTALL_DATASETS_DIR="${CMAKE_INSTALL_PREFIX}/${PROBGRASP_INSTALL_DATASETS}")
# ycb_model.cpp reads the mesh scales of model.urdf with TinyXML, urdfdom's own XML parser
# (urdf_parser.h includes tinyxml.h; liburdfdom-dev depends on libtinyxml-dev).
find_library(PROBGRASP_TINYXML_LIBRARY tinyxml REQUIRED)
target_link_libraries(probgrasp_synth PRIVATE ${PROBGRASP_TINYXML_LIBRARY})
