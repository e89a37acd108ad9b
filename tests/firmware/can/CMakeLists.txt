# Tests of firmware/can (label unit).
dr_add_test(NAME test_f32 SOURCES test_f32.c LABELS unit LIBS dr_can m)
dr_add_test(NAME test_frames SOURCES test_frames.c LABELS unit LIBS dr_can m)
dr_add_test(NAME test_odrive SOURCES test_odrive.c LABELS unit LIBS dr_can m)
dr_add_test(NAME test_drv SOURCES test_drv.c LABELS unit LIBS dr_can)

# The DBC against the firmware's encoders: frames_dump prints frames (candump -L) and the values
# they stand for; the cantools script decodes them with tools/devreach.dbc (label unit).
add_executable(dr_frames_dump frames_dump.c)
target_link_libraries(dr_frames_dump PRIVATE dr_can dr_warnings m)
target_include_directories(dr_frames_dump PRIVATE ${PROJECT_SOURCE_DIR})
set(DR_VENV_PY ${PROJECT_SOURCE_DIR}/.venv/bin/python)
if(EXISTS ${DR_VENV_PY})
  add_test(NAME test_dbc_cantools
           COMMAND ${DR_VENV_PY} ${CMAKE_CURRENT_SOURCE_DIR}/test_dbc_cantools.py
                   ${PROJECT_SOURCE_DIR}/tools/devreach.dbc $<TARGET_FILE:dr_frames_dump>)
  set_tests_properties(test_dbc_cantools PROPERTIES LABELS unit TIMEOUT 60)
  add_test(NAME test_dbc_cantools_05
           COMMAND ${DR_VENV_PY} ${CMAKE_CURRENT_SOURCE_DIR}/test_dbc_cantools.py
                   ${PROJECT_SOURCE_DIR}/tools/devreach-odrive05.dbc $<TARGET_FILE:dr_frames_dump>
                   0.5)
  set_tests_properties(test_dbc_cantools_05 PROPERTIES LABELS unit TIMEOUT 60)
  # devreach against a reference written from ODrive's published CANSimple (0.5 and 0.6)
  add_test(NAME test_odrive_crossdecode
           COMMAND ${DR_VENV_PY} ${CMAKE_CURRENT_SOURCE_DIR}/test_odrive_crossdecode.py
                   $<TARGET_FILE:dr_frames_dump>)
  set_tests_properties(test_odrive_crossdecode PROPERTIES LABELS unit TIMEOUT 60)
else()
  message(WARNING "tests/firmware/can: ${DR_VENV_PY} missing (run tools/bootstrap): no cantools test")
endif()
