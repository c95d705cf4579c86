# The simulated vehicle: continuous dynamics, weather, onboard tracking controller. Its
# options header is transport-free (the config readers fill it without LCM).
add_library(dmoc_sim_options INTERFACE)
target_include_directories(dmoc_sim_options INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(dmoc_sim_options INTERFACE dmoc_core)
add_library(dmoc_sim STATIC src/simulator.cpp src/tracking_controller.cpp)
target_include_directories(dmoc_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(dmoc_sim PUBLIC dmoc_messages dmoc_sim_options PRIVATE dmoc_warnings)
