# libFuzzer harnesses of apnav's input parsers (issue 23): a project of its own, built with clang by
# scripts/fuzz.sh into build-fuzz/. Each harness compiles the sources it exercises with coverage,
# AddressSanitizer and UndefinedBehaviorSanitizer; the libraries below them (yaml-cpp, urdfdom,
# assimp, LibTorch) are Debian's, uninstrumented.
cmake_minimum_required(VERSION 3.22)
project(apnav_fuzz CXX C)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "the fuzz harnesses need clang (libFuzzer): cmake -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang")
endif()
set(APNAV_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/..)
set(SANITIZE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g -O1)

find_package(fmt REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(urdfdom REQUIRED)
find_package(assimp REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(minizip REQUIRED IMPORTED_TARGET minizip)
find_path(TINYXML_INCLUDE_DIR tinyxml.h REQUIRED)
find_library(TINYXML_LIBRARY tinyxml REQUIRED)

function(apnav_fuzzer name)
  cmake_parse_arguments(F "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${name}.cpp ${F_SOURCES})
  target_include_directories(${name} PRIVATE ${APNAV_ROOT}/core/include ${APNAV_ROOT}/learning/src ${APNAV_ROOT}/learning/include)
  target_compile_options(${name} PRIVATE ${SANITIZE})
  target_link_options(${name} PRIVATE ${SANITIZE})
  target_link_libraries(${name} PRIVATE fmt::fmt Eigen3::Eigen ${F_LIBS})
endfunction()

set(CORE ${APNAV_ROOT}/core/src)
apnav_fuzzer(fuzz_scenario
  SOURCES ${CORE}/error.cpp ${CORE}/files.cpp ${CORE}/config/node.cpp ${CORE}/config/yaml.cpp ${CORE}/config/archive.cpp
          ${CORE}/config/compose.cpp ${CORE}/data_path.cpp
  LIBS yaml-cpp nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
apnav_fuzzer(fuzz_urdf
  SOURCES ${CORE}/error.cpp ${CORE}/files.cpp ${CORE}/robot_model.cpp
  LIBS urdfdom::urdfdom_model ${TINYXML_LIBRARY})
target_include_directories(fuzz_urdf PRIVATE ${TINYXML_INCLUDE_DIR})
target_compile_definitions(fuzz_urdf PRIVATE TIXML_USE_STL)
apnav_fuzzer(fuzz_mesh
  SOURCES ${CORE}/error.cpp ${CORE}/mesh_io.cpp ${CORE}/isolated.cpp
  LIBS assimp::assimp)

# The policy harness links LibTorch (the Debian package's CMake config).
find_package(Torch QUIET)
if(Torch_FOUND)
  # LibTorch 1.13's headers do not compile with clang in C++20 (c10::IValue incomplete in a vector's
  # destructor): the torch side is C++17, apnav's own files it needs are an object library in C++20.
  add_library(fuzz_files OBJECT ${CORE}/error.cpp ${CORE}/files.cpp ${CORE}/isolated.cpp)
  target_include_directories(fuzz_files PRIVATE ${APNAV_ROOT}/core/include)
  target_compile_options(fuzz_files PRIVATE ${SANITIZE})
  target_link_libraries(fuzz_files PRIVATE fmt::fmt)
  apnav_fuzzer(fuzz_policy
    SOURCES $<TARGET_OBJECTS:fuzz_files> ${APNAV_ROOT}/learning/src/archive_check.cpp
    LIBS ${TORCH_LIBRARIES} PkgConfig::minizip)
  set_target_properties(fuzz_policy PROPERTIES CXX_STANDARD 17)
  # Writes the seed corpus's policy and checkpoint (not a fuzzer).
  add_executable(make_policy_seeds make_policy_seeds.cpp $<TARGET_OBJECTS:fuzz_files>
                 ${APNAV_ROOT}/learning/src/archive_check.cpp)
  target_include_directories(make_policy_seeds PRIVATE ${APNAV_ROOT}/core/include ${APNAV_ROOT}/learning/src)
  target_compile_options(make_policy_seeds PRIVATE -fsanitize=address,undefined)
  target_link_options(make_policy_seeds PRIVATE -fsanitize=address,undefined)
  target_link_libraries(make_policy_seeds PRIVATE fmt::fmt ${TORCH_LIBRARIES} PkgConfig::minizip)
  set_target_properties(make_policy_seeds PROPERTIES CXX_STANDARD 17)
else()
  message(WARNING "LibTorch not found: fuzz_policy is not built")
endif()

# ROS 2 message conversions: the types idlc generates from dds/idl/ (the same as the build's).
find_package(CycloneDDS QUIET)
if(CycloneDDS_FOUND)
  include(${CycloneDDS_DIR}/idlc/Generate.cmake)
  set(IDL ${APNAV_ROOT}/dds/idl)
  idlc_generate(TARGET fuzz_ros_msgs
                FILES ${IDL}/builtin_interfaces.idl ${IDL}/std_msgs.idl ${IDL}/geometry_msgs.idl ${IDL}/sensor_msgs.idl
                      ${IDL}/nav_msgs.idl ${IDL}/rmw_dds_common.idl
                INCLUDES ${IDL} DEFAULT_EXTENSIBILITY final WARNINGS no-implicit-extensibility)
  apnav_fuzzer(fuzz_ros_messages SOURCES ${APNAV_ROOT}/dds/src/ros_convert.cpp LIBS fuzz_ros_msgs CycloneDDS::ddsc)
  target_include_directories(fuzz_ros_messages PRIVATE ${APNAV_ROOT}/dds/include)
else()
  message(WARNING "Cyclone DDS not found: fuzz_ros_messages is not built")
endif()
