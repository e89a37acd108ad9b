# dr_add_test(NAME <name> SOURCES <src...> LABELS <label...> [LIBS <lib...>] [ARGS <arg...>]
#             [TIMEOUT <s>])
# Adds one plain-C test executable and registers it with ctest. Labels in use:
#   unit, sim, lcm, hil, target (see docs/architecture.md). A test passes by exiting 0.
function(dr_add_test)
  cmake_parse_arguments(T "" "NAME;TIMEOUT" "SOURCES;LABELS;LIBS;ARGS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE dr_warnings dr_testlib ${T_LIBS})
  target_include_directories(${T_NAME} PRIVATE ${PROJECT_SOURCE_DIR})
  add_test(NAME ${T_NAME} COMMAND ${T_NAME} ${T_ARGS})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 120)
  endif()
  set_tests_properties(${T_NAME} PROPERTIES LABELS "${T_LABELS}" TIMEOUT ${T_TIMEOUT})
endfunction()
