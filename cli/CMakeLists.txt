add_executable(apnav main.cpp registry_setup.cpp cmd_plugins.cpp cmd_config.cpp cmd_check.cpp cmd_run.cpp cmd_world.cpp cmd_pending.cpp)
target_link_libraries(apnav PRIVATE apnav::core CLI11::CLI11 fmt::fmt)
target_compile_options(apnav PRIVATE -Wall -Wextra)
install(TARGETS apnav RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
