# apnav_learning: everything that needs LibTorch, kept in one library so that no other translation
# unit includes its headers.
add_library(apnav_learning SHARED src/dce_train.cpp src/dce_encoder.cpp src/dce_int8.cpp src/actor_critic.cpp src/trainer.cpp src/run_directory.cpp src/ppo_learner.cpp src/network_rates.cpp src/caching_cpu_allocator.cpp src/max_pool3d.cpp src/conv3d_same.cpp
  src/archive_check.cpp)
add_library(apnav::learning ALIAS apnav_learning)
target_include_directories(apnav_learning PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
# OpenMP: at::parallel_for is an inline template whose `omp parallel` needs -fopenmp where it is
# compiled (without it, the grid normaliser and the 3-D max-pooling ran on one thread).
target_link_libraries(apnav_learning PUBLIC apnav::core PRIVATE ${TORCH_LIBRARIES} OpenMP::OpenMP_CXX nlohmann_json::nlohmann_json fmt::fmt PkgConfig::minizip)
target_compile_options(apnav_learning PRIVATE ${TORCH_CXX_FLAGS})
install(TARGETS apnav_learning LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
