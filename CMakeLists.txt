cmake_minimum_required(VERSION 3.18)
project(dmoc VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(DMOC_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" ON)
option(DMOC_NATIVE "Tune for the build machine (-march=native); off for portable binaries" OFF)
option(DMOC_BUILD_TESTS "Build the GoogleTest suite" ON)
option(DMOC_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)

add_library(dmoc_warnings INTERFACE)
target_compile_options(dmoc_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                                               $<$<BOOL:${DMOC_WARNINGS_AS_ERRORS}>:-Werror>)
if(DMOC_NATIVE)
  target_compile_options(dmoc_warnings INTERFACE -march=native)
endif()

# Debug builds run under AddressSanitizer and UndefinedBehaviorSanitizer, at -O1 so that
# Eigen-heavy tests stay fast enough for CI.
set(DMOC_SANITIZE_FLAGS -O1 -fsanitize=address,undefined -fno-omit-frame-pointer
                        -fno-sanitize-recover=undefined)
add_compile_options("$<$<CONFIG:Debug>:${DMOC_SANITIZE_FLAGS}>")
add_link_options("$<$<CONFIG:Debug>:${DMOC_SANITIZE_FLAGS}>")

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)

add_subdirectory(core)
add_subdirectory(planner)
add_subdirectory(lcmtypes)
add_subdirectory(tools)

if(DMOC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# Exported package: find_package(dmoc) gives dmoc::dmoc_core and dmoc::dmoc_planner (the
# planner without LCM, to embed in another process).
include(CMakePackageConfigHelpers)
include(GNUInstallDirs)
install(TARGETS dmoc_core dmoc_planner dmoc_warnings EXPORT dmocTargets)
install(DIRECTORY core/include/ planner/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT dmocTargets NAMESPACE dmoc:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/dmoc)
configure_package_config_file(tools/cmake/dmocConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/dmocConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/dmoc)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/dmocConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/dmocConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/dmocConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/dmoc)
