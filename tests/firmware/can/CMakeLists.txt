# Tests of firmware/can (label unit).
dr_add_test(NAME test_f32 SOURCES test_f32.c LABELS unit LIBS dr_can m)
dr_add_test(NAME test_frames SOURCES test_frames.c LABELS unit LIBS dr_can m)
dr_add_test(NAME test_odrive SOURCES test_odrive.c LABELS unit LIBS dr_can m)
dr_add_test(NAME test_drv SOURCES test_drv.c LABELS unit LIBS dr_can)
