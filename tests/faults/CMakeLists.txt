# tests/faults: fault injection (lost, late, repeated and corrupted CAN frames on the in-process
# bus) and power loss during a map save.
if(TARGET dr_hal_linux)
  dr_add_test(NAME test_power_loss SOURCES test_power_loss.c LABELS unit
              LIBS dr_core dr_hal_inproc dr_hal_linux TIMEOUT 300)
endif()
