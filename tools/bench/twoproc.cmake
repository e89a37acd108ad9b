# bench_twoproc: steps per second of the experiment's lockstep loop in one process (exp_stack.c:
# dr_app on hal/inproc + the simulator) beside the same loop as two processes (exp_can.c: the
# simulator here, devreach-fw over SocketCAN + LCM udpm, tools/fw/fw_lockstep.h), in one run,
# with the camera head and with --direct's ideal head; both runs start the same training
# scenario and must be at the same simulated time with the same reaches. Needs vcan for the
# second figure: on a host without SocketCAN run it in the hil VM:
#   tests/hil/hil-run --build-dir build/host --exec -- build/host/tools/bench/bench_twoproc
# Usage: bench_twoproc [--can IFACE (default $HIL_CAN or vcan0)] [--lcm URL] [--steps N]
add_executable(bench_twoproc ${CMAKE_CURRENT_LIST_DIR}/bench_twoproc.c)
target_include_directories(bench_twoproc PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(bench_twoproc PRIVATE dr_experiment dr_warnings)
add_dependencies(bench_twoproc devreach-fw)
