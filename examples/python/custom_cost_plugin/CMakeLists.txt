# The C++ version of examples/python/custom_cost.py's Python cost, built against a ramppi
# build tree (or an install's lib/cmake/ramppi):
#   cmake -S . -B build -Dramppi_DIR=<ramppi build>  &&  cmake --build build
# custom_cost.py does this itself and names the plugin with plugin_path = ["<this>/build"].
cmake_minimum_required(VERSION 3.22)
project(ramppi_goal_speed LANGUAGES CXX)
find_package(ramppi 0.1 REQUIRED)
ramppi_add_plugin(goal_speed SOURCES goal_speed.cpp)
