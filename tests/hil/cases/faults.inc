# tests/hil/cases/faults.inc: helpers of the fault cases (drv_*.sh: issue 13, the drivers'
# faults and the recovery policy; lie_*.sh: issue 20, a bus that lies). Sourced after lib.sh.
# Each case trains devreach-fw (--mode train, --map) against devreach-sim (--scenario train)
# in lockstep (tests/hil/plants/hil-lockstep.ini: a step runs when its torques arrived, the
# firmware ticks on each step's estimates), while candump -L records the frames and
# tests/hil/hil_lcm dumps DEVREACH_STATUS (with the drv_* counters of the recovery policy),
# DEVREACH_TRIAL and DEVREACH_MAP_CELL. Not in real time: on the loaded VM a simulator in real
# time stalls, then catches up with a burst of steps whose estimates move further per firmware
# tick than the joint can (measured: spurious DR_FAULT_FEEDBACK_IMPLAUSIBLE, latched). The
# fault comes from outside the simulator the way a user makes it (cansend: Estop, Reboot, a
# rogue frame) or from devreach-sim --inject (sim/README.md) at a simulated time. Times below
# are microseconds of CLOCK_REALTIME: candump -L's, hil_lcm's, the simulator's "injected ...
# (wall N us)" line's and hil_now_us's.
#
# What every case asserts beyond its own outcome: every Set_Input_Torque on the bus is finite
# and within the core's limit (FL_TORQUE_MAX; gear 1), and zero while the arm is in its safe
# state. A safe state the recovery policy left by itself before the fault (a driver heartbeat
# late on a loaded VM: DR_FAULT_DRIVER_HEARTBEAT / FEEDBACK_WATCHDOG) is reported, not fatal.

FL_TORQUE_MAX=8                                   # dr_safety_cfg_default: 8 N m per joint
FL_FRAMES="$HIL_SRC/tests/hil/fault_frames.py"
# The candump log is written on a local file system (the VM's /tmp is a tmpfs) and copied into
# HIL_OUT/candump.log when the case ends (fl_keep_dump, on exit). Written straight into HIL_OUT
# (a 9p share without cache in the VM), candump -L, which flushes every frame, costs a 9p round
# trip per frame: measured on the loaded VM (HIL_SLOW 3.6), it recorded ~100 frames/s of the
# ~150 the bus carried, fell ~65 s behind, and the stop discarded what its socket still held
# (the log ended 30 s before lie_burst's burst).
FL_DUMP_DIR=$(mktemp -d "${TMPDIR:-/tmp}/hil-candump.XXXXXX")
FL_DUMP="$FL_DUMP_DIR/candump.log"
FL_LCM="$HIL_OUT/lcm.log"
FL_MAP="$HIL_OUT/map.bin"
FL_PLANT="$HIL_SRC/tests/hil/plants/hil-lockstep.ini"
FL_RATE=500                                       # = the plant's encoder rate

# fl_start SIM_ARGS...: candump (FL_CAN_FILTER: candump filters, e.g. 009~7DF drops the
# encoder estimates), the LCM dump, devreach-sim in lockstep (train, seed FL_SEED, plus
# SIM_ARGS), devreach-fw --lockstep (train, --map FL_MAP, up to 16 recovery tries a minute so
# that late heartbeats on the VM do not use up the tries the case is about, plus FL_FW_ARGS).
# Sets FL_SIM, FL_FW.
fl_start() {
  rm -f "$FL_MAP".*
  hil_warm
  fl_candump ${FL_CAN_FILTER:-}
  # the dump lasts the whole case (the firmware's --duration 900, and more): it is stopped
  # with the case (a 300 s dump ended before drv_error's part B on a slow VM, fc8, 17 Dec)
  hil_lcmdump "$FL_LCM" "${FL_LCM_S:-3600}"
  sleep 0.5
  hil_bg "$HIL_OUT/sim.log" "$HIL_SIM" --can "$HIL_CAN" --lcm "$HIL_LCM" --plant "$FL_PLANT" \
    --truth-hz 0 --scenario train:1000 --seed "${FL_SEED:-2}" "$@"
  FL_SIM=$HIL_LAST_PID
  sleep 0.3
  # shellcheck disable=SC2086
  hil_fw "$HIL_OUT/fw.log" --rate $FL_RATE --lockstep --map "$FL_MAP" --mode train \
    --duration 900 --recover-tries 16 ${FL_FW_ARGS:-}
  FL_FW=$HIL_LAST_PID
}

