# LCM message types (package dmoc), generated at build time: C++ and Python (for
# tools/scripts/goal_client.py) by default, Java with -DDMOC_LCM_JAVA=ON (or `lcm-gen -j` by hand).
find_program(LCM_GEN lcm-gen REQUIRED)
option(DMOC_LCM_JAVA "Generate the Java sources of the message types" OFF)

file(GLOB DMOC_LCM_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.lcm)
set(DMOC_LCM_CPP_DIR ${CMAKE_CURRENT_BINARY_DIR}/cpp)
set(generated)
foreach(file ${DMOC_LCM_FILES})
  get_filename_component(name ${file} NAME_WE)
  list(APPEND generated ${DMOC_LCM_CPP_DIR}/dmoc/${name}.hpp)
endforeach()
add_custom_command(
  OUTPUT ${generated}
  COMMAND ${LCM_GEN} -x --cpp-hpath ${DMOC_LCM_CPP_DIR} ${DMOC_LCM_FILES}
  DEPENDS ${DMOC_LCM_FILES}
  COMMENT "lcm-gen: C++ message types")
add_custom_target(dmoc_lcmtypes_cpp DEPENDS ${generated})

add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/python/dmoc/__init__.py
                   COMMAND ${LCM_GEN} -p --ppath ${CMAKE_CURRENT_BINARY_DIR}/python ${DMOC_LCM_FILES}
                   DEPENDS ${DMOC_LCM_FILES} COMMENT "lcm-gen: Python message types")
add_custom_target(dmoc_lcmtypes_python ALL DEPENDS ${CMAKE_CURRENT_BINARY_DIR}/python/dmoc/__init__.py)
if(DMOC_LCM_JAVA)
  add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/java/dmoc/plan_t.java
                     COMMAND ${LCM_GEN} -j --jpath ${CMAKE_CURRENT_BINARY_DIR}/java ${DMOC_LCM_FILES}
                     DEPENDS ${DMOC_LCM_FILES} COMMENT "lcm-gen: Java message types")
  add_custom_target(dmoc_lcmtypes_java ALL DEPENDS ${CMAKE_CURRENT_BINARY_DIR}/java/dmoc/plan_t.java)
endif()

find_package(PkgConfig REQUIRED)
pkg_check_modules(LCM REQUIRED IMPORTED_TARGET lcm)
add_library(dmoc_lcmtypes INTERFACE)
add_dependencies(dmoc_lcmtypes dmoc_lcmtypes_cpp)
target_include_directories(dmoc_lcmtypes SYSTEM INTERFACE ${DMOC_LCM_CPP_DIR})
target_link_libraries(dmoc_lcmtypes INTERFACE PkgConfig::LCM)
# LCM's C++ callback trampolines (lcm-cpp-impl.hpp) trip UBSan's vptr check; the rest of
# UBSan and ASan stay on for code that uses LCM.
target_compile_options(dmoc_lcmtypes INTERFACE $<$<CONFIG:Debug>:-fno-sanitize=vptr>)
