# Tests of tools/ (label lcm): the lcm-spy launcher, the Java decoding path lcm-spy takes,
# lcm-logger/lcm-logplayer recipes, the plots from logs, candecode. The tools under test are
# Python, Java and shell, so their test drivers are Python (tests/tools/toolstest.py is their
# testlib) run in the project venv; the fixture publisher is C and links dr_lcmtypes.
# The experiment's tests (label unit and sim) live in experiment/ (engineer F).
add_subdirectory(experiment)
# devreach-head's tests (C++ on OpenCV, labels unit and sim): tests/tools/head/.
add_subdirectory(head)

add_executable(lcm_fixture_pub lcm_fixture_pub.c)
target_link_libraries(lcm_fixture_pub PRIVATE dr_warnings dr_lcmtypes m)

set(DR_VENV_PYTHON ${PROJECT_SOURCE_DIR}/.venv/bin/python CACHE FILEPATH
    "the project venv's python (tools/bootstrap), for the tools' tests")
if(NOT EXISTS ${DR_VENV_PYTHON})
  message(WARNING "tests/tools: ${DR_VENV_PYTHON} missing (run tools/bootstrap): no lcm tool tests")
  return()
endif()

set(_env
  DR_TOP=${PROJECT_SOURCE_DIR}
  DR_FIXTURE_PUB=$<TARGET_FILE:lcm_fixture_pub>
  DR_LCMTYPES_PYTHONPATH=${DR_LCMTYPES_PYTHONPATH}
  PYTHONPATH=${CMAKE_CURRENT_SOURCE_DIR}:${PROJECT_SOURCE_DIR}/tools/lcmlog:${DR_LCMTYPES_PYTHONPATH}
  MPLBACKEND=Agg)

# dr_tool_test(<name> [ENV k=v...]): tests/tools/<name>.py, label lcm, in its own folder.
function(dr_tool_test name)
  cmake_parse_arguments(A "" "" "ENV" ${ARGN})
  set(_wd ${CMAKE_CURRENT_BINARY_DIR}/${name}.d)
  file(MAKE_DIRECTORY ${_wd})
  add_test(NAME ${name} COMMAND ${DR_VENV_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/${name}.py
           WORKING_DIRECTORY ${_wd})
  set_tests_properties(${name} PROPERTIES LABELS lcm TIMEOUT 180
                       ENVIRONMENT "${_env};${A_ENV}")
endfunction()

# devreach-fw's telemetry through hal/linux/lcm_port.c, without a CAN bus.
if(TARGET dr_hal_linux)
  add_executable(fw_lcm_pub fw_lcm_pub.c)
  target_link_libraries(fw_lcm_pub PRIVATE dr_warnings dr_hal_linux)
  target_include_directories(fw_lcm_pub PRIVATE ${PROJECT_SOURCE_DIR})
  set(_fw_env DR_FW_LCM_PUB=$<TARGET_FILE:fw_lcm_pub>)
endif()

dr_tool_test(test_lcm_record)
dr_tool_test(test_lcmlog_plot)
dr_tool_test(test_candecode)

# Java: DecodeAll (the decoding path lcm-spy takes) and SpyProbe (reads lcm-spy's window).
if(DR_LCMTYPES_JAR AND Java_JAVAC_EXECUTABLE)
  set(_jc ${CMAKE_CURRENT_BINARY_DIR}/java)
  set(_probe ${CMAKE_CURRENT_BINARY_DIR}/spyprobe.jar)
  add_custom_command(
    OUTPUT ${_jc}/DecodeAll.class ${_probe}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${_jc}/decode ${_jc}/probe
    COMMAND ${Java_JAVAC_EXECUTABLE} -nowarn -cp ${DR_LCM_JAR}:${DR_LCMTYPES_JAR} -d ${_jc}
            ${CMAKE_CURRENT_SOURCE_DIR}/java/DecodeAll.java
    COMMAND ${Java_JAVAC_EXECUTABLE} -nowarn -d ${_jc}/probe
            ${CMAKE_CURRENT_SOURCE_DIR}/java/SpyProbe.java
    COMMAND ${CMAKE_COMMAND} -E echo "Premain-Class: SpyProbe" > ${_jc}/probe.mf
    COMMAND ${Java_JAR_EXECUTABLE} cfm ${_probe} ${_jc}/probe.mf -C ${_jc}/probe .
    DEPENDS java/DecodeAll.java java/SpyProbe.java dr_lcmtypes_jar
    COMMENT "javac: DecodeAll, SpyProbe (tests/tools/java)")
  add_custom_target(dr_tools_java_tests ALL DEPENDS ${_jc}/DecodeAll.class ${_probe})
  get_filename_component(_jbin ${Java_JAVAC_EXECUTABLE} DIRECTORY)
  set(_java ${_jbin}/java)
  if(NOT EXISTS ${_java})
    set(_java java)
  endif()
  dr_tool_test(test_lcm_java_decode ENV DR_JAVA=${_java} DR_LCM_JAR=${DR_LCM_JAR}
               DR_LCMTYPES_JAR=${DR_LCMTYPES_JAR} DR_JAVA_TEST_CLASSES=${_jc})
  dr_tool_test(test_lcm_spy ENV DR_LCMTYPES_JAR=${DR_LCMTYPES_JAR} DR_SPYPROBE_JAR=${_probe})
  set(_probe_env DR_SPYPROBE_JAR=${_probe})
  set(_java_env DR_JAVA=${_java} DR_LCM_JAR=${DR_LCM_JAR} DR_LCMTYPES_JAR=${DR_LCMTYPES_JAR}
                DR_JAVA_TEST_CLASSES=${_jc})
else()
  message(WARNING "tests/tools: no Java compiler or no types jar: no Java decoding / lcm-spy tests")
endif()

if(TARGET fw_lcm_pub)
  dr_tool_test(test_fw_lcm ENV ${_fw_env} ${_java_env})
endif()

# The real devreach-fw and devreach-sim on a vcan bus (tests/hil/hil-run: here or in its VM),
# watched with the tools: labels hil and lcm, skipped (77) when there is no way to a vcan bus.
if(TARGET devreach-fw AND TARGET devreach-sim)
  dr_tool_test(test_lcm_hil_session ENV DR_BUILD=${PROJECT_BINARY_DIR} ${_java_env}
               ${_probe_env})
  set_tests_properties(test_lcm_hil_session PROPERTIES LABELS "hil;lcm" TIMEOUT 420
                       SKIP_RETURN_CODE 77)
endif()
