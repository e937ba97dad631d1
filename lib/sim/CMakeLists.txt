# lib/sim: the closed loop of thesis 5.4 in simulation: scenes (single YCB object or a
# clutter of boxes and cylinders), Bullet grasp execution, the policy loop, the arm
# (lib/control's controller at 1 kHz) and its path to the pre-grasp (OMPL, FCL).
file(GLOB SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
find_package(ompl REQUIRED)
probgrasp_add_module(NAME sim
  SOURCES ${SIM_SOURCES}
  PUBLIC_DEPS probgrasp::core probgrasp::explore probgrasp::grasp probgrasp::fusion probgrasp::sensor probgrasp::synth
              probgrasp::control probgrasp::robot
  PRIVATE_DEPS probgrasp::geometry probgrasp::io yaml-cpp::yaml-cpp fcl)
if(NOT BULLET_FOUND)
  message(FATAL_ERROR "lib/sim needs Bullet (libbullet-dev)")
endif()
target_include_directories(probgrasp_sim SYSTEM PRIVATE ${BULLET_INCLUDE_DIRS} ${urdfdom_INCLUDE_DIRS} ${OMPL_INCLUDE_DIRS})
target_link_libraries(probgrasp_sim PRIVATE ${BULLET_LIBRARIES} ${urdfdom_LIBRARIES} ${OMPL_LIBRARIES})
