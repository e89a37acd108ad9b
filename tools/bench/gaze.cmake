# bench_gaze: the head's learned gaze map on an uncalibrated head (issue 18 part 3): saccades
# until fixation accuracy is within 0.5 deg, saccades per fixation before and after learning,
# the tuned map beside it, over seeds. Not a test: build with the release preset and run
#   build/release/tools/bench/bench_gaze [SEEDS] [--looks N] [--plant FILE]   (default 1-10)
add_executable(bench_gaze ${CMAKE_CURRENT_LIST_DIR}/bench_gaze.c)
target_include_directories(bench_gaze PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(bench_gaze PRIVATE dr_sim dr_warnings)
