# bench_adapt: the body-change suite (issue 18): trials to recovery after each body change
# (each link 10 % shorter and longer, hand mass x 2, friction x 2, head 5 cm forward) for
# devreach's learner (with its body-change detector) and the paper's, over several seeds. Not a
# test: build with the release preset and run
#   build/release/tools/bench/bench_adapt [SEEDS] [--trials N] [--every K] [--only CHANGE]
#       [--learner L] [--jobs J] [--csv FILE] [--no-detector] [--map-config KV]
# (default seeds 1-5, 50 trials after the change, every 10, 2 runs at a time; about 6 s of CPU
# per run, 70 runs); tools/bench/plot_adapt.py FILE.csv OUT.png draws the curves.
add_executable(bench_adapt ${CMAKE_CURRENT_LIST_DIR}/bench_adapt.c)
target_include_directories(bench_adapt PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(bench_adapt PRIVATE dr_experiment dr_warnings)
