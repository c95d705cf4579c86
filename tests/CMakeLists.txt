find_package(GTest REQUIRED)
include(GoogleTest)

function(dmoc_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE dmoc_core GTest::gtest GTest::gtest_main dmoc_warnings
                                        dmoc_allocation_counter)
  # DMOC_TEST_MAP_CACHE: the suites that load the canyon share its built map (it is
  # written atomically; ScenarioConfig tests the cache itself).
  target_compile_definitions(${name} PRIVATE DMOC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             DMOC_TEST_MAP_CACHE="${PROJECT_BINARY_DIR}/tests/map-cache")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

dmoc_test(test_so3 test_so3.cpp)
dmoc_test(test_helicopter test_helicopter.cpp)
dmoc_test(test_discrete_dynamics test_discrete_dynamics.cpp)
dmoc_test(test_discrete_hessians test_discrete_hessians.cpp)
dmoc_test(test_forward_simulation test_forward_simulation.cpp)
dmoc_test(test_allocation test_allocation.cpp)
dmoc_test(test_vehicle_config test_vehicle_config.cpp)
target_link_libraries(test_vehicle_config PRIVATE dmoc_config)
dmoc_test(test_planner test_planner.cpp)
target_link_libraries(test_planner PRIVATE dmoc_planner)
dmoc_test(test_constraint_rows test_constraint_rows.cpp)
target_link_libraries(test_constraint_rows PRIVATE dmoc_planner)
dmoc_test(test_transcriptions test_transcriptions.cpp)
target_link_libraries(test_transcriptions PRIVATE dmoc_planner)
dmoc_test(test_defect_check test_defect_check.cpp)
target_link_libraries(test_defect_check PRIVATE dmoc_planner)
dmoc_test(test_backends test_backends.cpp)
target_link_libraries(test_backends PRIVATE dmoc_planner)
dmoc_test(test_resolution test_resolution.cpp)
target_link_libraries(test_resolution PRIVATE dmoc_planner)
dmoc_test(test_scenario_config test_scenario_config.cpp)
target_link_libraries(test_scenario_config PRIVATE dmoc_planner dmoc_config)
dmoc_test(test_fleet_config test_fleet_config.cpp)
target_link_libraries(test_fleet_config PRIVATE dmoc_config)
dmoc_test(test_distance_field test_distance_field.cpp)
dmoc_test(test_turned_field test_turned_field.cpp)
target_link_libraries(test_turned_field PRIVATE dmoc_planner)
target_link_libraries(test_distance_field PRIVATE dmoc_planner)
dmoc_test(test_terrain test_terrain.cpp)
target_link_libraries(test_terrain PRIVATE dmoc_planner dmoc_terrain)
dmoc_test(test_canyon test_canyon.cpp)
target_link_libraries(test_canyon PRIVATE dmoc_planner dmoc_config yaml-cpp)
dmoc_test(test_ridges test_ridges.cpp)
target_link_libraries(test_ridges PRIVATE dmoc_planner dmoc_config yaml-cpp)
dmoc_test(test_guide test_guide.cpp)
target_link_libraries(test_guide PRIVATE dmoc_planner dmoc_config yaml-cpp)
dmoc_test(test_field_corridor test_field_corridor.cpp)
target_link_libraries(test_field_corridor PRIVATE dmoc_daemon dmoc_planner dmoc_config yaml-cpp)
dmoc_test(test_messages test_messages.cpp)
target_link_libraries(test_messages PRIVATE dmoc_sim dmoc_process)
dmoc_test(test_joint_reference test_joint_reference.cpp)
target_link_libraries(test_joint_reference PRIVATE dmoc_planner)
dmoc_test(test_separation test_separation.cpp)
target_link_libraries(test_separation PRIVATE dmoc_planner)
dmoc_test(test_traffic test_traffic.cpp)
target_link_libraries(test_traffic PRIVATE dmoc_messages)
dmoc_test(test_fuzz test_fuzz.cpp)
target_link_libraries(test_fuzz PRIVATE dmoc_fuzz)
dmoc_test(test_tracking_controller test_tracking_controller.cpp)
target_link_libraries(test_tracking_controller PRIVATE dmoc_sim)
dmoc_test(test_real_time test_real_time.cpp)
target_link_libraries(test_real_time PRIVATE dmoc_planner)
dmoc_test(test_receding_horizon test_receding_horizon.cpp)
target_link_libraries(test_receding_horizon PRIVATE dmoc_sim dmoc_config dmoc_flight)
dmoc_test(test_playback test_playback.cpp)
target_link_libraries(test_playback PRIVATE dmoc_daemon dmoc_process)
# Options, the service's modes and the disturbance estimator: one executable (one link).
dmoc_test(test_parts test_options.cpp test_service_mode.cpp test_disturbance_estimator.cpp)
target_link_libraries(test_parts PRIVATE dmoc_daemon)
dmoc_test(test_fleet_reference test_fleet_reference.cpp)
target_link_libraries(test_fleet_reference PRIVATE dmoc_fleet)
dmoc_test(test_bad_input test_bad_input.cpp)
target_link_libraries(test_bad_input PRIVATE dmoc_daemon)
# Lockstep flights of the daemon's core with the simulated vehicle, ~70 s simulated at 1 kHz
# (Release only, as the soak: the sanitized build solves ~20x slower).
if(NOT CMAKE_BUILD_TYPE STREQUAL "Debug")
  dmoc_test(test_service_flight test_service_flight.cpp)
  target_link_libraries(test_service_flight PRIVATE dmoc_daemon dmoc_sim)
  dmoc_test(test_fleet test_fleet.cpp)
  target_link_libraries(test_fleet PRIVATE dmoc_fleet)
  # Three canyon flights, ~80 s under the sanitizers; the window code they fly is
  # sanitized by test_receding_horizon's flights.
  dmoc_test(test_arrival test_arrival.cpp)
  target_link_libraries(test_arrival PRIVATE dmoc_sim dmoc_config dmoc_flight)
