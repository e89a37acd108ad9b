# bench_core: host nanoseconds per control tick of the firmware core (dr_core_step), for each
# map read-out. Not a test: build with the release preset and run
#   build/release/tools/bench/bench_core [ticks]
add_executable(bench_core ${CMAKE_CURRENT_LIST_DIR}/bench_core.c)
target_include_directories(bench_core PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(bench_core PRIVATE dr_core dr_warnings)
