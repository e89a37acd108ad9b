# tools/fw: devreach-fw, the Linux firmware process (dr_app on hal/linux).
# dr_fw_lockstep: the experiment's lockstep over CAN (fw_lockstep.h), both sides of it, and the
# strict lockstep's bus-free decisions (fw_ls_sync.h: devreach-sim/devreach-fw --lockstep-strict).
add_library(dr_fw_lockstep STATIC fw_lockstep.c fw_ls_sync.c)
target_include_directories(dr_fw_lockstep PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dr_fw_lockstep PRIVATE dr_warnings)

add_executable(devreach-fw devreach_fw.c)
target_compile_definitions(devreach-fw PRIVATE _GNU_SOURCE)
# the experiment's configuration (--plant, --map-config, --seed: exp_can_core_cfg)
target_link_libraries(devreach-fw PRIVATE dr_app dr_hal_linux dr_hal_inproc dr_fw_lockstep
  dr_experiment dr_warnings)

# Its command line (label unit); the source mirrors this folder under tests/tools/fw/.
dr_add_test(NAME test_devreach_fw SOURCES ${PROJECT_SOURCE_DIR}/tests/tools/fw/test_devreach_fw.c
            LABELS unit ARGS $<TARGET_FILE:devreach-fw> TIMEOUT 30)
target_compile_definitions(test_devreach_fw PRIVATE _GNU_SOURCE)
add_dependencies(test_devreach_fw devreach-fw)

# devreach-operator-clear: the operator clear on LCM (DEVREACH_OPERATOR_CLEAR, docs/odrive.md).
add_executable(devreach-operator-clear devreach_operator_clear.c)
target_compile_definitions(devreach-operator-clear PRIVATE _GNU_SOURCE)
target_link_libraries(devreach-operator-clear PRIVATE dr_hal_linux dr_lcmtypes dr_warnings)
# The lockstep's control frames and fence port (label unit).
dr_add_test(NAME test_fw_lockstep SOURCES ${PROJECT_SOURCE_DIR}/tests/tools/fw/test_fw_lockstep.c
            LABELS unit LIBS dr_fw_lockstep dr_hal_inproc)
# The strict lockstep's decisions: tick rule, simulated-time periods, gaze fence, answers,
# progress watchdog (label unit).
dr_add_test(NAME test_fw_ls_sync SOURCES ${PROJECT_SOURCE_DIR}/tests/tools/fw/test_fw_ls_sync.c
            LABELS unit LIBS dr_fw_lockstep)
