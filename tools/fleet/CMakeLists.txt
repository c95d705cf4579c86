# Fleets: several vehicles flown together (in one process in lockstep, for tests and
# benchmarks), and what is reported about them.
add_library(dmoc_fleet STATIC src/fleet_reference.cpp src/fleet_setup.cpp src/impairment.cpp
                              src/lockstep_fleet.cpp src/separation_monitor.cpp)
target_include_directories(dmoc_fleet PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(dmoc_fleet PUBLIC dmoc_daemon dmoc_sim dmoc_config PRIVATE dmoc_warnings)
