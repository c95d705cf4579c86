# The daemon's transport-free core (dmoc-planner, playback tests, the fuzzer).
add_library(dmoc_service STATIC src/planner_service.cpp)
target_include_directories(dmoc_service PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(dmoc_service PUBLIC dmoc_messages dmoc_config dmoc_allocation_api
                                   PRIVATE dmoc_warnings)
