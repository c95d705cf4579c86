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
  src/constraint_rows.cpp
  src/nlp.cpp
  src/nlp_inequalities.cpp
  src/nlp_boundary.cpp
  src/nlp_cost.cpp
  src/nlp_collocation.cpp
  src/nlp_hermite_simpson.cpp
  src/plan_shape.cpp
  src/kkt.cpp
  src/solver.cpp
  src/solver_steps.cpp
  src/solver_line_search.cpp
  src/solver_rti.cpp
  src/chart.cpp
  src/resolution.cpp
  src/coarse_to_fine.cpp
  src/ipopt_backend.cpp
  src/nlopt_backend.cpp
  src/distance_field.cpp
  src/clearance.cpp
  src/exact_check.cpp
  src/defect_check.cpp
  src/global_guide.cpp
  src/reintegrate.cpp
  src/receding_horizon.cpp
  src/receding_horizon_window.cpp)
add_library(dmoc::dmoc_planner ALIAS dmoc_planner)
target_include_directories(dmoc_planner PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                               $<INSTALL_INTERFACE:include>)
target_include_directories(dmoc_planner SYSTEM PUBLIC ${OCTOMAP_INCLUDE_DIRS})
target_include_directories(dmoc_planner SYSTEM PRIVATE ${DMOC_OMPL_INCLUDE_DIR})
target_link_libraries(dmoc_planner PUBLIC dmoc_core ${OCTOMAP_LIBRARIES} PRIVATE ${DMOC_LDL_LIBRARY} ${DMOC_AMD_LIBRARY} PkgConfig::IPOPT PkgConfig::CCD NLopt::nlopt ${DMOC_OMPL_LIBRARY}
                                                             $<BUILD_INTERFACE:dmoc_warnings>)
set_target_properties(dmoc_planner PROPERTIES POSITION_INDEPENDENT_CODE ON)
