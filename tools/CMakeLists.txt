# tools/: libraries in their own folders (include/dmoc/<name>/, namespace dmoc::<name>),
# the executables in apps/, benchmarks in bench/, and scripts at this level.
option(DMOC_COUNT_ALLOCATIONS "Link the allocation counter (interposes malloc) into dmoc-planner" OFF)
# The sanitized CI build (tools/scripts/setup debug) skips the executables no test runs: they
# take ~3 of its minutes to compile.
option(DMOC_ONLY_TESTED_TOOLS "Build only the executables the test suite runs" OFF)
find_package(nlohmann_json 3 REQUIRED)

add_subdirectory(diagnostics)
add_subdirectory(process)
add_subdirectory(terrain)
add_subdirectory(config)
add_subdirectory(messages)
add_subdirectory(sim)
add_subdirectory(flight)
add_subdirectory(daemon)
add_subdirectory(fleet)
add_subdirectory(fuzz)
if(DMOC_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

# The executables (built here, so they sit side by side in the build's tools/).
function(dmoc_tool name source)
  add_executable(${name} apps/${source})
  target_link_libraries(${name} PRIVATE ${ARGN} dmoc_process dmoc_warnings)
endfunction()

dmoc_tool(dmoc-simulate simulate.cpp dmoc_core dmoc_config)
dmoc_tool(dmoc-solve solve.cpp dmoc_planner dmoc_config dmoc_fleet nlohmann_json::nlohmann_json)
target_sources(dmoc-solve PRIVATE apps/solve_fleet.cpp)
dmoc_tool(dmoc-study study.cpp dmoc_planner dmoc_config nlohmann_json::nlohmann_json)
dmoc_tool(dmoc-terrain terrain.cpp dmoc_terrain)
dmoc_tool(dmoc-dem-scenario dem_scenario.cpp dmoc_terrain)
dmoc_tool(dmoc-sim sim.cpp dmoc_sim dmoc_config)
dmoc_tool(dmoc-planner planner.cpp dmoc_daemon)
if(DMOC_COUNT_ALLOCATIONS)
  target_link_libraries(dmoc-planner PRIVATE dmoc_allocation_counter)
else()
  target_link_libraries(dmoc-planner PRIVATE dmoc_allocation_counter_off)
endif()
# dmoc-send-goal: publishes one goal_t (the demo and tests use it; tools/scripts/goal_client.py is
# the Python equivalent for users with PyPI's lcm).
dmoc_tool(dmoc-send-goal send_goal.cpp dmoc_messages)
dmoc_tool(dmoc-flight-report flight_report.cpp dmoc_messages dmoc_config dmoc_flight
          nlohmann_json::nlohmann_json)
dmoc_tool(dmoc-mission mission.cpp dmoc_messages)
dmoc_tool(dmoc-fleet-report fleet_report.cpp dmoc_fleet nlohmann_json::nlohmann_json)
dmoc_tool(dmoc-fleet-plan fleet_plan.cpp dmoc_config)
dmoc_tool(dmoc-fleet-clock fleet_clock.cpp dmoc_messages)
dmoc_tool(dmoc-fleet-relay fleet_relay.cpp dmoc_fleet nlohmann_json::nlohmann_json)
# The daemon's library is built to count allocations; tools that link it but do not count
# get the non-counting implementation.
target_link_libraries(dmoc-solve PRIVATE dmoc_allocation_counter_off)
target_link_libraries(dmoc-fleet-report PRIVATE dmoc_allocation_counter_off)
target_link_libraries(dmoc-fleet-relay PRIVATE dmoc_allocation_counter_off)
dmoc_tool(dmoc-log-check log_check.cpp dmoc_messages dmoc_config)
if(DMOC_ONLY_TESTED_TOOLS)
  set_target_properties(dmoc-simulate dmoc-terrain dmoc-study dmoc-dem-scenario
                        PROPERTIES EXCLUDE_FROM_ALL TRUE)
endif()
