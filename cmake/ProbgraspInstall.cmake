# cmake --install + an exported package so another project can find_package(probgrasp).
include(CMakePackageConfigHelpers)
install(TARGETS ${PROBGRASP_EXPORTED_TARGETS} probgrasp_warnings EXPORT probgraspTargets
  ARCHIVE DESTINATION lib LIBRARY DESTINATION lib RUNTIME DESTINATION bin INCLUDES DESTINATION include)
install(FILES ${PROJECT_BINARY_DIR}/generated/probgrasp/version.hpp DESTINATION include/probgrasp)
install(EXPORT probgraspTargets NAMESPACE probgrasp:: DESTINATION lib/cmake/probgrasp)
configure_package_config_file(cmake/probgraspConfig.cmake.in
  ${PROJECT_BINARY_DIR}/probgraspConfig.cmake INSTALL_DESTINATION lib/cmake/probgrasp)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/probgraspConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/probgraspConfig.cmake ${PROJECT_BINARY_DIR}/probgraspConfigVersion.cmake
  cmake/ProbgraspDependencies.cmake DESTINATION lib/cmake/probgrasp)
install(DIRECTORY configs/ DESTINATION share/probgrasp/configs)
# The data features read at run time (synth:tabletop's YCB objects, with their licences);
# lib/synth looks here when its source tree's datasets/ is gone.
install(DIRECTORY datasets/ycb DESTINATION ${PROBGRASP_INSTALL_DATASETS})
install(FILES datasets/README.md DESTINATION ${PROBGRASP_INSTALL_DATASETS})
