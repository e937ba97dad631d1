file(GLOB FUSION_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
probgrasp_add_test(NAME test_fusion
  SOURCES ${FUSION_TEST_SOURCES}
  DEPS probgrasp::fusion probgrasp::fusion_internals probgrasp::sensor probgrasp::core)
