# tests/faults: fault injection (lost, late, repeated and corrupted CAN frames on the in-process
# bus, lost fixations) and power loss during a map save.
if(TARGET dr_hal_linux)
  dr_add_test(NAME test_power_loss SOURCES test_power_loss.c LABELS unit
              LIBS dr_core dr_hal_inproc dr_hal_linux TIMEOUT 300)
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
  # Run length: TRIALS REACHES SEEDS. The full length (134 trials, 10 reaches per target, 6
  # seeds: the defaults) everywhere but under DR_SANITIZE, where each seed costs about 2x its
  # time (an ODE world under ASan): there 2 seeds, the same 134 trials and 10 reaches, and the
  # same assertions (convergence against the fault-free mean of the same seeds and length,
  # torques within limits, never SAFE, counters exact). The sanitized runs look for memory and
  # UB errors on every fault path; the statistical verdict on convergence is the full run's.
  # Measured (host build, 6 seeds): the 2-seed ratios stay under the 1.5 limit (drop10: 1.38).
  if(DR_SANITIZE)
    set(_len 134 10 2)
  else()
    set(_len 134 10 6)
  endif()
  foreach(f none drop1 drop10 delay5ms dup corrupt fixloss10)
    add_test(NAME test_faults_${f} COMMAND test_fault_inject ${f} ${_base} ${_len})
    set_tests_properties(test_faults_${f} PROPERTIES LABELS sim TIMEOUT 900)
    if(f STREQUAL "none")
      set_tests_properties(test_faults_${f} PROPERTIES FIXTURES_SETUP dr_fault_base)
    else()
      set_tests_properties(test_faults_${f} PROPERTIES FIXTURES_REQUIRED dr_fault_base)
    endif()
  endforeach()
  add_executable(test_fault_inject test_fault_inject.c)
  target_include_directories(test_fault_inject PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(test_fault_inject PRIVATE dr_warnings dr_testlib dr_fault_world m)
endif()
