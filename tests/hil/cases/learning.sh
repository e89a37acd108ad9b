#!/bin/sh
# learning: the firmware learns from its reflexes over the bus. devreach-fw and devreach-sim run
# as two processes on $HIL_CAN (ODrive CANSimple) with LCM udpm between the camera side and the
# firmware, in real time, in three phases that carry the map in its file (as tools/experiment
# --can does):
#   1. evaluate the reflex-only map (devreach-fw --mode evaluate: no noise, no update; the
#      simulator's --scenario evaluate:1, one reach per calibrated target);
#   2. train for N trials on random workspace targets (--scenario train:N); the map is saved at
#      the end (SIGTERM);
#   3. evaluate again, the same targets, with the map loaded from its file.
# Pass: the mean evaluation error (the simulator's ground truth, its reaches CSV) falls by at
# least 30 % from phase 1 to phase 3, and no phase ran into the firmware's safe state.
# The evaluation uses tests/hil/plants/hil-eval.ini, whose calibrated targets lie between the
# reflexes: the firmware's reflexes lie on the default ones (~10 mm reflex-only error there,
# measured), where there is nothing to learn.
# HIL_TRAIN_TRIALS (default 30) changes the length.
. "$HIL_SRC/tests/hil/lib.sh"
hil_need "$HIL_FW" "$HIL_SIM"

trials=${HIL_TRAIN_TRIALS:-30}
eval_plant="$HIL_SRC/tests/hil/plants/hil-eval.ini"
train_plant="$HIL_PLANT"
map="$HIL_OUT/map.bin"
rm -f "$map".* "$HIL_OUT"/*.csv
hil_warm

# phase NAME SCENARIO MODE TIMEOUT_S PLANT: one pair of processes; 0 when the scenario finished.
phase() {
  name=$1; scen=$2; fwmode=$3; lim=$4; plant=$5
  hil_note "phase $name: devreach-sim --scenario $scen, devreach-fw --mode $fwmode"
  HIL_PLANT=$plant hil_sim "$HIL_OUT/$name-sim.log" --scenario "$scen" --seed 1 \
    --reaches "$HIL_OUT/$name.csv"
  sim=$HIL_LAST_PID
  sleep 0.3
  hil_fw "$HIL_OUT/$name-fw.log" --map "$map" --mode "$fwmode" --duration $((lim + 10))
  fw=$HIL_LAST_PID
  n=0
  safe=0
  exited=0
  sim_rc=0
  stuck=0
  last_r=""
  last_n=0
  while hil_alive "$sim" && [ $n -lt $((lim * 2)) ]; do
    if grep -q 'phase=safe' "$HIL_OUT/$name-fw.log"; then
      # The simulator's drivers go quiet when its scenario is done: safe state then is normal.
      hil_wait_exit "$sim" 2
      exited=1
      [ "$HIL_RC" -eq 0 ] || { safe=1; sim_rc=$HIL_RC; }
      break
    fi
    sleep 0.5
    n=$((n + 1))
    # Every 10 s: a reach takes ~3-5 s, so 40 s without a new one (the firmware's status line,
    # flushed every second; the simulator's CSV is written at its end) is a stuck run.
    if [ $((n % 20)) -eq 0 ]; then
      r=$(sed -n 's/.* phase=\([a-z-]*\) .* trials=\([0-9]*\) .*/\2 \1/p' "$HIL_OUT/$name-fw.log" | tail -1)
      if [ "$r" != "${last_r:-}" ]; then last_r=$r; last_n=$n
      elif [ $((n - last_n)) -ge 80 ]; then stuck=1; break; fi
    fi
  done
  rc_ok=1
  if [ "${stuck:-0}" -eq 1 ]; then
    hil_fail "phase $name: the firmware made no progress for 40 s (same trial and phase): $(grep '^t=' "$HIL_OUT/$name-fw.log" | tail -1 | cut -c1-100)"
    hil_stop "$sim"
    hil_stop "$fw"
    return 1
  fi
  if [ $safe -eq 1 ]; then
    hil_fail "phase $name: the firmware entered its safe state (devreach-sim then: $( [ "$sim_rc" = 124 ] && echo "still running, killed" || echo "exit $sim_rc")): $(grep -m1 'phase=safe' "$HIL_OUT/$name-fw.log")"
    rc_ok=0
    hil_stop "$sim"
  elif hil_alive "$sim"; then
    hil_fail "phase $name: devreach-sim --scenario $scen did not finish in $lim s"
    rc_ok=0
    hil_stop "$sim"
  else
    [ $exited -eq 1 ] || hil_wait_exit "$sim" 1
    [ "$HIL_RC" -eq 0 ] || { hil_fail "phase $name: devreach-sim exited $HIL_RC"; rc_ok=0; }
  fi
  hil_stop "$fw" TERM
  grep -q 'map saved to' "$HIL_OUT/$name-fw.log" || { hil_fail "phase $name: the firmware did not save its map"; rc_ok=0; }
  hil_tail "$HIL_OUT/$name-sim.log" 2
  grep -E 'map (loaded|saved)|no map|reflexes only' "$HIL_OUT/$name-fw.log" | sed 's/^/    /'
  [ $rc_ok -eq 1 ]
}

# mean_error CSV: mean of the error_mm column over the evaluation reaches (target_index >= 0).
mean_error() {
  awk -F, 'NR > 1 && $3 >= 0 { s += $8; n++ } END { if (n) printf "%.2f %d\n", s / n, n; else print "nan 0" }' "$1"
}

phase eval0 evaluate:1 evaluate 45 "$eval_plant" &&
  phase train "train:$trials" train $((trials * 6 + 20)) "$train_plant" &&
  phase eval1 evaluate:1 evaluate 45 "$eval_plant"
if [ "$HIL_FAILS" -eq 0 ]; then
  set -- $(mean_error "$HIL_OUT/eval0.csv"); e0=$1; n0=$2
  set -- $(mean_error "$HIL_OUT/eval1.csv"); e1=$1; n1=$2
  want=3
  [ "$n0" -eq $want ] || hil_fail "reflex-only evaluation: $n0 reaches in eval0.csv, want $want"
  [ "$n1" -eq $want ] || hil_fail "trained evaluation: $n1 reaches in eval1.csv, want $want"
  grep -q 'map loaded from .*cells visited' "$HIL_OUT/eval1-fw.log" \
    || hil_fail "the trained evaluation did not load the trained map"
  paste -d, "$HIL_OUT/eval0.csv" "$HIL_OUT/eval1.csv" | awk -F, -v k=11 'NR > 1 { printf "  target (%s, %s) mm: reflex-only %s mm, trained %s mm (target (%s, %s))\n", $4, $5, $8, $(8 + k), $(4 + k), $(5 + k) }'
  echo "evaluation error: reflex-only $e0 mm ($n0 reaches), after $trials trials $e1 mm ($n1 reaches)"
  if awk -v a="$e0" -v b="$e1" 'BEGIN { exit !(a > 0 && b <= 0.7 * a) }'; then
    hil_ok "the error fell by $(awk -v a="$e0" -v b="$e1" 'BEGIN { printf "%.0f", 100 * (1 - b / a) }') % (at least 30 % wanted)"
  else
    hil_fail "the error fell from $e0 to $e1 mm: less than 30 %"
  fi
fi
hil_end learning
