find_package(benchmark REQUIRED)
add_executable(dmoc-bench-core core_bench.cpp)
target_link_libraries(dmoc-bench-core PRIVATE dmoc_core benchmark::benchmark dmoc_warnings)
