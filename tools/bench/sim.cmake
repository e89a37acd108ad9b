# bench_sim: real-time factor of the simulator in lockstep (arm alone: physics + drivers +
# their CAN traffic, beside MuJoCo's bare step of the same arm; the whole world and one camera
# frame with the reference and the analytic camera; ODE's bare step, the floor of the arm's).
# Not a test: build with the release preset and run
# build/release/tools/bench/bench_sim [sim_seconds] [--python PATH | --no-peer] [--camera-only | --arm-only]
# (tools/bench/README.md).
# tools/ is configured before sim/: dr_sim is linked by name and resolved at generate time.
add_executable(bench_sim ${CMAKE_CURRENT_LIST_DIR}/bench_sim.c
                         ${PROJECT_SOURCE_DIR}/tests/sim/scripted_fw.c)
target_include_directories(bench_sim PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests/sim)
target_link_libraries(bench_sim PRIVATE dr_sim dr_warnings)
target_compile_definitions(bench_sim PRIVATE DR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
