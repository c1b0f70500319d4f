# ffrig_lcmtypes: the rig's LCM message types, generated from *.lcm at build time by lcm-gen
# (Debian's LCM 1.3.1 ships no CMake package, so the rules are here). C++ headers for the rig;
# a Java jar (compiled against Debian's lcm.jar) so that lcm-spy decodes every channel:
#   CLASSPATH=build/lcmtypes/ffrig_lcmtypes.jar lcm-spy
find_program(LCM_GEN lcm-gen REQUIRED)
find_path(LCM_INCLUDE_DIR lcm/lcm-cpp.hpp REQUIRED)
find_library(LCM_LIBRARY lcm REQUIRED)

file(GLOB FFRIG_LCM_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.lcm)
set(gen_dir ${CMAKE_CURRENT_BINARY_DIR}/include)
set(headers "")
set(java_sources "")
foreach(f ${FFRIG_LCM_FILES})
  get_filename_component(name ${f} NAME_WE)
  list(APPEND headers ${gen_dir}/ffrig_lcm/${name}.hpp)
  list(APPEND java_sources ${CMAKE_CURRENT_BINARY_DIR}/java/ffrig_lcm/${name}.java)
endforeach()

add_custom_command(
  OUTPUT ${headers}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${gen_dir}
  COMMAND ${LCM_GEN} --cpp --cpp-std c++11 --cpp-hpath ${gen_dir} ${FFRIG_LCM_FILES}
  DEPENDS ${FFRIG_LCM_FILES}
  COMMENT "lcm-gen: C++ headers of ffrig_lcm"
  VERBATIM)
add_custom_target(ffrig_lcmtypes_cpp DEPENDS ${headers})

# Header-only: the generated types plus liblcm.
add_library(ffrig_lcmtypes INTERFACE)
add_dependencies(ffrig_lcmtypes ffrig_lcmtypes_cpp)
target_include_directories(ffrig_lcmtypes SYSTEM INTERFACE $<BUILD_INTERFACE:${gen_dir}>
                           $<BUILD_INTERFACE:${LCM_INCLUDE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# Installed, liblcm is found by name on the system's library path (no build machine's path).
target_link_libraries(ffrig_lcmtypes INTERFACE $<BUILD_INTERFACE:${LCM_LIBRARY}> $<INSTALL_INTERFACE:lcm>)
# The generated headers, for other programs on the bus (a bridge to a real stage, say).
install(DIRECTORY ${gen_dir}/ffrig_lcm DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT dev)

# The Java message types for lcm-spy (FFRIG_JAVA, top level): required, never dropped quietly.
if(FFRIG_JAVA)
  set(jar_file ${CMAKE_CURRENT_BINARY_DIR}/ffrig_lcmtypes.jar)
  add_custom_command(
    OUTPUT ${jar_file}
    COMMAND ${CMAKE_COMMAND} -E remove_directory ${CMAKE_CURRENT_BINARY_DIR}/java
    COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/java
    COMMAND ${LCM_GEN} --java --jpath ${CMAKE_CURRENT_BINARY_DIR}/java ${FFRIG_LCM_FILES}
    COMMAND ${JAVAC} -nowarn -source 8 -target 8 -cp ${LCM_JAR} -d ${CMAKE_CURRENT_BINARY_DIR}/java/classes ${java_sources}
    COMMAND ${JAR} cf ${jar_file} -C ${CMAKE_CURRENT_BINARY_DIR}/java/classes .
    DEPENDS ${FFRIG_LCM_FILES}
    COMMENT "lcm-gen + javac: ffrig_lcmtypes.jar for lcm-spy"
    VERBATIM)
  add_custom_target(ffrig_lcmtypes_jar ALL DEPENDS ${jar_file})
  install(FILES ${jar_file} DESTINATION ${CMAKE_INSTALL_DATADIR}/java COMPONENT runtime)
endif()
