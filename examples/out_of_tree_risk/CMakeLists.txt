# A third-party risk plugin, built against an installed (or built) ramppi:
#   cmake -S . -B build -Dramppi_DIR=<ramppi build or <prefix>/lib/cmake/ramppi>
#   cmake --build build
# then name it in a config with plugin_path = ["<this>/build"] and plugin = "upper_semideviation".
cmake_minimum_required(VERSION 3.22)
project(ramppi_upper_semideviation LANGUAGES CXX)
find_package(ramppi 0.1 REQUIRED)
ramppi_add_plugin(upper_semideviation SOURCES upper_semideviation.cpp)
