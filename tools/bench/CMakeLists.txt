find_package(benchmark REQUIRED)
add_executable(dmoc-bench-core core_bench.cpp)
target_link_libraries(dmoc-bench-core PRIVATE dmoc_core benchmark::benchmark dmoc_warnings)

add_executable(dmoc-bench planner_bench.cpp)
target_link_libraries(dmoc-bench PRIVATE dmoc_planner dmoc_config dmoc_warnings)

add_executable(dmoc-bench-terrain terrain_bench.cpp)
target_link_libraries(dmoc-bench-terrain PRIVATE dmoc_planner dmoc_config dmoc_terrain dmoc_warnings)

add_executable(dmoc-bench-replan replan_bench.cpp)
target_link_libraries(dmoc-bench-replan PRIVATE dmoc_sim dmoc_config dmoc_allocation_counter
                                                dmoc_warnings)

add_executable(dmoc-soak soak.cpp)
target_link_libraries(dmoc-soak PRIVATE dmoc_planner_service dmoc_sim dmoc_allocation_counter_off
                                        dmoc_warnings)

add_executable(dmoc-fuzz fuzz.cpp)
target_link_libraries(dmoc-fuzz PRIVATE dmoc_fuzz dmoc_allocation_counter_off dmoc_warnings)
