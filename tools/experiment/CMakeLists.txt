# tools/experiment: devreach-experiment, the developmental reaching experiment end to end
# (paper section 3): firmware core + dr_app on hal/inproc, the simulator as a library, lockstep.
#   dr_experiment_base  flags (dr_opt), learner config, statistics, JSON, results.json /
#                       table.md writers
#   dr_experiment       the protocol driver, the one loop (exp_stack), the oracle, the config fit,
#                       the CSVs, --can, --lcm (needs dr_core, dr_app, dr_hal_inproc, dr_sim,
#                       dr_sim_lcm; dr_hal_linux for --lcm's conversions, exp_lcm.c)
#   devreach-experiment the executable (tools/devreach experiment runs its release build)
# report.py (in .venv) draws the PNGs from the CSVs the run writes; validate.py checks
# results.json against results.schema.json (SCHEMA.md documents it).
add_library(dr_experiment_base STATIC
  exp_cfg.c exp_cli.c exp_stats.c exp_json.c exp_out.c exp_progress.c)
target_include_directories(dr_experiment_base PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(dr_experiment_base PRIVATE
  DR_SOURCE_DIR="${PROJECT_SOURCE_DIR}" DR_BINARY_DIR="${PROJECT_BINARY_DIR}")
target_compile_definitions(dr_experiment_base PUBLIC _POSIX_C_SOURCE=200809L)
target_link_libraries(dr_experiment_base PRIVATE dr_warnings PUBLIC dr_opt m)

add_library(dr_experiment STATIC exp_run.c exp_stack.c exp_oracle.c exp_fit.c exp_learner.c exp_csv.c
  exp_can.c exp_lcm.c exp_headnode_none.c exp_book.c)
target_include_directories(dr_experiment PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(dr_experiment PRIVATE
  DR_SOURCE_DIR="${PROJECT_SOURCE_DIR}" DR_BINARY_DIR="${PROJECT_BINARY_DIR}")
target_link_libraries(dr_experiment PRIVATE dr_warnings
  PUBLIC dr_experiment_base dr_app dr_core dr_hal_inproc dr_hal_linux dr_sim dr_sim_lcm
  dr_fw_lockstep m)

add_executable(devreach-experiment main.c)
target_link_libraries(devreach-experiment PRIVATE dr_warnings dr_experiment)
target_compile_definitions(devreach-experiment PRIVATE
  DR_SOURCE_DIR="${PROJECT_SOURCE_DIR}" DR_BINARY_DIR="${PROJECT_BINARY_DIR}")

# --head node (exp_headnode.h): devreach-head's node in the loop needs tools/head (OpenCV, C++).
# dr_experiment carries exp_headnode_none.c (weak: "this build has no devreach-head"); the
# OBJECT library dr_experiment_head (exp_headnode.c, on tools/head's C++ dr_head) replaces it in the programs that link
# it (devreach-experiment, the node-in-the-loop test), so nothing else links C++.
find_package(OpenCV QUIET COMPONENTS core imgproc imgcodecs videoio)
if(OpenCV_FOUND)
  enable_language(CXX) # the link of dr_head's C++
  add_library(dr_experiment_head OBJECT exp_headnode.c)
  target_link_libraries(dr_experiment_head PRIVATE dr_warnings
                        PUBLIC dr_head dr_experiment PkgConfig::LCM)
  target_link_libraries(devreach-experiment PRIVATE dr_experiment_head)
endif()
