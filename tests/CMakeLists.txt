find_package(GTest REQUIRED)
include(GoogleTest)

# ---- test plugin libraries, each in a directory of its own so a test can scan exactly one ----
set(TEST_PLUGIN_ROOT ${PROJECT_BINARY_DIR}/test_plugins)
apnav_add_plugin(test_good SOURCES plugins/good_plugin.cpp OUTPUT_DIRECTORY ${TEST_PLUGIN_ROOT}/good NO_INSTALL)
apnav_add_plugin(test_duplicate SOURCES plugins/good_plugin.cpp OUTPUT_DIRECTORY ${TEST_PLUGIN_ROOT}/duplicate NO_INSTALL)
apnav_add_plugin(test_bad_api SOURCES plugins/bad_descriptor_plugin.cpp OUTPUT_DIRECTORY ${TEST_PLUGIN_ROOT}/bad_api NO_INSTALL)
target_compile_definitions(test_bad_api PRIVATE BAD_KIND=1)
apnav_add_plugin(test_bad_size SOURCES plugins/bad_descriptor_plugin.cpp OUTPUT_DIRECTORY ${TEST_PLUGIN_ROOT}/bad_size NO_INSTALL)
target_compile_definitions(test_bad_size PRIVATE BAD_KIND=2)
apnav_add_plugin(test_bad_kind SOURCES plugins/bad_descriptor_plugin.cpp OUTPUT_DIRECTORY ${TEST_PLUGIN_ROOT}/bad_kind NO_INSTALL)
target_compile_definitions(test_bad_kind PRIVATE BAD_KIND=3)
apnav_add_plugin(test_no_entry SOURCES plugins/no_entry_plugin.cpp OUTPUT_DIRECTORY ${TEST_PLUGIN_ROOT}/no_entry NO_INSTALL)
file(MAKE_DIRECTORY ${TEST_PLUGIN_ROOT}/not_a_library)
file(WRITE ${TEST_PLUGIN_ROOT}/not_a_library/libtext.so "this is a text file, not a shared library\n")
set(test_plugin_targets test_good test_duplicate test_bad_api test_bad_size test_bad_kind test_no_entry)

function(apnav_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE apnav::core GTest::gtest_main ${APNAV_TEST_LIBS})
  target_compile_definitions(${name} PRIVATE
    APNAV_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
    APNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    APNAV_TEST_PLUGIN_ROOT="${TEST_PLUGIN_ROOT}"
    APNAV_CLI="$<TARGET_FILE:apnav>")
  add_dependencies(${name} ${test_plugin_targets} apnav)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "APNAV_PLUGIN_PATH=")
endfunction()

apnav_test(test_config test_config.cpp)
apnav_test(test_plugins test_plugins.cpp)
apnav_test(test_cli test_cli.cpp)

apnav_test(test_out_of_tree test_out_of_tree.cpp)
target_compile_definitions(test_out_of_tree PRIVATE APNAV_CMAKE="${CMAKE_COMMAND}" APNAV_BINARY_DIR="${PROJECT_BINARY_DIR}")
apnav_test(test_robot_world test_robot_world.cpp)
apnav_test(test_dynamics test_dynamics.cpp)
apnav_test(test_perception test_perception.cpp)
apnav_test(test_task test_task.cpp)
apnav_test(test_eval test_eval.cpp)
apnav_test(test_dce_dataset test_dce_dataset.cpp)
if(TARGET apnav_learning)
  apnav_test(test_dce_train test_dce_train.cpp)
  target_link_libraries(test_dce_train PRIVATE apnav::learning)
  # Tests the learner's private pieces (losses, normaliser, file format) too: needs LibTorch's headers.
  apnav_test(test_learning test_learning.cpp)
  target_link_libraries(test_learning PRIVATE apnav::learning ${TORCH_LIBRARIES})
  target_compile_options(test_learning PRIVATE ${TORCH_CXX_FLAGS})
endif()
