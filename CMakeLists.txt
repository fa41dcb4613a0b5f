cmake_minimum_required(VERSION 3.22)
project(apnav VERSION 0.1.0 LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(APNAV_BUILD_TESTS "Build the GoogleTest suite" ON)
option(APNAV_BUILD_BENCH "Build the Google Benchmark programs under bench/" ON)
option(APNAV_NATIVE "Tune for the build machine (-march=native)" OFF)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()
if(APNAV_NATIVE)
  add_compile_options(-march=native)
endif()
# Calls inside a shared library (libapnav_core) go through its PLT and are never inlined unless the
# compiler may assume no other library interposes them: the voxel map's per-cell helpers were such calls.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  add_compile_options(-fno-semantic-interposition)
endif()

include(GNUInstallDirs)
# Build tree mirrors the install tree, so the plugin directory is found the same way in both.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/${CMAKE_INSTALL_BINDIR})
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR})
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR})
set(APNAV_PLUGIN_SUBDIR ${CMAKE_INSTALL_LIBDIR}/apnav/plugins)
set(APNAV_PLUGIN_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/${APNAV_PLUGIN_SUBDIR})
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
set(CMAKE_BUILD_RPATH_USE_ORIGIN ON)

find_package(Threads REQUIRED)
find_package(OpenMP REQUIRED)  # the env loops share LibTorch's OpenMP runtime (core/include/apnav/thread_pool.hpp)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(urdfdom REQUIRED)
# minizip (zlib's contrib): the CRC check of LibTorch's zip archives (learning/src/archive_check.cpp).
find_package(PkgConfig REQUIRED)
pkg_check_modules(minizip REQUIRED IMPORTED_TARGET minizip)
# TinyXML (urdfdom's own parser, so always present with it): apnav checks a robot's raw XML first.
find_path(TINYXML_INCLUDE_DIR tinyxml.h REQUIRED)
find_library(TINYXML_LIBRARY tinyxml REQUIRED)
add_library(apnav_tinyxml INTERFACE IMPORTED)
target_include_directories(apnav_tinyxml INTERFACE ${TINYXML_INCLUDE_DIR})
target_link_libraries(apnav_tinyxml INTERFACE ${TINYXML_LIBRARY})
target_compile_definitions(apnav_tinyxml INTERFACE TIXML_USE_STL)
find_package(assimp REQUIRED)
find_package(fcl REQUIRED)
find_package(embree 3 REQUIRED)
# OpenCV: only core/imgproc/imgcodecs/videoio (Debian's per-module -dev packages ship no CMake config).
find_package(OpenCV QUIET COMPONENTS core imgproc imgcodecs videoio)
if(NOT OpenCV_FOUND)
  find_path(APNAV_OPENCV_INCLUDE opencv2/imgcodecs.hpp PATH_SUFFIXES opencv4 REQUIRED)
  foreach(m core imgproc imgcodecs videoio)
    find_library(APNAV_OPENCV_${m} opencv_${m} REQUIRED)
  endforeach()
  add_library(apnav_opencv INTERFACE)
  target_include_directories(apnav_opencv INTERFACE ${APNAV_OPENCV_INCLUDE})
  target_link_libraries(apnav_opencv INTERFACE ${APNAV_OPENCV_videoio} ${APNAV_OPENCV_imgcodecs} ${APNAV_OPENCV_imgproc} ${APNAV_OPENCV_core})
  set(OpenCV_LIBS apnav_opencv)
endif()

include(cmake/ApnavPlugin.cmake)

add_subdirectory(core)
# Learning needs LibTorch (Debian's libtorch-dev, CPU).
find_package(Torch QUIET)
if(Torch_FOUND)
  add_subdirectory(learning)
endif()
# ROS 2-compatible DDS (Debian's cyclonedds-dev, with idlc from cyclonedds-tools).
find_package(CycloneDDS QUIET)
if(CycloneDDS_FOUND)
  add_subdirectory(dds)
endif()
add_subdirectory(plugins)
add_subdirectory(cli)

if(APNAV_BUILD_TESTS AND EXISTS ${PROJECT_SOURCE_DIR}/tests/CMakeLists.txt)
  enable_testing()
  add_subdirectory(tests)
endif()
if(APNAV_BUILD_BENCH AND EXISTS ${PROJECT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()

# ---- install + exported package: find_package(apnav) for out-of-tree plugins ----
include(CMakePackageConfigHelpers)
install(EXPORT apnavTargets NAMESPACE apnav:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/apnav)
configure_package_config_file(cmake/apnavConfig.cmake.in ${PROJECT_BINARY_DIR}/apnavConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/apnav)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/apnavConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/apnavConfig.cmake ${PROJECT_BINARY_DIR}/apnavConfigVersion.cmake
  cmake/ApnavPlugin.cmake DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/apnav)
install(DIRECTORY configs robots worlds models DESTINATION ${CMAKE_INSTALL_DATADIR}/apnav)
