# LCM side: message checks and conversions, and dmoc's checked UDP receive path.
add_library(dmoc_messages STATIC src/messages.cpp src/safe_bus.cpp src/traffic.cpp)
target_include_directories(dmoc_messages PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(dmoc_messages PUBLIC dmoc_planner dmoc_lcmtypes PRIVATE dmoc_warnings)
