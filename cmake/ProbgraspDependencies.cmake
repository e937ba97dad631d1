# Every third-party package is found here, once, so modules only link imported targets.
# All come from Debian 12 (tools/install-deps.sh).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(TBB REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgcodecs imgproc calib3d features2d)
find_package(assimp REQUIRED)
find_package(embree 3 REQUIRED)
find_package(nanoflann REQUIRED)
# NumPy .npz archives (lib/io npz.cpp): a zip container. Through pkg-config: Debian 12's
# libzip CMake package names /usr/bin/zipcmp, which libzip-dev does not install.
find_package(PkgConfig REQUIRED)
if(NOT TARGET PkgConfig::LIBZIP)
  pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET GLOBAL libzip)
endif()
find_package(Threads REQUIRED)
find_package(OpenMP)

# Heavy packages are found lazily by the modules that use them, through these macros,
# so a module that does not need PCL/VTK does not pay for it at configure time twice.
macro(probgrasp_find_pcl)
  if(NOT PCL_FOUND)
    find_package(PCL 1.12 REQUIRED COMPONENTS common kdtree search registration io sample_consensus segmentation)
  endif()
endmacro()
macro(probgrasp_find_cgal)
  if(NOT CGAL_FOUND)
    set(CGAL_DO_NOT_WARN_ABOUT_CMAKE_BUILD_TYPE TRUE)
    find_package(CGAL REQUIRED)
  endif()
endmacro()

# yaml-cpp 0.7 on Debian exports the target "yaml-cpp" without a namespace.
if(TARGET yaml-cpp AND NOT TARGET yaml-cpp::yaml-cpp)
  add_library(yaml-cpp::yaml-cpp ALIAS yaml-cpp)
endif()

# The rest of the stack, found here so their imported targets are visible to every
# module, test and benchmark directory.
probgrasp_find_pcl()
probgrasp_find_cgal()
find_package(Ceres 2 REQUIRED)
find_package(fcl 0.7 REQUIRED)
find_package(orocos_kdl REQUIRED)
find_package(urdfdom REQUIRED)
find_package(Bullet REQUIRED)
find_package(NLopt REQUIRED)
find_package(VTK 9 REQUIRED COMPONENTS FiltersCore CommonDataModel)

if(PROBGRASP_WITH_OPEN3D)
  find_package(Open3D REQUIRED)
endif()

if(PROBGRASP_WITH_ROSBAG)
  # rosbag_storage's CMake runs Python helpers that need Debian's python3 (ament_package).
  if(NOT Python3_EXECUTABLE)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(rosbag_storage REQUIRED)
  find_package(roslz4 REQUIRED)
  find_package(sensor_msgs REQUIRED)
  find_library(PROBGRASP_ROSTIME rostime REQUIRED)
  find_library(PROBGRASP_ROSCPP_SERIALIZATION roscpp_serialization REQUIRED)
  find_library(PROBGRASP_CPP_COMMON cpp_common REQUIRED)
endif()
