# tools/dbc: dr_dbcgen emits tools/devreach.dbc from firmware/can/frames.def (the codec's tables).
#   cmake --build <build> --target dr_dbc_update   regenerate the committed tools/devreach.dbc
#   test test_dbc_committed (unit)                 the committed DBC equals the generated one
add_executable(dr_dbcgen dbcgen.c)
target_link_libraries(dr_dbcgen PRIVATE dr_can dr_warnings)
add_custom_target(dr_dbc_update
  COMMAND dr_dbcgen ${PROJECT_SOURCE_DIR}/tools/devreach.dbc
  COMMENT "dr_dbcgen: tools/devreach.dbc from firmware/can/frames.def" VERBATIM)
add_test(NAME test_dbc_committed
         COMMAND dr_dbcgen --check ${PROJECT_SOURCE_DIR}/tools/devreach.dbc)
set_tests_properties(test_dbc_committed PROPERTIES LABELS unit TIMEOUT 30)
