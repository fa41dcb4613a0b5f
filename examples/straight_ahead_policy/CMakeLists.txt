# An apnav plugin built outside the apnav tree, against an installed apnav:
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=/path/to/apnav/prefix && cmake --build build
#   APNAV_PLUGIN_PATH=$PWD/build apnav plugins mylab.policy.straight_ahead
cmake_minimum_required(VERSION 3.22)
project(straight_ahead_policy LANGUAGES CXX)

find_package(apnav 0.1 REQUIRED)
apnav_add_plugin(mylab_straight_ahead_policy SOURCES straight_ahead_policy.cpp
  OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
