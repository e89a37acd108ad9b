# tests/faults: fault injection (lost, late, repeated and corrupted CAN frames on the in-process
# bus, lost fixations) and power loss during a map save.
if(TARGET dr_hal_linux)
  dr_add_test(NAME test_power_loss SOURCES test_power_loss.c LABELS unit
              LIBS dr_core dr_hal_inproc dr_hal_linux TIMEOUT 300)
  # every byte boundary of the full 32 x 32 map's save (issue 20): minutes in a Debug build,
  # run it in the release preset (ctest --preset release -R power_loss_full)
  # (not under DR_SANITIZE: the same code as the unit-label run, minutes longer there)
  if(NOT DR_SANITIZE)
    add_test(NAME test_power_loss_full COMMAND test_power_loss --full)
    set_tests_properties(test_power_loss_full PROPERTIES LABELS sim TIMEOUT 1800)
  endif()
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
  # seeds: the defaults) everywhere but under DR_SANITIZE (each seed costs about 2.2x its time
  # there: an ODE world under ASan): there 5 seeds, with the same 134 trials, 10 reaches and
  # assertions (convergence against the fault-free mean of the same seeds and length, torques
  # within limits, never SAFE, counters exact). Why not fewer: the ratio of the means over
  # seeds 1..n (host build, 2026-12-17) is, for n = 1..6, corrupt 3.13 2.25 1.81 1.77 1.38 1.30
  # (seed 1 learns to 10.1 mm with corrupted frames, 3.2 mm without) and drop10 1.52 1.38 1.38
  # 1.38 1.24 1.20; the limit is 1.5. Fewer trials scatter more (51: 3.5-11.8 mm fault-free).
  if(DR_SANITIZE)
    set(_len 134 10 5)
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
  # Drivers that lie (issue 20): jumps, a frozen estimate, the wrong node id, bursts after gaps.
  dr_add_test(NAME test_lying_bus SOURCES test_lying_bus.c LABELS sim
              LIBS dr_experiment dr_app dr_hal_inproc dr_sim m TIMEOUT 600)
  add_executable(test_fault_inject test_fault_inject.c)
  target_include_directories(test_fault_inject PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(test_fault_inject PRIVATE dr_warnings dr_testlib dr_fault_world m)
endif()
