# bench_experiment: speed and figures of the developmental reaching experiment
# (tools/experiment): the default run (1 seed, 134 trials, evaluations after 0, 51, 134 trials
# and the oracle floor) with the reference camera and with the analytic one in one process
# (simulated s per wall s and per CPU s, their ratio; the run must take under 30 s); then the paper's learner and devreach's best side
# by side over several seeds, with the paper's Table 1 and the oracle floors. Not a test: build
# with the release preset and run
#   build/release/tools/bench/bench_experiment [SEEDS] [--no-seeds]   (default 1-10)
# (tools/bench is configured before tools/experiment: dr_experiment is linked by name.)
add_executable(bench_experiment ${CMAKE_CURRENT_LIST_DIR}/bench_experiment.c)
target_include_directories(bench_experiment PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(bench_experiment PRIVATE dr_experiment dr_warnings)
