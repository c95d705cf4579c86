# The in-repo fuzzer's targets (tests/test_fuzz.cpp runs a deterministic corpus;
# dmoc-fuzz, a bench, runs long).
add_library(dmoc_fuzz STATIC src/fuzz_targets.cpp)
target_include_directories(dmoc_fuzz PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(dmoc_fuzz PUBLIC dmoc_daemon dmoc_sim PRIVATE dmoc_process dmoc_warnings)
