find_package(benchmark REQUIRED)
add_executable(dmoc-bench-core core_bench.cpp)
target_link_libraries(dmoc-bench-core PRIVATE dmoc_core benchmark::benchmark dmoc_warnings)

function(dmoc_bench name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${ARGN} dmoc_process dmoc_warnings)
endfunction()

dmoc_bench(dmoc-bench planner_bench.cpp dmoc_planner dmoc_config)
dmoc_bench(dmoc-bench-profile profile_bench.cpp dmoc_planner dmoc_config)
dmoc_bench(dmoc-bench-terrain terrain_bench.cpp dmoc_planner dmoc_config dmoc_terrain)
dmoc_bench(dmoc-bench-map map_bench.cpp dmoc_planner dmoc_terrain)
dmoc_bench(dmoc-bench-guide guide_bench.cpp dmoc_planner dmoc_config)
dmoc_bench(dmoc-bench-replan replan_bench.cpp dmoc_sim dmoc_config dmoc_allocation_counter)
dmoc_bench(dmoc-soak soak.cpp dmoc_daemon dmoc_sim dmoc_allocation_counter_off)
dmoc_bench(dmoc-fuzz fuzz.cpp dmoc_fuzz dmoc_allocation_counter_off)
dmoc_bench(dmoc-bench-arrival arrival_bench.cpp dmoc_sim dmoc_config dmoc_flight)
dmoc_bench(dmoc-bench-fleet fleet_bench.cpp dmoc_fleet dmoc_allocation_counter
           nlohmann_json::nlohmann_json)
dmoc_bench(dmoc-fleet-soak fleet_soak.cpp dmoc_fleet dmoc_allocation_counter_off
           nlohmann_json::nlohmann_json)