# fl_candump [FILTERS]: candump -L -d (a line "DROPCOUNT: ..." when its socket dropped frames)
# into FL_DUMP, its stderr into HIL_OUT/candump.log.err, with lib.sh's large socket buffer.
# Sets HIL_DUMP_PID.
fl_candump() {
  sysctl -qw net.core.rmem_max=8388608 2>/dev/null
  spec=$HIL_CAN
  [ -n "${1:-}" ] && spec="$HIL_CAN,$1"
  candump -L -d -r 8388608 "$spec" > "$FL_DUMP" 2>"$HIL_OUT/candump.log.err" &
  HIL_DUMP_PID=$!
  HIL_PIDS="$HIL_PIDS $HIL_DUMP_PID"
}

# fl_keep_dump: the candump log into HIL_OUT/candump.log (the record of the run), once candump
# has stopped; run on exit.
fl_keep_dump() {
  [ -f "$FL_DUMP" ] || return 0
  hil_alive "${HIL_DUMP_PID:-0}" && return 0
  cp "$FL_DUMP" "$HIL_OUT/candump.log" 2>/dev/null
  rm -rf "$FL_DUMP_DIR"
  return 0
}
trap 'hil_stop_all; fl_keep_dump' EXIT

# fl_dump_stop: once the processes under test are stopped, let candump write what its socket
# still holds (the log stops growing for 0.5 s: hil_drain), then stop it. Prints the log's lines,
# how long before the stop its last frame was stamped (ms: the bus is quiet once the processes
# under test stopped; a recorder that fell behind shows as a log ending long before) and the
# drop reports.
fl_dump_stop() {
  hil_drain "$FL_DUMP"
  now=$(hil_now_us)
  hil_stop "$HIL_DUMP_PID"
  last=$(tail -n 1 "$FL_DUMP" 2>/dev/null | sed -n 's/^(\([0-9]*\)\.\([0-9]*\)).*/\1\2/p')
  hil_note "candump stopped: $(wc -l < "$FL_DUMP") lines, the last frame stamped $(( (now - ${last:-0}) / 1000 )) ms before the stop, $(grep -c '^DROPCOUNT' "$FL_DUMP") drop reports"
}

# While a case runs, its checks read only what was written since a mark (fl_off: a file's size
# in bytes), with grep and awk: a python or a whole-log scan every second costs the two
# processes under test seconds of the VM's CPU (measured). tests/hil/fault_frames.py checks the
# whole log once, at the end.

# fl_off FILE: its size now (bytes), a mark for the waits below.
fl_off() { stat -c %s "$1" 2>/dev/null || echo 0; }

# fl_off_at FILE OFF T: the byte offset of the first line after byte OFF of FILE (a candump -L
# log or the LCM dump) stamped at or after T: a mark for a time already past. The cases take
# the mark before an injection from OFF 0: devreach-sim's injections are due in simulated time,
# and a lockstep pair on an idle machine runs faster than the wall clock the cases wait on.
fl_off_at() {
  tail -c +$(($2 + 1)) "$1" | awk -v off="$2" -v t="$3" '
    { s = $1; gsub(/[().]/, "", s); if (s + 0 >= t + 0) { print off; found = 1; exit } off += length($0) + 1 }
    END { if (!found) print off }'
}

# fl_stf FIELD: FIELD of the newest DEVREACH_STATUS.
fl_stf() {
  tail -c 6000 "$FL_LCM" | grep DEVREACH_STATUS | tail -1 | tr ' ' '\n' | sed -n "s/^$1=//p"
}

# fl_st_before OFF T FIELD: FIELD of the last DEVREACH_STATUS after byte OFF received before T.
fl_st_before() {
  tail -c +$(($1 + 1)) "$FL_LCM" | awk -v t="$2" -v k="$3" '$2 == "DEVREACH_STATUS" && $1 < t {
      for (i = 3; i <= NF; i++) { n = index($i, "="); if (substr($i, 1, n - 1) == k) v = substr($i, n + 1) } }
    END { print v }'
}

# fl_learned_after OFF T: DEVREACH_MAP_CELL messages and DEVREACH_TRIAL messages with updated=1
# after byte OFF of the LCM dump received after T (what the map learned since T).
fl_learned_after() {
  tail -c +$(($1 + 1)) "$FL_LCM" | awk -v t="$2" '$1 > t && ($2 == "DEVREACH_MAP_CELL" ||
      ($2 == "DEVREACH_TRIAL" && / updated=1 /)) { n++ } END { print n + 0 }'
}