endif()

# Processes over udpm in a private network namespace (tools/scripts/flight); serial, since it
# measures rates in real time.
if(CMAKE_BUILD_TYPE STREQUAL "Debug")
  # Sanitized builds solve ~20x slower: smaller problems at 5 Hz, with room for them.
  set(DMOC_PROCESS_MIN_PLAN_HZ 2)
  set(DMOC_PROCESS_PLANNER_ARGS "--rate 5 --full-N 32 --horizon-N 20 --deadline 0.15 --full-deadline 30")
else()
  set(DMOC_PROCESS_MIN_PLAN_HZ 15)
  set(DMOC_PROCESS_PLANNER_ARGS "")
endif()
add_test(NAME process_flight_over_udpm
         COMMAND ${PROJECT_SOURCE_DIR}/tests/process_test.sh $<TARGET_FILE_DIR:dmoc-planner>
                 ${DMOC_PROCESS_MIN_PLAN_HZ} "${DMOC_PROCESS_PLANNER_ARGS}")
set_tests_properties(process_flight_over_udpm PROPERTIES SKIP_RETURN_CODE 77 RUN_SERIAL TRUE
                                                         TIMEOUT 180)
add_test(NAME hostile_datagrams_over_udpm
         COMMAND ${PROJECT_SOURCE_DIR}/tests/hostile_datagrams_test.sh $<TARGET_FILE_DIR:dmoc-planner>
                 ${DMOC_PROCESS_MIN_PLAN_HZ} "${DMOC_PROCESS_PLANNER_ARGS}")
set_tests_properties(hostile_datagrams_over_udpm PROPERTIES SKIP_RETURN_CODE 77 RUN_SERIAL TRUE
                                                            TIMEOUT 180)
