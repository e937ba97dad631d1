file(GLOB ROBOT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
probgrasp_add_test(NAME test_robot SOURCES ${ROBOT_TESTS} DEPS probgrasp::robot probgrasp::core fcl assimp::assimp yaml-cpp::yaml-cpp)
