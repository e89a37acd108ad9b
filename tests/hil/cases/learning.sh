#!/bin/sh
# learning: the firmware learns from its reflexes over the bus. devreach-fw and devreach-sim run
# as two processes on $HIL_CAN (ODrive CANSimple) with LCM udpm between the camera side and the
# firmware, in strict lockstep (devreach-sim --lockstep-strict drives devreach-fw
# --lockstep-strict with STEP frames, tools/fw/fw_ls_sync.h: the firmware's only clock is the
# simulated time, fixations and gaze requests are fenced to their steps; a case about logic, so
# a seed gives the same errors on any machine, at any load; netem is the real-time one), in
# three phases that carry the map in its file (tests/hil/lib.sh: hil_learn): evaluate the
# reflex-only map, train N trials, evaluate the trained map.
# Pass: the mean evaluation error (the simulator's ground truth, its reaches CSV) falls by at
# least 30 % from the reflex-only map to the trained one, and no phase ran into the firmware's
# safe state. The evaluation makes R reaches per calibrated target (3 targets).
# Environment: HIL_TRAIN_TRIALS (N, default 30), HIL_EVAL_REACHES (R, default 2), HIL_SEED (the
# simulator's seed: the training targets; default 1).
# In strict lockstep the verdict is a function of the seed alone: seed 1 gives 103.37 -> 48.65 mm
# (52.9 %) in every run (twice in one VM, two pairs at once, under load 20+: byte-identical
# CSVs and maps). Over seeds (17 Dec, tests/hil/learning_seeds.sh): 1: 52.9 %, 2: 62.6 %,
# 3: 70.5 %, 4: 61.3 %, 5: 58.2 %, 6: 36.7 %; every one above 30 %, mean 57 %, sd 11.5: 30 % is
# 2.3 sd below the mean (6 seeds do not show "99 in 100" for a random seed; the default seed's
# verdict is the same in every run). The
# R reaches of a target are near-identical (the evaluation has no exploration noise): the
# spread is the training seed's, so more seeds, not more reaches, say more.
. "$HIL_SRC/tests/hil/lib.sh"
HIL_LEARN_LOCKSTEP=1
hil_need "$HIL_FW" "$HIL_SIM"

trials=${HIL_TRAIN_TRIALS:-30}
reps=${HIL_EVAL_REACHES:-2}
seed=${HIL_SEED:-1}
if hil_learn "$trials" "$reps" "$seed" && [ "$HIL_FAILS" -eq 0 ]; then
  if awk -v a="$HIL_E0" -v b="$HIL_E1" 'BEGIN { exit !(a > 0 && b <= 0.7 * a) }'; then
    hil_ok "the error fell by $(awk -v a="$HIL_E0" -v b="$HIL_E1" 'BEGIN { printf "%.0f", 100 * (1 - b / a) }') % (at least 30 % wanted; seed $seed)"
  else
    hil_fail "the error fell from $HIL_E0 to $HIL_E1 mm: less than 30 % (seed $seed)"
  fi
fi
hil_end learning
