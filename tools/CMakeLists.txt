

# Counts heap allocations by interposing operator new and malloc (tests, benchmarks); the
# daemon links the non-counting implementation unless DMOC_COUNT_ALLOCATIONS is on.
option(DMOC_COUNT_ALLOCATIONS "Link the allocation counter (interposes malloc) into dmoc-planner" OFF)
add_library(dmoc_allocation_api INTERFACE)
target_include_directories(dmoc_allocation_api INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/diagnostics)
add_library(dmoc_allocation_counter OBJECT diagnostics/allocation_counter.cpp)
target_link_libraries(dmoc_allocation_counter PUBLIC dmoc_allocation_api PRIVATE dmoc_warnings)
add_library(dmoc_allocation_counter_off OBJECT diagnostics/allocation_counter_off.cpp)
target_link_libraries(dmoc_allocation_counter_off PUBLIC dmoc_allocation_api PRIVATE dmoc_warnings)

add_library(dmoc_config STATIC config/vehicle_config.cpp config/scenario_config.cpp)
target_include_directories(dmoc_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/config)
target_link_libraries(dmoc_config PUBLIC dmoc_core dmoc_planner dmoc_terrain PRIVATE yaml-cpp dmoc_warnings)

add_executable(dmoc-simulate simulate_demo.cpp)
target_link_libraries(dmoc-simulate PRIVATE dmoc_core dmoc_config dmoc_warnings)

if(DMOC_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

find_package(nlohmann_json 3 REQUIRED)
add_executable(dmoc-solve solve.cpp)
target_link_libraries(dmoc-solve PRIVATE dmoc_planner dmoc_config nlohmann_json::nlohmann_json
                                         dmoc_warnings)

find_package(octomap REQUIRED)
add_library(dmoc_terrain STATIC terrain/terrain.cpp)
target_include_directories(dmoc_terrain PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/terrain)
target_include_directories(dmoc_terrain SYSTEM PUBLIC ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(dmoc_terrain PUBLIC ${OCTOMAP_LIBRARIES} PRIVATE dmoc_warnings)

add_executable(dmoc-terrain terrain_tool.cpp)
target_link_libraries(dmoc-terrain PRIVATE dmoc_terrain dmoc_warnings)

# LCM side: message checks and conversions, the simulated vehicle.
add_library(dmoc_lcm STATIC lcm/messages.cpp lcm/safe_bus.cpp)
target_include_directories(dmoc_lcm PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/lcm)
target_link_libraries(dmoc_lcm PUBLIC dmoc_planner dmoc_lcmtypes PRIVATE dmoc_warnings)

add_library(dmoc_sim STATIC sim/simulator.cpp sim/tracking_controller.cpp)
target_include_directories(dmoc_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/sim)
target_link_libraries(dmoc_sim PUBLIC dmoc_lcm PRIVATE dmoc_warnings)

add_executable(dmoc-sim sim_main.cpp)
target_link_libraries(dmoc-sim PRIVATE dmoc_sim dmoc_config yaml-cpp dmoc_warnings)

# The daemon's transport-free core (dmoc-planner, playback tests).
add_library(dmoc_planner_service STATIC planner/planner_service.cpp)
target_include_directories(dmoc_planner_service PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/planner)
target_link_libraries(dmoc_planner_service PUBLIC dmoc_lcm dmoc_config dmoc_allocation_api
                                           PRIVATE dmoc_warnings)

# The in-repo fuzzer's targets (tests/test_fuzz.cpp runs a deterministic corpus;
# dmoc-fuzz, a bench, runs long).
add_library(dmoc_fuzz STATIC fuzz/fuzz_targets.cpp)
target_include_directories(dmoc_fuzz PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/fuzz)
target_link_libraries(dmoc_fuzz PUBLIC dmoc_planner_service dmoc_sim PRIVATE dmoc_warnings)

add_executable(dmoc-planner planner_daemon.cpp)
if(DMOC_COUNT_ALLOCATIONS)
  target_link_libraries(dmoc-planner PRIVATE dmoc_allocation_counter)
else()
  target_link_libraries(dmoc-planner PRIVATE dmoc_allocation_counter_off)
endif()
target_link_libraries(dmoc-planner PRIVATE dmoc_planner_service dmoc_warnings)

# dmoc-send-goal: publishes one goal_t (the demo and tests use it; tools/goal_client.py is
# the Python equivalent for users with PyPI's lcm).
add_executable(dmoc-send-goal send_goal.cpp)
target_link_libraries(dmoc-send-goal PRIVATE dmoc_lcm dmoc_warnings)

add_executable(dmoc-flight-report flight_report.cpp)
target_link_libraries(dmoc-flight-report PRIVATE dmoc_lcm dmoc_config dmoc_warnings)

add_executable(dmoc-mission mission.cpp)
target_link_libraries(dmoc-mission PRIVATE dmoc_lcm dmoc_warnings)

add_executable(dmoc-log-check log_check.cpp)
target_link_libraries(dmoc-log-check PRIVATE dmoc_lcm dmoc_config dmoc_warnings)
