# A user's reward term, built outside the apnav tree against an installed apnav:
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=/path/to/apnav/prefix && cmake --build build
#   APNAV_PLUGIN_PATH=$PWD/build apnav run my_scenario.yaml ...
cmake_minimum_required(VERSION 3.22)
project(altitude_reward LANGUAGES CXX)

find_package(apnav 0.1 REQUIRED)
apnav_add_plugin(mylab_altitude_reward SOURCES altitude_reward.cpp OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
