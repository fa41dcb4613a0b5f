add_library(apnav_core SHARED
  src/error.cpp
  src/files.cpp
  src/data_path.cpp
  src/stages.cpp
  src/memory.cpp
  src/isolated.cpp
  src/communicator.cpp
  src/config/node.cpp
  src/config/yaml.cpp
  src/config/archive.cpp
  src/config/compose.cpp
  src/plugin/kinds.cpp
  src/plugin/registry.cpp
  src/plugin/interfaces.cpp
  src/scenario.cpp
  src/robot_model.cpp
  src/world.cpp
  src/mesh_io.cpp
  src/mesh_world.cpp
  src/thread_pool.cpp
  src/vec_env.cpp
  src/observation.cpp
  src/critic_features.cpp
  src/onboard.cpp
  src/ray_scene.cpp
  src/mapping/voxel_map.cpp
  src/mapping/reference_map.cpp
  src/mapping/voxelized_world.cpp
  src/pictures.cpp
  src/eval/evaluation.cpp
  src/learning/dce_dataset.cpp
)
add_library(apnav::core ALIAS apnav_core)
set_target_properties(apnav_core PROPERTIES OUTPUT_NAME apnav_core EXPORT_NAME core
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
target_include_directories(apnav_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(apnav_core PUBLIC cxx_std_20)
# -Wno-restrict: GCC 12 false positive in libstdc++ string code (GCC PR 105329).
target_compile_options(apnav_core PRIVATE -Wall -Wextra -Wpedantic -Wno-restrict)
target_link_libraries(apnav_core
  PUBLIC Threads::Threads Eigen3::Eigen fmt::fmt
  PRIVATE OpenMP::OpenMP_CXX yaml-cpp nlohmann_json::nlohmann_json urdfdom::urdfdom_model apnav_tinyxml assimp::assimp fcl embree ${OpenCV_LIBS} ${CMAKE_DL_LIBS})

# libapnav_mpi: apnav::Communicator over MPI_COMM_WORLD (data-parallel training, sharded evaluation).
find_package(MPI COMPONENTS C)
if(MPI_C_FOUND)
  add_library(apnav_mpi SHARED src/mpi_communicator.cpp)
  add_library(apnav::mpi ALIAS apnav_mpi)
  set_target_properties(apnav_mpi PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
  target_compile_options(apnav_mpi PRIVATE -Wall -Wextra)
  target_link_libraries(apnav_mpi PUBLIC apnav_core PRIVATE MPI::MPI_C)
  install(TARGETS apnav_mpi LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
endif()

install(TARGETS apnav_core EXPORT apnavTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

# The data directory relative to the library's (the same in the build and install trees), so a moved
# install finds its data; the build tree's share/apnav links to the checkout's folders.
file(RELATIVE_PATH _apnav_data_from_lib /prefix/${CMAKE_INSTALL_LIBDIR} /prefix/${CMAKE_INSTALL_DATADIR}/apnav)
set_source_files_properties(src/data_path.cpp PROPERTIES COMPILE_DEFINITIONS APNAV_DATA_FROM_LIB="${_apnav_data_from_lib}")
set(_apnav_build_data ${PROJECT_BINARY_DIR}/${CMAKE_INSTALL_DATADIR}/apnav)
file(MAKE_DIRECTORY ${_apnav_build_data})
foreach(_item configs robots worlds models dds/cyclonedds-loopback.xml)
  get_filename_component(_name ${_item} NAME)
  if(NOT EXISTS ${_apnav_build_data}/${_name})
    file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${_item} ${_apnav_build_data}/${_name} SYMBOLIC)
  endif()
endforeach()
