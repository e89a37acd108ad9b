# Tests of firmware/app (label unit): the app on hal/inproc with fake ODrive drivers.
dr_add_test(NAME test_fw_app SOURCES test_fw_app.c LABELS unit LIBS dr_app dr_hal_inproc)