# fl_scan_st OFF COND [TMIN]: the time of the first DEVREACH_STATUS after byte OFF of the LCM
# dump (and after time TMIN) for which the awk condition COND holds; COND sees f["field"], ph
# (phase), fl (faults, a number) and bit(fl, B). Empty when there is none.
fl_scan_st() {
  tail -c +$(($1 + 1)) "$FL_LCM" | awk -v tmin="${3:-0}" '
    function hex(s,   i, v) { s = tolower(s); sub(/^0x/, "", s); v = 0
      for (i = 1; i <= length(s); i++) v = v * 16 + index("0123456789abcdef", substr(s, i, 1)) - 1
      return v }
    function bit(v, b) { return int(v / b) % 2 }
    $2 == "DEVREACH_STATUS" && $1 > tmin + 0 {
      delete f
      for (i = 3; i <= NF; i++) { n = index($i, "="); f[substr($i, 1, n - 1)] = substr($i, n + 1) }
      ph = f["phase"] + 0; fl = hex(f["faults"])
      if ('"$2"') { print $1; exit }
    }'
}

# fl_wait_st OFF SECONDS COND [TMIN]: wait until a status after OFF (and TMIN) satisfies COND;
# prints its time.
fl_wait_st() {
  k=0
  while [ $k -lt $(($2 * 2)) ]; do
    r=$(fl_scan_st "$1" "$3" "${4:-0}")
    [ -n "$r" ] && { echo "$r"; return 0; }
    sleep 0.5
    k=$((k + 1))
  done
  return 1
}

# fl_scan_frame OFF IDS DATA [TMIN]: the time (us) of the first frame after byte OFF of the
# candump log (and after time TMIN) with an id of IDS (an ERE, e.g. 001|021) and a payload
# starting with DATA (hex); empty: none.
fl_scan_frame() {
  tail -c +$(($1 + 1)) "$FL_DUMP" | grep -E "^\([0-9.]+\) [^ ]+ ($2)#$3" |
    sed -n 's/^(\([0-9]*\)\.\([0-9]*\)).*/\1\2/p' |
    awk -v tmin="${4:-0}" '$1 > tmin + 0 { print; exit }'
}

# fl_wait_frame OFF IDS DATA SECONDS [TMIN]: wait for such a frame; prints its time.
fl_wait_frame() {
  k=0
  while [ $k -lt $(($4 * 2)) ]; do
    r=$(fl_scan_frame "$1" "$2" "$3" "${5:-0}")
    [ -n "$r" ] && { echo "$r"; return 0; }
    sleep 0.5
    k=$((k + 1))
  done
  return 1
}

# fl_wait_trained N SECONDS: until devreach-fw's status line says trials >= N.
fl_wait_trained() {
  k=0
  while [ $k -lt $(($2 * 2)) ]; do
    t=$(tail -n 3 "$HIL_OUT/fw.log" | sed -n 's/.* trials=\([0-9]*\) .*/\1/p' | tail -1)
    [ -n "$t" ] && [ "$t" -ge "$1" ] && return 0
    sleep 0.5
    k=$((k + 1))
  done
  return 1
}

# fl_wait_reach SECONDS: until the newest status says phase 1 (reach) with no fault.
fl_wait_reach() {
  k=0
  while [ $k -lt $(($1 * 10)) ]; do
    tail -c 3000 "$FL_LCM" | grep DEVREACH_STATUS | tail -1 | grep -q ' phase=1 faults=0x0000 ' &&
      return 0
    sleep 0.1
    k=$((k + 1))
  done
  return 1
}

# fl_wait_fw_t S SECONDS: until devreach-fw's status line says t >= S (its wall-clock seconds,
# ~ the simulator's simulated seconds in real time, or ahead of them when the simulator lags).
fl_wait_fw_t() {
  k=0
  while [ $k -lt $(($2 * 2)) ]; do
    t=$(tail -n 3 "$HIL_OUT/fw.log" | sed -n 's/^t=\([0-9]*\)\..*/\1/p' | tail -1)
    [ -n "$t" ] && [ "$t" -ge "$1" ] && return 0
    sleep 0.5
    k=$((k + 1))
  done
  return 1
}

