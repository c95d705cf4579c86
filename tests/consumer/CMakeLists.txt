# An out-of-tree project that embeds the planner through find_package(dmoc) after
# `cmake --install`: no LCM, no dmoc tools (tests/consumer_test.sh builds and runs it).
cmake_minimum_required(VERSION 3.18)
project(dmoc_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(dmoc REQUIRED)
add_executable(dmoc_consumer main.cpp)
target_link_libraries(dmoc_consumer PRIVATE dmoc::dmoc_planner)
