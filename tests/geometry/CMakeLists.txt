file(GLOB GEOMETRY_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
probgrasp_add_test(NAME test_geometry
  SOURCES ${GEOMETRY_TEST_SOURCES}
  DEPS probgrasp::geometry probgrasp::geometry_internals)
