# YAML readers: vehicle, scenario (with its map and distance field), simulator.
add_library(dmoc_config STATIC src/vehicle_config.cpp src/scenario_config.cpp src/scenario_terrain.cpp
            src/sim_config.cpp src/fleet_config.cpp)
target_include_directories(dmoc_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(dmoc_config PUBLIC dmoc_core dmoc_planner dmoc_terrain dmoc_sim_options PRIVATE yaml-cpp dmoc_warnings)