# fl_injected KIND SECONDS: wait for devreach-sim's "injected KIND" line; prints its wall time.
fl_injected() {
  hil_wait_grep "$HIL_OUT/sim.log" "injected $1 " "$2" || return 1
  sed -n "s/.*injected $1 .*(wall \([0-9]*\) us).*/\1/p" "$HIL_OUT/sim.log" | head -1
}

# fl_before [T]: report the safe states before the fault (recovered by itself: fine, reported;
# latched: a failure). With T (wall us: the injection's, from fl_injected) the latch is judged
# by the last DEVREACH_STATUS before T, so that the check can come after the fault: an
# injection is due in simulated time, and a lockstep pair on an idle VM may reach it, and the
# firmware catch it, before the case's poll of the firmware's clock returns (lie_jump failed
# so, fc15, 17 Dec, when the simulator's step got cheaper). Without T: the newest status (the
# case makes its fault itself, after this check).
fl_before() {
  n=$(grep -c 'recovery: fault, safe state' "$HIL_OUT/fw.log")
  if [ -n "${1:-}" ]; then
    latched=$(fl_st_before 0 "$1" drv_latched) when="by the check" why="the fault's own included"
  else
    latched=$(fl_stf drv_latched) when="before the fault" why="late heartbeats on the VM"
  fi
  [ "$n" -gt 0 ] && hil_note "$when: $n safe state(s) the recovery policy handled ($why)"
  [ "$latched" = 1 ] && hil_fail "latched before the fault was made"
  return 0
}

# fl_torque_ok [ZERO_FROM [ZERO_TO]]: every Set_Input_Torque within the limits; zero in the window.
fl_torque_ok() {
  out=$("$HIL_PY" "$FL_FRAMES" torque --log "$FL_DUMP" --max $FL_TORQUE_MAX \
        ${1:+--zero-from "$1"} ${2:+--zero-to "$2"})
  rc=$?
  echo "$out" | sed 's/^/    /'
  if [ $rc -eq 0 ]; then hil_ok "every Set_Input_Torque within +-$FL_TORQUE_MAX N m${1:+, zero in the safe state}"
  else hil_fail "Set_Input_Torque frames outside the limits${1:+ or non-zero in the safe state}"; fi
}

# fl_dbc_ok [EXCLUDE]: the whole log decodes with tools/devreach.dbc
# (tests/hil/candump_check.py); EXCLUDE (an ERE) drops the frames the case itself forged from
# a node the DBC does not have (e.g. ' 129#').
fl_dbc_ok() {
  log=$FL_DUMP
  if [ -n "${1:-}" ]; then
    log="$HIL_OUT/candump-dbc.log"
    grep -v -E "$1" "$FL_DUMP" > "$log"
    echo "    (without the forged frames: $(grep -c -E "$1" "$FL_DUMP") matching '$1')"
  fi
  out=$("$HIL_PY" "$HIL_SRC/tests/hil/candump_check.py" --dbc "$HIL_SRC/tools/devreach.dbc" \
        --log "$log")
  rc=$?
  echo "$out" | tail -4 | sed 's/^/    /'
  [ $rc -eq 0 ] && hil_ok "every frame on the bus decodes with tools/devreach.dbc" \
    || hil_fail "frames that do not decode with tools/devreach.dbc"
}

# fl_map_kept TRIALS VISITED: stop both processes; devreach-fw saved its map; a new devreach-fw
# loads it with VISITED cells, and the last status said TRIALS trials: nothing learned since.
fl_map_kept() {
  hil_stop "$FL_SIM"
  hil_stop "$FL_FW"
  sleep 0.5
  tr=$(fl_stf trials)
  [ "$tr" = "$1" ] && hil_ok "trials stayed at $1 after the fault (nothing learned from the lie)" \
    || hil_fail "trials went from $1 to ${tr:-?} after the fault"
  grep -q 'map saved to' "$HIL_OUT/fw.log" || { hil_fail "devreach-fw saved no map"; return; }
  "$HIL_FW" --can "$HIL_CAN" --lcm "$HIL_LCM" --map "$FL_MAP" --mode evaluate --duration 0.5 \
    --quiet > "$HIL_OUT/fw-reload.log" 2>&1
  l=$(grep -m1 'map loaded from' "$HIL_OUT/fw-reload.log")
  v=$(echo "$l" | sed -n 's/.*, \([0-9]*\) cells visited).*/\1/p')
  if [ -n "$v" ] && [ "$v" = "$2" ]; then
    hil_ok "the saved map loads with the $2 cells it had when the fault came ($l)"
  else
    hil_fail "the saved map does not have the $2 cells of before the fault: '${l:-nothing loaded}'"
  fi
}


