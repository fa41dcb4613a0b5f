# apnav_dds: ROS 2 message types in IDL compiled by Cyclone DDS's idlc, and a small typed C++ layer
# over Cyclone's C API (docs/DDS.md).
include(${CycloneDDS_DIR}/idlc/Generate.cmake OPTIONAL RESULT_VARIABLE _idlc_generate)
set(_idl ${CMAKE_CURRENT_SOURCE_DIR}/idl)
idlc_generate(TARGET apnav_ros_msgs
              FILES ${_idl}/builtin_interfaces.idl ${_idl}/std_msgs.idl ${_idl}/geometry_msgs.idl
                    ${_idl}/sensor_msgs.idl ${_idl}/nav_msgs.idl ${_idl}/rmw_dds_common.idl
              INCLUDES ${_idl}
              DEFAULT_EXTENSIBILITY final
              WARNINGS no-implicit-extensibility)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)  # SHA-256 of the ROS 2 type hashes
add_library(apnav_dds SHARED src/dds.cpp src/type_hash.cpp src/discovery.cpp src/ros_convert.cpp src/policy_node.cpp src/sim_node.cpp)
add_library(apnav::dds ALIAS apnav_dds)
target_include_directories(apnav_dds PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
# The generated type code is compiled into libapnav_dds alone (idlc_generate's library hands its
# sources to every target that links it: two copies of each type descriptor, an ODR violation
# AddressSanitizer reports); its consumers get the headers and link the descriptors from here.
target_link_libraries(apnav_dds PUBLIC apnav::core CycloneDDS::ddsc PRIVATE apnav_ros_msgs fmt::fmt OpenSSL::Crypto)
target_include_directories(apnav_dds PUBLIC $<TARGET_PROPERTY:apnav_ros_msgs,INTERFACE_INCLUDE_DIRECTORIES>)
set_target_properties(apnav_dds PROPERTIES POSITION_INDEPENDENT_CODE ON)
install(TARGETS apnav_dds LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES cyclonedds-loopback.xml DESTINATION ${CMAKE_INSTALL_DATADIR}/apnav)
