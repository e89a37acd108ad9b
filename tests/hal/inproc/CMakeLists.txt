# Tests of hal/inproc (label unit).
dr_add_test(NAME test_can_bus SOURCES test_can_bus.c LABELS unit LIBS dr_hal_inproc)
dr_add_test(NAME test_storage_mem SOURCES test_storage_mem.c LABELS unit LIBS dr_hal_inproc)
dr_add_test(NAME test_inproc_queues SOURCES test_inproc_queues.c LABELS unit LIBS dr_hal_inproc)