# Planner killed mid-flight and restarted, then the simulator: real time, the full-size
# problem (Release only: the sanitized build is too slow to fly the canyon in real time).
if(NOT CMAKE_BUILD_TYPE STREQUAL "Debug")
  add_test(NAME restarts_over_udpm
           COMMAND ${PROJECT_SOURCE_DIR}/tests/restart_test.sh $<TARGET_FILE_DIR:dmoc-planner>)
  set_tests_properties(restarts_over_udpm PROPERTIES SKIP_RETURN_CODE 77 RUN_SERIAL TRUE
                                                     TIMEOUT 240)
  # Two vehicles swap places over udpm across a bridge of namespaces (tools/scripts/fleet).
  add_test(NAME fleet_swap_over_udpm
           COMMAND ${PROJECT_SOURCE_DIR}/tests/fleet_test.sh $<TARGET_FILE_DIR:dmoc-planner>)
  set_tests_properties(fleet_swap_over_udpm PROPERTIES SKIP_RETURN_CODE 77 RUN_SERIAL TRUE
                                                       TIMEOUT 120)
endif()
# Release only, as dmoc-study (both run it): the sanitized build skips them (plots are
# Python's; the study's orders are the maths the core and planner suites run sanitized).
if(NOT CMAKE_BUILD_TYPE STREQUAL "Debug")
  add_test(NAME plots_are_written
           COMMAND ${PROJECT_SOURCE_DIR}/tests/plots_test.sh $<TARGET_FILE_DIR:dmoc-solve>)
  add_test(NAME study_resolution_orders
           COMMAND ${PROJECT_SOURCE_DIR}/tests/study_resolution_test.sh $<TARGET_FILE_DIR:dmoc-study>)
endif()
add_test(NAME solve_json_is_valid
         COMMAND ${PROJECT_SOURCE_DIR}/tests/solve_json_test.sh $<TARGET_FILE_DIR:dmoc-solve>)
add_test(NAME python_client_over_udpm
         COMMAND ${PROJECT_SOURCE_DIR}/tests/python_client_test.sh $<TARGET_FILE_DIR:dmoc-planner>
                 "${DMOC_PROCESS_PLANNER_ARGS}")
set_tests_properties(python_client_over_udpm PROPERTIES SKIP_RETURN_CODE 77 RUN_SERIAL TRUE
                                                        TIMEOUT 120)

# Flights over a user's DEM in one command (tools/dmoc fly, over udpm in a namespace): 2 m
# and 10 m posts.
# Release only: dmoc-terrain is not built in the sanitized configuration.
if(NOT CMAKE_BUILD_TYPE STREQUAL "Debug")
  add_test(NAME dem_fly_over_udpm
           COMMAND ${PROJECT_SOURCE_DIR}/tests/dem_fly_test.sh $<TARGET_FILE_DIR:dmoc-planner>)
  set_tests_properties(dem_fly_over_udpm PROPERTIES SKIP_RETURN_CODE 77 RUN_SERIAL TRUE
                                                    TIMEOUT 420)
endif()

# The soak, short (2 simulated minutes; `tools/dmoc soak` runs the hour): no invalid plan,
# every goal reached. Release only (the sanitized build solves ~20x slower).
if(NOT CMAKE_BUILD_TYPE STREQUAL "Debug" AND DMOC_BUILD_BENCHMARKS)
  add_test(NAME soak_two_minutes COMMAND dmoc-soak config/scenarios/canyon.yaml --minutes 2
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(soak_two_minutes PROPERTIES TIMEOUT 300)
endif()

# find_package(dmoc) from an install, in an out-of-tree project (Release: the sanitized
# Debug libraries would need the sanitizer runtime in the consumer too).
if(NOT CMAKE_BUILD_TYPE STREQUAL "Debug")
  add_test(NAME out_of_tree_consumer
           COMMAND ${PROJECT_SOURCE_DIR}/tests/consumer_test.sh ${PROJECT_BINARY_DIR})
  set_tests_properties(out_of_tree_consumer PROPERTIES TIMEOUT 300)
endif()

# Scripts' JSON (tools/scripts/stress, tools/scripts/flight) and the planner's layers (tools -> planner ->
# core; inside planner, each layer only on those below it).
add_test(NAME scripts_write_valid_json COMMAND ${PROJECT_SOURCE_DIR}/tests/scripts_json_test.sh)
add_test(NAME includes_point_down_the_layers
         COMMAND ${PROJECT_SOURCE_DIR}/tools/scripts/check_layers.py ${PROJECT_SOURCE_DIR})
