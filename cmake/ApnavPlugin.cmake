# apnav_add_plugin(<target> SOURCES <files...> [LIBS <libs...>] [OUTPUT_DIRECTORY <dir>] [NO_INSTALL])
#
# Builds one apnav plugin as a SHARED library with hidden symbols (only the C entry point that
# APNAV_PLUGIN() defines is exported), links it against apnav::core and places it in the plugin
# directory the host searches. Works in the apnav tree and, through find_package(apnav), out of tree.
function(apnav_add_plugin target)
  cmake_parse_arguments(ARG "NO_INSTALL" "OUTPUT_DIRECTORY" "SOURCES;LIBS" ${ARGN})
  if(NOT ARG_SOURCES)
    message(FATAL_ERROR "apnav_add_plugin(${target}): SOURCES is required")
  endif()
  add_library(${target} SHARED ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE apnav::core ${ARG_LIBS})
  set_target_properties(${target} PROPERTIES
    PREFIX "lib"
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON)
  if(ARG_OUTPUT_DIRECTORY)
    set_target_properties(${target} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${ARG_OUTPUT_DIRECTORY})
  elseif(DEFINED APNAV_PLUGIN_OUTPUT_DIRECTORY)
    set_target_properties(${target} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${APNAV_PLUGIN_OUTPUT_DIRECTORY})
  endif()
  if(NOT ARG_NO_INSTALL)
    if(DEFINED APNAV_PLUGIN_SUBDIR)
      install(TARGETS ${target} LIBRARY DESTINATION ${APNAV_PLUGIN_SUBDIR})
    else()
      include(GNUInstallDirs)
      install(TARGETS ${target} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/apnav/plugins)
    endif()
  endif()
endfunction()
