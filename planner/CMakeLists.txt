find_library(DMOC_LDL_LIBRARY ldl REQUIRED)
find_library(DMOC_AMD_LIBRARY amd REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
find_package(NLopt REQUIRED)
find_package(octomap REQUIRED)
pkg_check_modules(CCD REQUIRED IMPORTED_TARGET ccd)
# OMPL by hand: its pkg-config file forces -std=c++14, and Debian's CMake config names
# Boost development libraries that libompl-dev does not install (libompl.so links them).
find_path(DMOC_OMPL_INCLUDE_DIR ompl/config.h PATH_SUFFIXES ompl-1.5 REQUIRED)
find_library(DMOC_OMPL_LIBRARY ompl REQUIRED)

add_library(dmoc_planner
  src/map/distance_field.cpp
  src/problem/constraint_rows.cpp
  src/problem/neighbours.cpp
  src/problem/plan_shape.cpp
  src/problem/problem.cpp
  src/problem/reintegrate.cpp
  src/problem/trajectory_sampling.cpp
  src/transcription/clearance.cpp
  src/transcription/nlp.cpp
  src/transcription/nlp_boundary.cpp
  src/transcription/nlp_collocation.cpp
  src/transcription/nlp_cost.cpp
  src/transcription/nlp_envelope.cpp
  src/transcription/nlp_reference.cpp
  src/transcription/nlp_hermite_simpson.cpp
  src/transcription/nlp_inequalities.cpp
  src/transcription/solve_profile.cpp
  src/solver/kkt.cpp
  src/solver/solver.cpp
  src/solver/solver_line_search.cpp
  src/solver/solver_rti.cpp
  src/solver/solver_steps.cpp
  src/solver/reference/chart.cpp
  src/solver/reference/ipopt_backend.cpp
  src/solver/reference/joint_ipopt.cpp
  src/solver/reference/joint_nlp.cpp
  src/solver/reference/nlopt_backend.cpp
  src/verify/defect_check.cpp
  src/verify/exact_check.cpp
  src/verify/separation_check.cpp
  src/guide/global_guide.cpp
  src/refine/coarse_to_fine.cpp
  src/refine/exact_repair.cpp
  src/refine/multiplier_resampling.cpp
  src/horizon/disturbance_estimator.cpp
  src/horizon/receding_horizon.cpp
  src/horizon/receding_horizon_setup.cpp
  src/horizon/receding_horizon_window.cpp)
add_library(dmoc::dmoc_planner ALIAS dmoc_planner)
target_include_directories(dmoc_planner PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                               $<INSTALL_INTERFACE:include>)
target_include_directories(dmoc_planner SYSTEM PUBLIC ${OCTOMAP_INCLUDE_DIRS})
target_include_directories(dmoc_planner SYSTEM PRIVATE ${DMOC_OMPL_INCLUDE_DIR})
target_link_libraries(dmoc_planner PUBLIC dmoc_core ${OCTOMAP_LIBRARIES} PRIVATE ${DMOC_LDL_LIBRARY} ${DMOC_AMD_LIBRARY} PkgConfig::IPOPT PkgConfig::CCD NLopt::nlopt ${DMOC_OMPL_LIBRARY}
                                                             $<BUILD_INTERFACE:dmoc_warnings>)
set_target_properties(dmoc_planner PROPERTIES POSITION_INDEPENDENT_CODE ON)
# Eigen and the standard headers every layer uses, parsed once.
target_precompile_headers(dmoc_planner PRIVATE <Eigen/Core> <Eigen/Geometry> <algorithm> <cmath> <vector> <functional> <span>)
