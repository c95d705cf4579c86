# How a flown path ends against its plan (arrival, settling, sink, heading): plain data, no
# transport, shared by the flight report, the soak and the tests.
add_library(dmoc_flight STATIC src/end_game.cpp)
target_include_directories(dmoc_flight PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(dmoc_flight PUBLIC dmoc_core PRIVATE dmoc_warnings)