# fl_lie_caught NAME C0 L0 T_LIE LIMIT_S: the documented outcome of a lie the core catches
# (firmware/safety.h, README "A bus that lies"), the lie made at T_LIE, the logs marked at C0
# (candump) and L0 (LCM dump) before it, the trials and visited cells of the last status before
# it kept for the map check: within LIMIT_S s a DEVREACH_STATUS says the safe state (phase 4)
# with DR_FAULT_FEEDBACK_IMPLAUSIBLE; it stays latched (drv_latched 1: not a fault the policy
# clears) for 5 s, with no Clear_Errors on the bus; nothing learned after the lie; every
# torque within the limits and zero from the safe state on; the saved map reloads with the
# cells it had before the lie. FL_LEARN_FROM=caught (a lie the core documents as tolerated
# until something reveals it: a frozen estimate at rest, below the freeze check's torque):
# nothing learned after the catch, the saved map as it was at the catch, and what was learned
# in the tolerated window between the lie and the catch reported. Ends the case.
fl_lie_caught() {
  name=$1 c0=$2 l0=$3 t_lie=$4
  tr0=$(fl_st_before "$l0" "$t_lie" trials)
  vi0=$(fl_st_before "$l0" "$t_lie" visited)
  hil_note "before the lie: trials $tr0, $vi0 cells visited"
  t_safe=$(fl_wait_st "$l0" "$5" 'ph == 4 && bit(fl, 32)' $((t_lie - 200000)))
  if [ -n "$t_safe" ]; then
    hil_ok "caught: safe state with DR_FAULT_FEEDBACK_IMPLAUSIBLE $(( (t_safe - t_lie) / 1000 )) ms after the lie ($(grep "^$t_safe DEVREACH_STATUS" "$FL_LCM" | sed 's/.*\(faults=[^ ]*\).*/\1/'))"
  else
    hil_fail "no DEVREACH_STATUS with phase 4 and DR_FAULT_FEEDBACK_IMPLAUSIBLE within $5 s of the lie"
    t_safe=$t_lie
  fi
  [ -n "$(fl_wait_st "$l0" 10 'f["drv_latched"] == 1' "$t_safe")" ] && hil_ok "latched until an operator clears it (drv_latched 1)" \
    || hil_fail "not latched: the policy must not clear an implausible estimate by itself"
  c1=$(fl_off "$FL_DUMP")
  sleep 5
  c2=$(fl_off "$FL_DUMP")
  ce=$(head -c "$c2" "$FL_DUMP" | tail -c +$((c1 + 1)) | grep -c -E ' (018|038)#')
  [ "$ce" -eq 0 ] && hil_ok "5 s later: no Clear_Errors, $(grep '^t=' "$HIL_OUT/fw.log" | tail -n 1 | sed 's/.*\(phase=[^ ]* faults=[^ ]*\).*\(rec=.*\)/\1 \2/')" \
    || hil_fail "$ce Clear_Errors frames after the lie was caught"
  [ -n "$(fl_scan_st "$l0" 'ph != 4' "$t_safe")" ] && hil_fail "left the safe state without an operator"
  t_learn=$t_lie what="the lie"
  if [ "${FL_LEARN_FROM:-lie}" = caught ]; then
    nw=$(( $(fl_learned_after "$l0" "$t_lie") - $(fl_learned_after "$l0" "$t_safe") ))
    tr0=$(fl_st_before "$l0" $((t_safe + 1)) trials)
    vi0=$(fl_st_before "$l0" $((t_safe + 1)) visited)
    hil_note "learned in the tolerated window (the lie to the catch): $nw map messages; at the catch: trials $tr0, $vi0 cells visited"
    t_learn=$t_safe what="the catch"
  fi
  n=$(fl_learned_after "$l0" "$t_learn")
  [ "$n" -eq 0 ] && hil_ok "nothing learned after $what (no DEVREACH_MAP_CELL, no updated DEVREACH_TRIAL)" \
    || hil_fail "$n map updates after $what"
  hil_stop "$FL_FW"
  hil_stop "$FL_SIM"
  fl_dump_stop
  fl_map_kept "$tr0" "$vi0"
  fl_torque_ok $((t_safe + 5000))
  fl_dbc_ok "${FL_DBC_EXCLUDE:-}"
  hil_tail "$HIL_OUT/fw.log" 3
  hil_end "$name"
}
