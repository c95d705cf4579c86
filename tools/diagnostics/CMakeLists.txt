# Counts heap allocations by interposing operator new and malloc (tests, benchmarks); the
# daemon links the non-counting implementation unless DMOC_COUNT_ALLOCATIONS is on.
add_library(dmoc_allocation_api INTERFACE)
target_include_directories(dmoc_allocation_api INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
add_library(dmoc_allocation_counter OBJECT src/allocation_counter.cpp)
target_link_libraries(dmoc_allocation_counter PUBLIC dmoc_allocation_api PRIVATE dmoc_warnings)
add_library(dmoc_allocation_counter_off OBJECT src/allocation_counter_off.cpp)
target_link_libraries(dmoc_allocation_counter_off PUBLIC dmoc_allocation_api PRIVATE dmoc_warnings)
