# bench_experiment: wall time and figures of the developmental reaching experiment
# (tools/experiment): the default run (1 seed, 134 trials, evaluations after 0, 51, 134 trials
# and the oracle floor) must take under 30 s; then the paper's learner and devreach's best side
# by side over several seeds, with the paper's Table 1 and the oracle floors. Not a test: build
# with the release preset and run
#   build/release/tools/bench/bench_experiment [SEEDS]     (default 1-10)
# (tools/bench is configured before tools/experiment: dr_experiment is linked by name.)
add_executable(bench_experiment ${CMAKE_CURRENT_LIST_DIR}/bench_experiment.c)
target_include_directories(bench_experiment PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(bench_experiment PRIVATE dr_experiment dr_warnings)
