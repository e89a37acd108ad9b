#!/bin/sh
# table1_can: issue 14's "Done when": `devreach experiment --can vcan0` writes the same Table 1
# as `devreach experiment`. experiment_can.sh with the default protocol (EXPCAN_FULL=1: 134
# trials, checkpoints 0,51,134, 10 reaches per target, both learners, the oracle floor, the
# tracking runs, the log-polar camera; only the plots off), in process and with --can, compared
# field by field (results.json, every reach, every map cell). Long: about 6x the in-process run
# per process pair in the VM (tools/bench/bench_twoproc), hours on a loaded 2-core host, so it is
# registered but not in the default run (tests/hil/CMakeLists.txt); run it by hand with
#   tests/hil/hil-run --build-dir build/release --timeout 30000 table1_can
EXPCAN_FULL=1
EXPCAN_NAME=table1_can
EXPCAN_WATCHDOG_S=${EXPCAN_WATCHDOG_S:-900}
. "$HIL_SRC/tests/hil/cases/experiment_can.sh"
