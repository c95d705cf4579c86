# The daemon's transport-free core (dmoc-planner, playback tests, the fuzzer).
add_library(dmoc_daemon STATIC src/planner_service.cpp src/planner_service_inputs.cpp)
target_include_directories(dmoc_daemon PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(dmoc_daemon PUBLIC dmoc_messages dmoc_config dmoc_allocation_api
                                   PRIVATE dmoc_warnings)
