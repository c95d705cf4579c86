# Map making: DEMs and meshes to OcTrees (map use is planner/'s terrain and clearance).
find_package(octomap REQUIRED)
add_library(dmoc_terrain STATIC src/terrain.cpp)
target_include_directories(dmoc_terrain PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(dmoc_terrain SYSTEM PUBLIC ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(dmoc_terrain PUBLIC ${OCTOMAP_LIBRARIES} PRIVATE dmoc_warnings)
