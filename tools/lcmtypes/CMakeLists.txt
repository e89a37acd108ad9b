# LCM types of devreach (package devreach). lcm-gen makes, into the build tree:
#   dr_lcmtypes              C library (headers: #include "devreach_fixation_t.h", ...)
#   devreach_lcmtypes.jar    Java classes for lcm-spy and Java decoders (when javac exists)
#   python/devreach/         Python modules for tools/ scripts (PYTHONPATH=<build>/tools/lcmtypes/python)
find_program(LCM_GEN lcm-gen REQUIRED)
file(GLOB DR_LCM_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.lcm)
set(_cdir ${CMAKE_CURRENT_BINARY_DIR}/c)
set(_jdir ${CMAKE_CURRENT_BINARY_DIR}/java)
set(_pdir ${CMAKE_CURRENT_BINARY_DIR}/python)
set(_csrc "")
set(_jsrc "")
foreach(f ${DR_LCM_FILES})
  get_filename_component(n ${f} NAME_WE)
  list(APPEND _csrc ${_cdir}/devreach_${n}.c)
  list(APPEND _jsrc ${_jdir}/src/devreach/${n}.java)
endforeach()
add_custom_command(
  OUTPUT ${_csrc}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${_cdir}
  COMMAND ${LCM_GEN} -c --c-cpath ${_cdir} --c-hpath ${_cdir} ${DR_LCM_FILES}
  DEPENDS ${DR_LCM_FILES}
  COMMENT "lcm-gen -c devreach types")
add_library(dr_lcmtypes STATIC ${_csrc})
target_include_directories(dr_lcmtypes PUBLIC ${_cdir})
target_link_libraries(dr_lcmtypes PUBLIC PkgConfig::LCM)
set_target_properties(dr_lcmtypes PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_custom_command(
  OUTPUT ${_pdir}/devreach/__init__.py
  COMMAND ${CMAKE_COMMAND} -E make_directory ${_pdir}
  COMMAND ${LCM_GEN} -p --ppath ${_pdir} ${DR_LCM_FILES}
  DEPENDS ${DR_LCM_FILES}
  COMMENT "lcm-gen -p devreach types")
add_custom_target(dr_lcmtypes_python ALL DEPENDS ${_pdir}/devreach/__init__.py)
set(DR_LCMTYPES_PYTHONPATH ${_pdir} CACHE INTERNAL "PYTHONPATH of the generated LCM types")

find_package(Java COMPONENTS Development)
set(DR_LCM_JAR /usr/share/java/lcm.jar CACHE FILEPATH "lcm.jar of the system's LCM")
if(Java_JAVAC_EXECUTABLE AND EXISTS ${DR_LCM_JAR})
  set(_jar ${CMAKE_CURRENT_BINARY_DIR}/devreach_lcmtypes.jar)
  add_custom_command(
    OUTPUT ${_jar}
    COMMAND ${CMAKE_COMMAND} -E rm -rf ${_jdir}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${_jdir}/src ${_jdir}/classes
    COMMAND ${LCM_GEN} -j --jpath ${_jdir}/src ${DR_LCM_FILES}
    COMMAND ${Java_JAVAC_EXECUTABLE} -nowarn -cp ${DR_LCM_JAR} -d ${_jdir}/classes ${_jsrc}
    COMMAND ${Java_JAR_EXECUTABLE} cf ${_jar} -C ${_jdir}/classes .
    DEPENDS ${DR_LCM_FILES}
    COMMENT "lcm-gen -j and javac: devreach_lcmtypes.jar")
  add_custom_target(dr_lcmtypes_jar ALL DEPENDS ${_jar})
  set(DR_LCMTYPES_JAR ${_jar} CACHE INTERNAL "the devreach LCM types jar")
endif()
