

add_library(dmoc_config STATIC config/vehicle_config.cpp config/scenario_config.cpp)
target_include_directories(dmoc_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/config)
target_link_libraries(dmoc_config PUBLIC dmoc_core dmoc_planner dmoc_terrain PRIVATE yaml-cpp dmoc_warnings)

add_executable(dmoc-simulate simulate_demo.cpp)
target_link_libraries(dmoc-simulate PRIVATE dmoc_core dmoc_config dmoc_warnings)

if(DMOC_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

add_executable(dmoc-solve solve.cpp)
target_link_libraries(dmoc-solve PRIVATE dmoc_planner dmoc_config dmoc_warnings)

find_package(octomap REQUIRED)
add_library(dmoc_terrain STATIC terrain/terrain.cpp)
target_include_directories(dmoc_terrain PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/terrain)
target_include_directories(dmoc_terrain SYSTEM PUBLIC ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(dmoc_terrain PUBLIC ${OCTOMAP_LIBRARIES} PRIVATE dmoc_warnings)

add_executable(dmoc-terrain terrain_tool.cpp)
target_link_libraries(dmoc-terrain PRIVATE dmoc_terrain dmoc_warnings)
