# Tests of hal/linux: SocketCAN without a kernel and files (unit); LCM over memq and udpm (lcm).
dr_add_test(NAME test_can_socketcan SOURCES test_can_socketcan.c LABELS unit LIBS dr_hal_linux)
dr_add_test(NAME test_storage_file SOURCES test_storage_file.c LABELS unit
            LIBS dr_hal_linux dr_core)
dr_add_test(NAME test_lcm_port_memq SOURCES test_lcm_port.c LABELS lcm LIBS dr_hal_linux
            ARGS "memq://" TIMEOUT 30)
add_test(NAME test_lcm_port_udpm COMMAND test_lcm_port_memq "udpm://239.255.76.67:7667?ttl=0")
set_tests_properties(test_lcm_port_udpm PROPERTIES LABELS lcm TIMEOUT 30)
dr_add_test(NAME test_clock_posix SOURCES test_clock_posix.c LABELS unit LIBS dr_hal_linux)
dr_add_test(NAME test_log_stderr SOURCES test_log_stderr.c LABELS unit LIBS dr_hal_linux)
foreach(t test_can_socketcan test_storage_file test_lcm_port_memq test_clock_posix)
  target_compile_definitions(${t} PRIVATE _GNU_SOURCE)
endforeach()
# A hostile sender on DEVREACH_FIXATION against the experiment's closed loop (issue 20).
if(TARGET dr_experiment AND TARGET dr_sim)
  dr_add_test(NAME test_lcm_hostile SOURCES test_lcm_hostile.c LABELS lcm
              LIBS dr_hal_linux dr_experiment dr_app dr_sim dr_hal_inproc m TIMEOUT 300)
endif()
