# tests/faults: fault injection (lost, late, repeated and corrupted CAN frames on the in-process
# bus, lost fixations) and power loss during a map save.
if(TARGET dr_hal_linux)
  dr_add_test(NAME test_power_loss SOURCES test_power_loss.c LABELS unit
              LIBS dr_core dr_hal_inproc dr_hal_linux TIMEOUT 300)
  # every byte boundary of the full 32 x 32 map's save (issue 20): minutes in a Debug build,
  # run it in the release preset (ctest --preset release -R power_loss_full)
  add_test(NAME test_power_loss_full COMMAND test_power_loss --full)
  set_tests_properties(test_power_loss_full PROPERTIES LABELS sim TIMEOUT 900)
endif()

# Fault injection on the closed loop (label sim): one test per fault (CAN frames dropped,
# delayed, duplicated, corrupted; fixations lost), all against the fault-free figure that
# test_faults_none writes (a ctest fixture).
if(TARGET dr_experiment AND TARGET dr_app AND TARGET dr_sim)
  add_library(dr_fault_world STATIC fault_world.c)
  target_include_directories(dr_fault_world PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(dr_fault_world PUBLIC dr_experiment dr_app dr_hal_inproc dr_sim
                        PRIVATE dr_warnings)
  set(_base ${CMAKE_CURRENT_BINARY_DIR}/fault_baseline.txt)
  foreach(f none drop1 drop10 delay5ms dup corrupt fixloss10)
    add_test(NAME test_faults_${f} COMMAND test_fault_inject ${f} ${_base})
    set_tests_properties(test_faults_${f} PROPERTIES LABELS sim TIMEOUT 900)
    if(f STREQUAL "none")
      set_tests_properties(test_faults_${f} PROPERTIES FIXTURES_SETUP dr_fault_base)
    else()
      set_tests_properties(test_faults_${f} PROPERTIES FIXTURES_REQUIRED dr_fault_base)
    endif()
  endforeach()
  # Drivers that lie (issue 20): jumps, a frozen estimate, the wrong node id, bursts after gaps.
  dr_add_test(NAME test_lying_bus SOURCES test_lying_bus.c LABELS sim
              LIBS dr_experiment dr_app dr_hal_inproc dr_sim m TIMEOUT 600)
  add_executable(test_fault_inject test_fault_inject.c)
  target_include_directories(test_fault_inject PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(test_fault_inject PRIVATE dr_warnings dr_testlib dr_fault_world m)
endif()
