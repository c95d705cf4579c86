find_package(GTest REQUIRED)
include(GoogleTest)

# The suites are grouped into a few executables by the libraries they test; with the unity
# build (tools/scripts/setup) each group's files compile together, GoogleTest and Eigen
# parsed once per batch instead of once per file.
function(dmoc_test name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "" "SOURCES;LIBRARIES")
  add_executable(${name} ${arg_SOURCES})
  target_link_libraries(${name} PRIVATE dmoc_core GTest::gtest GTest::gtest_main dmoc_warnings
                                        dmoc_allocation_counter ${arg_LIBRARIES})
  # DMOC_TEST_MAP_CACHE: the suites that load the canyon share its built map (it is
  # written atomically; ScenarioConfig tests the cache itself).
  target_compile_definitions(${name} PRIVATE DMOC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             DMOC_TEST_MAP_CACHE="${PROJECT_BINARY_DIR}/tests/map-cache")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

# The core: SO(3), the helicopter, the integrator (10-17) and its derivatives.
dmoc_test(test_core SOURCES test_so3.cpp test_helicopter.cpp test_discrete_dynamics.cpp
                            test_discrete_hessians.cpp test_forward_simulation.cpp
                            test_allocation.cpp)
# The planner: transcriptions, the solver and its backends, rows, fields, separation.
dmoc_test(test_planner SOURCES test_planner.cpp test_constraint_rows.cpp test_transcriptions.cpp
                               test_defect_check.cpp test_backends.cpp test_resolution.cpp
                               test_distance_field.cpp test_turned_field.cpp
                               test_joint_reference.cpp test_separation.cpp test_real_time.cpp
                       LIBRARIES dmoc_planner)
# Configuration files, terrains and the scenarios flown over them.
dmoc_test(test_scenarios SOURCES test_vehicle_config.cpp test_scenario_config.cpp
                                 test_fleet_config.cpp test_terrain.cpp test_canyon.cpp
                                 test_ridges.cpp test_guide.cpp
                         LIBRARIES dmoc_planner dmoc_config dmoc_terrain yaml-cpp)
# The daemon, its messages, the simulator's controller, playback and hostile input.
dmoc_test(test_daemon SOURCES test_messages.cpp test_traffic.cpp test_fuzz.cpp
                              test_tracking_controller.cpp test_playback.cpp test_options.cpp
                              test_service_mode.cpp test_disturbance_estimator.cpp
                              test_bad_input.cpp test_field_corridor.cpp
                      LIBRARIES dmoc_daemon dmoc_sim dmoc_process dmoc_fuzz dmoc_config yaml-cpp)
# Receding-horizon flights and the joint reference of a fleet.
dmoc_test(test_flights SOURCES test_receding_horizon.cpp test_fleet_reference.cpp
                                test_impairment.cpp
                       LIBRARIES dmoc_sim dmoc_config dmoc_flight dmoc_fleet)
# Lockstep flights of the daemon's core with the simulated vehicle, ~70 s simulated at 1 kHz
# (Release only, as the soak: the sanitized build solves ~20x slower). The arrival flights:
# three canyon flights, ~80 s under the sanitizers; the window code they fly is sanitized by
# test_flights.
if(NOT CMAKE_BUILD_TYPE STREQUAL "Debug")
  dmoc_test(test_lockstep_flights SOURCES test_service_flight.cpp test_fleet.cpp test_arrival.cpp
                                  LIBRARIES dmoc_daemon dmoc_sim dmoc_fleet dmoc_config dmoc_flight)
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
  # The same in real time over an impaired LAN (dmoc-fleet-relay).
  add_test(NAME fleet_swap_over_an_impaired_lan
           COMMAND ${PROJECT_SOURCE_DIR}/tests/fleet_relay_test.sh $<TARGET_FILE_DIR:dmoc-planner>)
  set_tests_properties(fleet_swap_over_an_impaired_lan PROPERTIES SKIP_RETURN_CODE 77
                                                                  RUN_SERIAL TRUE TIMEOUT 120)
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
  # Four vehicles, random goals over 100 ms of delay and 10 % loss for a simulated minute.
  add_test(NAME fleet_soak_one_minute
           COMMAND dmoc-fleet-soak --vehicles 4 --minutes 1 --delay 100 --loss 10
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(fleet_soak_one_minute PROPERTIES TIMEOUT 300)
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
