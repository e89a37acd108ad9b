# tools/dbc: dr_dbcgen emits the DBCs from firmware/can/frames.def (the codec's tables):
#   tools/devreach.dbc (ODrive 0.6) and tools/devreach-odrive05.dbc (ODrive 0.5), nodes 0 and 1.
#   cmake --build <build> --target dr_dbc_update   regenerate the committed DBCs
#   test test_dbc_committed (unit)                 the committed DBCs equal the generated ones
add_executable(dr_dbcgen dbcgen.c)
target_link_libraries(dr_dbcgen PRIVATE dr_can dr_warnings)
add_custom_target(dr_dbc_update
  COMMAND dr_dbcgen ${PROJECT_SOURCE_DIR}/tools/devreach.dbc
  COMMAND dr_dbcgen --odrive 0.5 ${PROJECT_SOURCE_DIR}/tools/devreach-odrive05.dbc
  COMMENT "dr_dbcgen: tools/devreach.dbc, tools/devreach-odrive05.dbc from frames.def" VERBATIM)
add_test(NAME test_dbc_committed
         COMMAND sh -c "$0 --check $1 && $0 --odrive 0.5 --check $2"
                 $<TARGET_FILE:dr_dbcgen> ${PROJECT_SOURCE_DIR}/tools/devreach.dbc
                 ${PROJECT_SOURCE_DIR}/tools/devreach-odrive05.dbc)
set_tests_properties(test_dbc_committed PROPERTIES LABELS unit TIMEOUT 30)
