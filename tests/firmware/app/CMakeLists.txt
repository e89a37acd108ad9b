# Tests of firmware/app (label unit): the app on hal/inproc with fake ODrive drivers.
dr_add_test(NAME test_fw_app SOURCES test_fw_app.c LABELS unit LIBS dr_app dr_hal_inproc)
# The recovery policy against the simulator's virtual ODrives (label unit: simulated time only).
dr_add_test(NAME test_recovery SOURCES test_recovery.c LABELS unit
            LIBS dr_app dr_hal_inproc dr_sim m)
