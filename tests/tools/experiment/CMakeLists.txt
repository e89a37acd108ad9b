# Tests of tools/experiment (devreach-experiment):
#   test_exp_cli         (unit) the command line (exp_cli.c)
#   test_exp_cfg         (unit) learner configuration and body-change specs (exp_cfg.c)
#   test_exp_stats       (unit) the statistics (exp_stats.c)
#   test_exp_book        (unit) a backend's bookkeeping of a scenario (exp_book.c)
#   test_exp_json        (unit) the JSON writer
#   test_exp_out         (unit) results.json and table.md of a made-up run
#   test_exp_oracle      (unit) the oracle map: filled cells' equilibria reach their points
#   test_exp_fit         (unit) the configuration fitted to the plant, the plant loaded
#   test_exp_learner     (unit) a learner's settings in the firmware's configuration
#   test_exp_csv         (unit) the map and basis CSVs
#   test_exp_stack       (sim)  the one loop: ideal head (--direct) and retina head, body change
#   test_exp_can         (unit) --can: the simulator's reaches CSV read back, the missing-iface error
#   test_exp_run         (sim)  a short end-to-end run: the error falls from the reflex-only map,
#                               results.json matches results.schema.json, the CSVs exist
#   test_exp_adapt       (sim)  --change-body on a short run fills the adaptation report; the
#                               body-change detector on recovers faster than off over 3 seeds
#   test_exp_headnode    (sim)  --head node: a short run with devreach-head in the loop learns
#                               (the error falls); memq in-process and udpm child give the same
#                               reaches (only where OpenCV is: tools/head)
#   test_exp_lcm         (lcm)  --lcm URL: a short run publishes every devreach channel; to an
#                               LCM log file, all of it, read back and decoded with dr_lcmtypes;
#                               on udpm loopback, every channel (UDP may drop); results unchanged
dr_add_test(NAME test_exp_cfg SOURCES test_exp_cfg.c LABELS unit LIBS dr_experiment_base)
target_compile_definitions(test_exp_cfg PRIVATE DR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
dr_add_test(NAME test_exp_cli SOURCES test_exp_cli.c LABELS unit LIBS dr_experiment_base)
dr_add_test(NAME test_exp_stats SOURCES test_exp_stats.c LABELS unit LIBS dr_experiment_base)
dr_add_test(NAME test_exp_out SOURCES test_exp_out.c LABELS unit LIBS dr_experiment_base)
target_compile_definitions(test_exp_out PRIVATE _DEFAULT_SOURCE)
dr_add_test(NAME test_exp_json SOURCES test_exp_json.c LABELS unit LIBS dr_experiment_base)
if(TARGET dr_experiment)
  foreach(t oracle fit learner csv book)
    dr_add_test(NAME test_exp_${t} SOURCES test_exp_${t}.c LABELS unit LIBS dr_experiment)
  endforeach()
  dr_add_test(NAME test_exp_stack SOURCES test_exp_stack.c LABELS sim LIBS dr_experiment
              TIMEOUT 180)
  dr_add_test(NAME test_exp_can SOURCES test_exp_can.c LABELS unit LIBS dr_experiment dr_hal_linux)
  set(_py ${PROJECT_SOURCE_DIR}/.venv/bin/python)
  if(NOT EXISTS ${_py})
    set(_py python3)
  endif()
  foreach(t run adapt)
    dr_add_test(NAME test_exp_${t} SOURCES test_exp_${t}.c LABELS sim LIBS dr_experiment
                TIMEOUT 900)
    target_compile_definitions(test_exp_${t} PRIVATE
      DR_SOURCE_DIR="${PROJECT_SOURCE_DIR}" DR_TEST_PYTHON="${_py}"
      DR_TEST_OUT="${CMAKE_CURRENT_BINARY_DIR}/out_${t}"
      DR_TEST_EXE="$<TARGET_FILE:devreach-experiment>")
    add_dependencies(test_exp_${t} devreach-experiment)
  endforeach()
  dr_add_test(NAME test_exp_lcm SOURCES test_exp_lcm.c LABELS lcm LIBS dr_lcmtypes
              PkgConfig::LCM m TIMEOUT 180)
  target_compile_definitions(test_exp_lcm PRIVATE _POSIX_C_SOURCE=200809L
    DR_TEST_OUT="${CMAKE_CURRENT_BINARY_DIR}/out_lcm"
    DR_TEST_EXE="$<TARGET_FILE:devreach-experiment>")
  add_dependencies(test_exp_lcm devreach-experiment)
  if(TARGET dr_experiment_head)
    enable_language(CXX) # dr_head is C++
    dr_add_test(NAME test_exp_headnode SOURCES test_exp_headnode.c LABELS sim
                LIBS dr_experiment_head dr_experiment TIMEOUT 900)
    target_compile_definitions(test_exp_headnode PRIVATE _POSIX_C_SOURCE=200809L
      DR_SOURCE_DIR="${PROJECT_SOURCE_DIR}" DR_TEST_PYTHON="${_py}"
      DR_TEST_OUT="${CMAKE_CURRENT_BINARY_DIR}/out_headnode"
      DR_TEST_EXE="$<TARGET_FILE:devreach-experiment>")
    add_dependencies(test_exp_headnode devreach-experiment devreach-head)
  endif()
endif()
