# Hardware-in-the-loop tests (label hil): devreach-fw and devreach-sim as two processes on a
# SocketCAN vcan bus, LCM udpm between them. Each ctest entry runs tests/hil/hil-run with one case
# (tests/hil/cases/<case>.sh): directly when this host can create vcan interfaces, otherwise in a
# QEMU VM (TCG) on a Debian kernel with CAN modules, fetched once into build/hil-cache. The VM is
# booted once per ctest run (fixture hil_vm: hil_vm_start before the first case, hil_vm_stop
# after the last); every case is a job in it, with its own entry, verdict and time.
# Exit 77 is a skip (neither path works); under CI=true hil-run fails instead.
find_program(DR_HIL_BASH bash REQUIRED)

# The LCM probe the cases use (pub/sub between two processes, decoded status/trial dump).
add_executable(hil_lcm hil_lcm.c)
target_link_libraries(hil_lcm PRIVATE dr_warnings dr_lcmtypes PkgConfig::LCM)

set(DR_HIL_CACHE ${PROJECT_SOURCE_DIR}/build/hil-cache CACHE PATH
    "Where tests/hil/hil-run caches the Debian kernel and the VM's initramfs")
set(_run ${DR_HIL_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/hil-run --build-dir ${CMAKE_BINARY_DIR}
         --cache ${DR_HIL_CACHE})

# Fetch and unpack the kernel once, before the cases (or check the host has vcan); boot the VM
# the cases share; power it off after the last.
add_test(NAME hil_prepare COMMAND ${_run} --prepare)
set_tests_properties(hil_prepare PROPERTIES LABELS hil TIMEOUT 300 FIXTURES_SETUP hil_kernel
                     RUN_SERIAL TRUE)
add_test(NAME hil_vm_start COMMAND ${_run} --vm-start)
set_tests_properties(hil_vm_start PROPERTIES LABELS hil TIMEOUT 400 SKIP_RETURN_CODE 77
                     FIXTURES_REQUIRED hil_kernel FIXTURES_SETUP hil_vm RUN_SERIAL TRUE)
add_test(NAME hil_vm_stop COMMAND ${_run} --vm-stop)
set_tests_properties(hil_vm_stop PROPERTIES LABELS hil TIMEOUT 60 FIXTURES_CLEANUP hil_vm)

# dr_hil_case(<case> [NEEDS target...] [TIMEOUT s]): one ctest entry hil_<case>. When a target it
# NEEDS is not part of this build, the case is not registered (and configure says so). TIMEOUT
# is the case's limit on this machine (default 120 s); hil-run multiplies it by the speed factor
# it measures in the VM before the case (HIL_SLOW, at least 1) and ends the case there. ctest's
# own timeout is only a backstop above that: room for HIL_SLOW up to 5 and one retry after a VM
# crash (with a fresh boot).
function(dr_hil_case name)
  cmake_parse_arguments(H "" "TIMEOUT" "NEEDS" ${ARGN})
  foreach(t ${H_NEEDS})
    if(NOT TARGET ${t})
      message(STATUS "hil: case ${name} not registered: target ${t} does not exist yet")
      return()
    endif()
  endforeach()
  if(NOT H_TIMEOUT)
    set(H_TIMEOUT 120)
  endif()
  math(EXPR _backstop "${H_TIMEOUT} * 10 + 400")
  add_test(NAME hil_${name} COMMAND ${_run} --timeout ${H_TIMEOUT} ${name})
  set_tests_properties(hil_${name} PROPERTIES LABELS hil TIMEOUT ${_backstop}
                       SKIP_RETURN_CODE 77 RUN_SERIAL TRUE FIXTURES_REQUIRED hil_vm)
endfunction()

dr_hil_case(smoke NEEDS hil_lcm TIMEOUT 60)
dr_hil_case(runner_host_path NEEDS hil_lcm TIMEOUT 90)
# Neither path (an unprivileged user): no bus needed, so it runs on the host, without a VM.
add_test(NAME hil_runner_no_path COMMAND ${DR_HIL_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/cases/runner_no_path.sh)
set_tests_properties(hil_runner_no_path PROPERTIES LABELS hil TIMEOUT 60 SKIP_RETURN_CODE 77
  ENVIRONMENT "HIL_SRC=${PROJECT_SOURCE_DIR};HIL_BUILD=${CMAKE_BINARY_DIR};HIL_OUT=${CMAKE_CURRENT_BINARY_DIR}/out/runner_no_path")
# devreach-sim's drivers on vcan (cansend), its head on LCM (sim_lcm_probe): see the case.
dr_hil_case(sim_vcan NEEDS devreach-sim sim_lcm_probe TIMEOUT 180)
# The issue's cases: devreach-fw and devreach-sim on the bus.
dr_hil_case(bad_iface NEEDS devreach-fw devreach-sim TIMEOUT 90)
dr_hil_case(protocol NEEDS devreach-fw devreach-sim TIMEOUT 120)
dr_hil_case(drivers_silent NEEDS devreach-fw devreach-sim hil_lcm TIMEOUT 120)
dr_hil_case(fw_killed NEEDS devreach-fw devreach-sim TIMEOUT 180)
dr_hil_case(learning NEEDS devreach-fw devreach-sim TIMEOUT 600)
# netem learns on a lossy, late bus: tc's netem (1 % loss, 5 ms delay) on the devreach frames
# of vcan0, the learning case's three phases in strict lockstep (the simulated time the only
# clock: every timeout counts it, a stalled VM cannot cause a safe state). A prio root qdisc and
# a basic filter's canid ematch keep the lockstep's STEP/ACK control frames (0x7F0/0x7F1) out of
# netem; devreach-sim --pace keeps the simulated time from running ahead of the wall clock, so
# netem's 5 ms is at most 5 ms + 2 STEP periods of simulated time, at any machine speed
# (tests/hil/cases/netem.sh). Checks: the loss within 5 sd of 1 % (tc -s of the netem band), the
# control band lost nothing, a probe's delay >= 5 ms, every torque on the wire within +-8 N m
# (netem.check), no safe state at all, rej=0, the error falls by >= 30 %. Its verdict no longer
# depends on the host's load (before, free-running in real time, one of three runs passed on a
# loaded host). 17 Dec, host load 7-10, each run alone in the VM: seed 1 103.4 -> 51.4 mm
# (50.3 %), seed 2 103.4 -> 29.0 (72.0 %), seed 3 103.4 -> 25.5 (75.3 %), seed 1 with a busy
# loop on the host 103.4 -> 27.1 (73.8 %), seed 1 through ctest 103.5 -> 38.6 (62.7 %), seed 6
# (the learning case's weakest, 36.7 %) 103.4 -> 37.0 (64.2 %); ~1 % of
# ~105 k frames lost each time, no safe state, 336-503 s a run (HIL_SLOW 2.75-4.79; with pacing
# a run takes at least its ~155 s simulated). The loss is random and a delayed frame's step
# depends on the speed, so a seed's errors vary from run to run (seed 1: 50, 74, 63 %), unlike
# the learning case's.
# The kernel modules: sch_netem, sch_prio, cls_basic, em_canid (tests/hil/hil-run).
dr_hil_case(netem NEEDS devreach-fw devreach-sim TIMEOUT 900)
# learning runs in strict lockstep (devreach-sim/devreach-fw --lockstep-strict: the simulated
# time is the only clock), so a seed gives the same errors in every run; its seeds' figures:
# tests/hil/learning_seeds.sh.
# devreach-head's V4L2 path: sim_camera -> vivid's HDMI output -> loop -> vivid's capture ->
# devreach-head (issue 15; the VM loads vivid.ko).
dr_hil_case(vivid NEEDS devreach-head sim_camera TIMEOUT 600)
# The head's motors as two ODrive axes (nodes 2, 3) on the vcan bus: devreach-sim --head odrive
# driven by devreach-head --can (issue 15).
dr_hil_case(head_odrive NEEDS devreach-sim devreach-head sim_camera TIMEOUT 900)
# The experiment with devreach-fw as its own process equals the in-process one (tools/experiment/exp_can.c).
dr_hil_case(experiment_can NEEDS devreach-experiment devreach-fw TIMEOUT 1800)
# The same with the default protocol, the whole Table 1 (hours in the VM): by hand only.
dr_hil_case(table1_can NEEDS devreach-experiment devreach-fw TIMEOUT 30000)
if(TEST hil_table1_can)
  set_tests_properties(hil_table1_can PROPERTIES DISABLED TRUE)
endif()
# Issue 13's driver faults and issue 20's lying bus (tests/hil/cases/faults.inc).
dr_hil_case(drv_estop NEEDS devreach-fw devreach-sim hil_lcm TIMEOUT 420)
dr_hil_case(drv_error NEEDS devreach-fw devreach-sim hil_lcm TIMEOUT 480)
dr_hil_case(drv_reboot NEEDS devreach-fw devreach-sim hil_lcm TIMEOUT 420)
dr_hil_case(drv_unknown_state NEEDS devreach-fw devreach-sim hil_lcm TIMEOUT 420)
dr_hil_case(lie_jump NEEDS devreach-fw devreach-sim hil_lcm TIMEOUT 420)
dr_hil_case(lie_freeze NEEDS devreach-fw devreach-sim hil_lcm TIMEOUT 420)
dr_hil_case(lie_wrong_node NEEDS devreach-fw devreach-sim hil_lcm TIMEOUT 420)
dr_hil_case(lie_burst NEEDS devreach-fw devreach-sim hil_lcm TIMEOUT 420)
