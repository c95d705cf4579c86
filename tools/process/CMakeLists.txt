# What dmoc's processes share: options, channel names, clocks, stop signals, the log.
find_package(CLI11 REQUIRED)
add_library(dmoc_process STATIC src/process.cpp)
target_include_directories(dmoc_process PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(dmoc_process PUBLIC nlohmann_json::nlohmann_json PRIVATE CLI11::CLI11 dmoc_warnings)
