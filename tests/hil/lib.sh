# tests/hil/lib.sh: helpers of the hil cases (POSIX sh; sourced by tests/hil/cases/*.sh).
# A case runs with HIL_CAN, HIL_LCM, HIL_BUILD, HIL_SRC, HIL_OUT, HIL_PY, HIL_MODE set by
# tests/hil/hil-run (and HIL_SLOW, HIL_CALIB_MS: the speed it measured before the case). Every
# helper that fails says why on stdout (the console ctest shows).

HIL_FW="$HIL_BUILD/tools/fw/devreach-fw"
HIL_SIM="$HIL_BUILD/sim/devreach-sim"
HIL_PROBE="$HIL_BUILD/tests/hil/hil_lcm"
HIL_PLANT="$HIL_SRC/tests/hil/plants/hil.ini"
HIL_RATE=250               # the firmware's control rate = the hil plant's encoder rate (Hz)
# The firmware's feedback watchdog in the hil runs (ms): the core's 50 ms is tighter than the
# scheduling gaps a TCG VM on a shared, loaded 2-core host shows (tens of ms often, up to ~350 ms,
# measured); below the firmware's fixed 500 ms driver-heartbeat timeout.
HIL_FW_WATCHDOG_MS=450
HIL_DRV_WATCHDOG_MS=$(sed -n 's/^watchdog_ms *= *\([0-9]*\).*/\1/p' "$HIL_PLANT")
HIL_DRV_HB_HZ=$(sed -n 's/^heartbeat_rate_hz *= *\([0-9.]*\).*/\1/p' "$HIL_PLANT")
HIL_FAILS=0
HIL_PIDS=""
# The speed factor hil-run measured before the case (1: this 2-core host's VM when idle; 4: four
# times slower), and the same in percent for shell arithmetic. hil_wait_exit and hil_wait_grep
# scale their timeouts by it; cases scale their own allowances with hil_scale.
HIL_SLOW=${HIL_SLOW:-1}
HIL_SLOW_PCT=$(awk -v s="$HIL_SLOW" 'BEGIN { p = int(s * 100 + 0.5); print (p < 100) ? 100 : p }')

# hil_realtime_ok: the real-time cases' gate. Their bus runs on the wall clock (the drivers'
# heartbeats, the firmware's 500 ms heartbeat timeout), so a VM far slower than this host's
# cannot keep them: above HIL_SLOW_MAX (default 5, the issue's "4x slower machine" with room)
# the case is skipped (exit 77) and says why, rather than failing on the machine's speed. Under
# CI=true it fails instead, as hil-run does when there is no bus.
hil_realtime_ok() {
  max=${HIL_SLOW_MAX:-5}
  if [ "$HIL_SLOW_PCT" -gt $((max * 100)) ]; then
    if [ "${CI:-}" = true ]; then
      echo "FAIL: the VM runs ${HIL_SLOW}x slower than this host's idle VM (calibration loop $HIL_CALIB_MS ms); real-time cases need at most ${max}x (HIL_SLOW_MAX; CI=true: not skipping)"
      exit 1
    fi
    echo "SKIP: the VM runs ${HIL_SLOW}x slower than this host's idle VM (calibration loop $HIL_CALIB_MS ms); real-time cases need at most ${max}x (HIL_SLOW_MAX)"
    exit 77
  fi
}

# hil_scale N: the integer N (a time, s or ms) times HIL_SLOW, rounded up.
hil_scale() { echo $(( ($1 * HIL_SLOW_PCT + 99) / 100 )); }

# hil_note TEXT: one line of the case's narrative.
hil_note() { echo "[$(date +%H:%M:%S.%N | cut -c1-12)] $*"; }

# hil_fail TEXT: record a failed check (the case goes on; hil_end gives the verdict).
hil_fail() { echo "FAIL: $*"; HIL_FAILS=$((HIL_FAILS + 1)); }

# hil_ok TEXT: record a passed check.
hil_ok() { echo "ok: $*"; }

# hil_need FILE...: the executables the case needs; exit 1 naming the missing one.
hil_need() {
  for f in "$@"; do
    [ -x "$f" ] || { echo "FAIL: $f is not built (cmake --build $HIL_BUILD)"; exit 1; }
  done
}

# hil_warm: read the executables and their libraries once and run their --help, so that the
# first real start is not slowed by 9p reads and TCG's first translation (a 100+ ms stall of the
# simulator's encoder stream at the firmware's start, measured in the VM).
hil_warm() {
  for f in "$HIL_FW" "$HIL_SIM" "$HIL_PROBE"; do
    [ -x "$f" ] || continue
    cat "$f" $(ldd "$f" 2>/dev/null | awk '/=>/ { print $3 }') > /dev/null 2>&1
    "$f" --help > /dev/null 2>&1
  done
}

# hil_sim LOG ARGS...: devreach-sim on the bus with the hil plant, in real time (no ground truth
# on LCM: nothing in the hil cases reads it, and the VM needs the CPU).
hil_sim() {
  log=$1
  shift
  # shellcheck disable=SC2086
  hil_bg "$log" "$HIL_SIM" --can "$HIL_CAN" --lcm "$HIL_LCM" --plant "$HIL_PLANT" \
    ${HIL_SIM_PACE---realtime} --truth-hz 0 "$@"
}

# hil_fw LOG ARGS...: devreach-fw on the bus at the hil rate and watchdog.
hil_fw() {
  log=$1
  shift
  # shellcheck disable=SC2086
  hil_bg "$log" "$HIL_FW" --can "$HIL_CAN" --lcm "$HIL_LCM" --rate "$HIL_RATE" \
    --watchdog-ms "$HIL_FW_WATCHDOG_MS" ${HIL_FW_PACE:-} "$@"
}

# hil_now_us: wall clock in microseconds (the clock candump -L and hil_lcm dump stamp with).
hil_now_us() { echo $(( $(date +%s%N) / 1000 )); }

# hil_bg LOG CMD...: start CMD in the background, stdout and stderr into LOG; sets HIL_LAST_PID.
hil_bg() {
  log=$1
  shift
  "$@" > "$log" 2>&1 &
  HIL_LAST_PID=$!
  HIL_PIDS="$HIL_PIDS $HIL_LAST_PID"
}

# hil_alive PID: 0 when the process still runs (and is no zombie). Shell builtins only: under
# TCG every fork costs tens of ms of the CPU the two processes under test need.
hil_alive() {
  kill -0 "$1" 2>/dev/null || return 1
  read -r st < "/proc/$1/stat" 2>/dev/null || return 1
  st=${st##*) }
  [ "${st%% *}" != Z ]
}

# hil_stop PID [SIGNAL]: stop one process we started (default TERM, then KILL after 3 s).
hil_stop() {
  pid=$1
  sig=${2:-TERM}
  kill -s "$sig" "$pid" 2>/dev/null || return 0
  n=0
  while hil_alive "$pid" && [ $n -lt 15 ]; do sleep 0.2; n=$((n + 1)); done
  hil_alive "$pid" && kill -s KILL "$pid" 2>/dev/null
  wait "$pid" 2>/dev/null || true
}

# hil_stop_all: stop every process hil_bg started (used at the end and on exit).
hil_stop_all() {
  for p in $HIL_PIDS; do hil_stop "$p"; done
  HIL_PIDS=""
}
trap 'hil_stop_all' EXIT

# hil_wait_exit PID SECONDS: wait for PID to end by itself, SECONDS x HIL_SLOW at most; sets
# HIL_RC (124 on timeout, after which the process is killed).
hil_wait_exit() {
  pid=$1
  n=0
  lim=$(( $2 * 4 * HIL_SLOW_PCT / 100 ))
  while hil_alive "$pid" && [ $n -lt $lim ]; do sleep 0.25; n=$((n + 1)); done
  if hil_alive "$pid"; then
    hil_stop "$pid" KILL
    HIL_RC=124
    return 0
  fi
  HIL_RC=0
  wait "$pid" 2>/dev/null || HIL_RC=$?
}

# hil_wait_grep FILE REGEX SECONDS: wait until FILE has a line matching REGEX (grep -E), SECONDS x
# HIL_SLOW at most.
hil_wait_grep() {
  n=0
  lim=$(( $3 * 4 * HIL_SLOW_PCT / 100 ))
  while [ $n -lt $lim ]; do
    grep -Eq "$2" "$1" 2>/dev/null && return 0
    sleep 0.25
    n=$((n + 1))
  done
  return 1
}

# hil_candump FILE [FILTERS]: record the bus (candump -L) into FILE in the background; FILTERS
# (candump's id:mask list, e.g. 001:7FF,021:7FF) keep only those frames, filtered in the kernel.
# Sets HIL_DUMP_PID.
hil_candump() {
  # A large socket buffer: candump under TCG falls behind in bursts and must not drop frames.
  sysctl -qw net.core.rmem_max=8388608 2>/dev/null
  spec=$HIL_CAN
  [ -n "${2:-}" ] && spec="$HIL_CAN,$2"
  candump -L -r 8388608 "$spec" > "$1" 2>"$1.err" &
  HIL_DUMP_PID=$!
  HIL_PIDS="$HIL_PIDS $HIL_DUMP_PID"
}

# hil_drain FILE: wait until a recorder's FILE (candump -L) has stopped growing for 0.5 s, at most
# 10 s x HIL_SLOW: candump under TCG falls behind in bursts, and stopping it early loses what its
# socket still holds (the frames of the last seconds, measured on a loaded host).
hil_drain() {
  prev=-1; same=0; n=0; lim=$(( 40 * HIL_SLOW_PCT / 100 ))
  while [ $n -lt $lim ] && [ $same -lt 2 ]; do
    cur=$(wc -c < "$1" 2>/dev/null || echo 0)
    if [ "$cur" = "$prev" ]; then same=$((same + 1)); else same=0; fi
    prev=$cur
    sleep 0.25
    n=$((n + 1))
  done
}

# hil_dump_until FILE T_US: wait until the candump -L log FILE has a frame stamped T_US or later
# (the recorder has caught up with that time), at most 10 s x HIL_SLOW.
hil_dump_until() {
  n=0; lim=$(( 40 * HIL_SLOW_PCT / 100 ))
  while [ $n -lt $lim ]; do
    last=$(tail -n 1 "$1" 2>/dev/null | tr -d '()' | awk '{ printf "%.0f", $1 * 1e6 }')
    [ -n "$last" ] && [ "$last" -ge "$2" ] && return 0
    sleep 0.25
    n=$((n + 1))
  done
  return 1
}

# hil_slow_rates: for the real-time cases (protocol, drivers_silent, fw_killed, and the learning
# of learning and netem), the bus rates the measured speed allows: the firmware's control rate and the drivers' encoder rate
# (HIL_RATE, 250 Hz on this host's VM) become 125 Hz from HIL_SLOW 1.5 and 50 Hz from 3, both
# divisors of the 500 Hz physics; HIL_PLANT becomes a copy of the hil plant with that rate.
hil_slow_rates() {
  if [ "$HIL_SLOW_PCT" -ge 300 ]; then HIL_RATE=50
  elif [ "$HIL_SLOW_PCT" -ge 150 ]; then HIL_RATE=125
  else return 0; fi
  sed "s/^encoder_rate_hz *=.*/encoder_rate_hz = $HIL_RATE/" "$HIL_PLANT" > "$HIL_OUT/plant-slow.ini"
  HIL_PLANT="$HIL_OUT/plant-slow.ini"
  hil_note "HIL_SLOW $HIL_SLOW: control and encoder rate $HIL_RATE Hz (plant $HIL_PLANT)"
}

# hil_lcmdump FILE SECONDS: record devreach's LCM traffic, decoded, into FILE; sets HIL_LCM_PID.
hil_lcmdump() {
  "$HIL_PROBE" dump "$HIL_LCM" "$2" > "$1" 2>"$1.err" &
  HIL_LCM_PID=$!
  HIL_PIDS="$HIL_PIDS $HIL_LCM_PID"
}

# hil_tail FILE [N]: the last N lines (default 15) of a log, indented, for the console.
hil_tail() {
  echo "--- $1 (last ${2:-15} lines)"
  tail -n "${2:-15}" "$1" 2>/dev/null | sed 's/^/    /'
}

# hil_end NAME: stop what is left, print the verdict, exit 0 when no check failed.
hil_end() {
  hil_stop_all
  if [ "$HIL_FAILS" -eq 0 ]; then
    echo "$1: ok"
    exit 0
  fi
  echo "$1: $HIL_FAILS check(s) failed"
  exit 1
}

# ---------------------------------------------------------------------------------------------
# Learning over the bus (the cases learning and netem): devreach-fw and devreach-sim in real time
# (netem) or in strict lockstep (learning, HIL_LEARN_LOCKSTEP=1: devreach-sim --lockstep-strict
# drives devreach-fw --lockstep-strict, tools/fw/fw_ls_sync.h: every step, fixation and gaze
# request at the same simulated time whatever the machine's speed, so a seed gives the same
# errors in every run), three phases that carry the map in its file (as tools/experiment --can
# does):
#   eval0  evaluate the reflex-only map (devreach-fw --mode evaluate: no noise, no update; the
#          simulator's --scenario evaluate:R, R reaches per calibrated target);
#   train  N trials on random workspace targets (--scenario train:N, the simulator's --seed);
#          the map is saved at the end (SIGTERM);
#   eval1  evaluate again, the same targets, with the map loaded from its file.
# The evaluation uses tests/hil/plants/hil-eval.ini, whose calibrated targets lie between the
# reflexes (on the default ones the reflexes reach ~10 mm, measured: nothing to learn).

# hil_learn_phase NAME SCENARIO MODE TIMEOUT_S PLANT SEED: one pair of processes; 0 when the
# scenario finished without the safe state and the map was saved. TIMEOUT_S is scaled by HIL_SLOW
# in real time; in lockstep it is simulated seconds (devreach-sim --duration: a scenario not done
# by then fails, whatever the machine's speed), and the wall clock only ends a pair whose
# progress watchdog (HIL_LS_WATCHDOG_S, scaled) found no progress at all.
# HIL_LS_SIM_ARGS: more devreach-sim flags in lockstep (netem: --pace).
hil_learn_phase() {
  name=$1; scen=$2; fwmode=$3; lim=$(hil_scale "$4"); plant=$5; seed=$6
  t_phase=$(date +%s)
  if [ "${HIL_LEARN_LOCKSTEP:-0}" = 1 ]; then
    lim=$4
    wd=$(hil_scale "${HIL_LS_WATCHDOG_S:-60}")
    hil_note "phase $name: devreach-sim --scenario $scen --seed $seed, devreach-fw --mode $fwmode (strict lockstep, limit $lim s simulated, progress watchdog $wd s)"
    # Both on one CPU, as devreach-experiment --can pins them: they take turns, and a turn is a
    # context switch rather than a wake-up of the other vCPU (a host thread under TCG).
    pin=""
    command -v taskset > /dev/null 2>&1 && pin="taskset -c ${HIL_LS_CPU:-0}"
    # shellcheck disable=SC2086
    hil_bg "$HIL_OUT/$name-sim.log" $pin "$HIL_SIM" --can "$HIL_CAN" --lcm "$HIL_LCM" \
      --plant "$plant" --lockstep-strict --progress-watchdog "$wd" --truth-hz 0 \
      --scenario "$scen" --seed "$seed" --reaches "$HIL_OUT/$name.csv" --duration "$lim" \
      ${HIL_LS_SIM_ARGS:-}
    sim=$HIL_LAST_PID
    # shellcheck disable=SC2086
    hil_bg "$HIL_OUT/$name-fw.log" $pin "$HIL_FW" --can "$HIL_CAN" --lcm "$HIL_LCM" \
      --rate "$HIL_RATE" --watchdog-ms "$HIL_FW_WATCHDOG_MS" --lockstep-strict \
      --progress-watchdog "$wd" --map "$HIL_LEARN_MAP" --mode "$fwmode"
    fw=$HIL_LAST_PID
    # no wall-clock limit of its own: the watchdogs end a stalled pair, hil-run's timeout is
    # the backstop
    lim=1000000
  else
  hil_note "phase $name: devreach-sim --scenario $scen --seed $seed, devreach-fw --mode $fwmode (limit $lim s)"
  HIL_PLANT=$plant hil_sim "$HIL_OUT/$name-sim.log" --scenario "$scen" --seed "$seed" \
    --reaches "$HIL_OUT/$name.csv"
  sim=$HIL_LAST_PID
  sleep 0.3
  hil_fw "$HIL_OUT/$name-fw.log" --map "$HIL_LEARN_MAP" --mode "$fwmode" --duration $((lim + 10))
  fw=$HIL_LAST_PID
  fi
  n=0; safe=0; exited=0; sim_rc=0; stuck=0; last_r=""; last_n=0; in_safe=0
  HIL_SAFE_EPISODES=${HIL_SAFE_EPISODES:-0}
  # 40 s (x HIL_SLOW) without a new trial or phase (a reach takes ~3-5 s) is a stuck run (real
  # time; in lockstep the progress watchdogs judge).
  stuck_ticks=$(hil_scale 80)
  [ "${HIL_LEARN_LOCKSTEP:-0}" = 1 ] && stuck_ticks=1000000000
  while hil_alive "$sim" && [ $n -lt $((lim * 2)) ]; do
    st=$(grep '^t=' "$HIL_OUT/$name-fw.log" | tail -1)
    case "$st" in
      *LATCHED*)
        # Its recovery policy gave up (too many tries a minute): nothing more will happen.
        hil_fail "phase $name: the firmware's faults latched (recovery gave up): $(echo "$st" | cut -c1-120)"
        hil_stop "$sim"
        hil_stop "$fw"
        return 1 ;;
      *phase=safe*)
        # The simulator's drivers go quiet when its scenario is done: the safe state then is
        # normal. Before that it is a late driver heartbeat or estimate (a VM stalled longer
        # than the firmware's watchdogs): its recovery policy re-arms the drivers, the phase
        # goes on; it is counted and reported. One it does not recover from stops progress.
        if [ $in_safe -eq 0 ]; then
          in_safe=1
          k=0
          while hil_alive "$sim" && [ $k -lt 8 ]; do sleep 0.25; k=$((k + 1)); done
          if ! hil_alive "$sim"; then
            exited=1
            HIL_RC=0
            wait "$sim" 2>/dev/null || HIL_RC=$?
            [ "$HIL_RC" -eq 0 ] || { safe=1; sim_rc=$HIL_RC; }
            break
          fi
        fi ;;
      *)
        if [ $in_safe -eq 1 ]; then
          in_safe=0
          HIL_SAFE_EPISODES=$((HIL_SAFE_EPISODES + 1))
          hil_note "phase $name: the firmware recovered from a safe state ($(grep -c 'phase=safe' "$HIL_OUT/$name-fw.log") status line(s) so far)"
        fi ;;
    esac
    sleep 0.5
    n=$((n + 1))
    if [ $((n % 20)) -eq 0 ]; then
      r=$(sed -n 's/.* phase=\([a-z-]*\) .* trials=\([0-9]*\) .*/\2 \1/p' "$HIL_OUT/$name-fw.log" | tail -1)
      if [ "$r" != "$last_r" ]; then last_r=$r; last_n=$n
      elif [ $((n - last_n)) -ge "$stuck_ticks" ]; then stuck=1; break; fi
    fi
  done
  [ $in_safe -eq 1 ] && [ $exited -eq 0 ] && safe=1
  rc_ok=1
  if [ $stuck -eq 1 ]; then
    hil_fail "phase $name: the firmware made no progress for $((stuck_ticks / 2)) s (same trial and phase): $(grep '^t=' "$HIL_OUT/$name-fw.log" | tail -1 | cut -c1-100)"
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
    [ $HIL_SAFE_EPISODES -eq 0 ] || hil_note "note: $HIL_SAFE_EPISODES safe-state episode(s) so far, each recovered by the firmware (late heartbeats on a loaded VM)"
  fi
  if [ "${HIL_LEARN_LOCKSTEP:-0}" = 1 ]; then
    # devreach-sim sent QUIT at the end: devreach-fw saves its map and exits by itself
    k=0
    while hil_alive "$fw" && [ $k -lt 40 ]; do sleep 0.25; k=$((k + 1)); done
    grep -q 'scenario done' "$HIL_OUT/$name-sim.log" ||
      { hil_fail "phase $name: devreach-sim's scenario $scen was not done in $4 s simulated"; rc_ok=0; }
    grep -h 'lockstep-strict' "$HIL_OUT/$name-sim.log" "$HIL_OUT/$name-fw.log" | sed 's/^/    /'
  fi
  hil_stop "$fw" TERM
  grep -q 'map saved to' "$HIL_OUT/$name-fw.log" || { hil_fail "phase $name: the firmware did not save its map"; rc_ok=0; }
  hil_note "phase $name: $(( $(date +%s) - t_phase )) s"
  hil_tail "$HIL_OUT/$name-sim.log" 1
  grep -E 'map (loaded|saved)|no map|reflexes only' "$HIL_OUT/$name-fw.log" | sed 's/^/    /'
  [ $rc_ok -eq 1 ]
}

# hil_mean_error CSV: "mean n" of the error_mm column over the evaluation reaches (target >= 0).
hil_mean_error() {
  awk -F, 'NR > 1 && $3 >= 0 { s += $8; n++ } END { if (n) printf "%.2f %d\n", s / n, n; else print "nan 0" }' "$1"
}

# hil_learn TRIALS EVAL_REACHES SEED: the three phases; sets HIL_E0, HIL_E1 (mean evaluation
# errors, mm) and checks each evaluation has 3 x EVAL_REACHES reaches and eval1 loaded the map.
# 0 when every phase ran (the errors are then set).
hil_learn() {
  trials=$1; reps=$2; lseed=$3
  HIL_LEARN_MAP="$HIL_OUT/map.bin"
  rm -f "$HIL_LEARN_MAP".* "$HIL_OUT"/eval0.csv "$HIL_OUT"/eval1.csv "$HIL_OUT"/train.csv
  hil_warm
  eplant="$HIL_SRC/tests/hil/plants/hil-eval.ini"
  if [ "${HIL_LEARN_LOCKSTEP:-0}" = 1 ]; then
    # Strict lockstep (a case about logic, issue 14): devreach-sim's STEP frames are the only
    # clock, devreach-fw ticks on each complete set of estimates: what is learned does not
    # depend on the machine's speed. At 125 Hz (control and encoder rate, a STEP every 4
    # physics steps of 2 ms; the real-time cases' rate on a slow VM): each STEP is a round
    # trip between the two processes, which under TCG on a loaded host costs ~8 ms of wall
    # clock (measured: 500 Hz ran at 0.07x real time, a run took ~25 min).
    HIL_RATE=${HIL_LS_RATE:-125}
    for pl in HIL_PLANT eplant; do
      eval "src=\$$pl"
      sed -e "s/^encoder_rate_hz *=.*/encoder_rate_hz = $HIL_RATE/" \
          -e "s/^heartbeat_rate_hz *=.*/heartbeat_rate_hz = 100/" "$src" > "$HIL_OUT/$pl-ls.ini"
      eval "$pl=\$HIL_OUT/$pl-ls.ini"
    done
    hil_note "strict lockstep: devreach-sim --lockstep-strict, devreach-fw --lockstep-strict at $HIL_RATE Hz"
  else
    # On a slow VM, the bus rates it sustains (hil_slow_rates), the evaluation plant's too.
    hil_slow_rates
  fi
  if [ "$HIL_RATE" != 250 ] && [ "${HIL_LEARN_LOCKSTEP:-0}" != 1 ]; then
    sed "s/^encoder_rate_hz *=.*/encoder_rate_hz = $HIL_RATE/" "$eplant" > "$HIL_OUT/plant-eval-slow.ini"
    eplant="$HIL_OUT/plant-eval-slow.ini"
  fi
  # a reach of the evaluation takes ~4 s, a training trial ~3-5 s (real time, this host)
  elim=$((reps * 3 * 6 + 20))
  hil_learn_phase eval0 "evaluate:$reps" evaluate "$elim" "$eplant" "$lseed" &&
    hil_learn_phase train "train:$trials" train $((trials * 6 + 20)) "$HIL_PLANT" "$lseed" &&
    hil_learn_phase eval1 "evaluate:$reps" evaluate "$elim" "$eplant" "$lseed" || return 1
  set -- $(hil_mean_error "$HIL_OUT/eval0.csv"); HIL_E0=$1; n0=$2
  set -- $(hil_mean_error "$HIL_OUT/eval1.csv"); HIL_E1=$1; n1=$2
  want=$((3 * reps))
  [ "$n0" -eq $want ] || hil_fail "reflex-only evaluation: $n0 reaches in eval0.csv, want $want"
  [ "$n1" -eq $want ] || hil_fail "trained evaluation: $n1 reaches in eval1.csv, want $want"
  grep -q 'map loaded from .*cells visited' "$HIL_OUT/eval1-fw.log" \
    || hil_fail "the trained evaluation did not load the trained map"
  paste -d, "$HIL_OUT/eval0.csv" "$HIL_OUT/eval1.csv" | awk -F, -v k=11 'NR > 1 { printf "  target (%s, %s) mm: reflex-only %s mm, trained %s mm\n", $4, $5, $8, $(8 + k) }'
  echo "evaluation error: reflex-only $HIL_E0 mm ($n0 reaches), after $trials trials $HIL_E1 mm ($n1 reaches)"
  return 0
}

# 0 if the unprivileged user (nobody, 65534) can read and search/run each path: not so for a
# checkout under a private directory (mktemp -d makes it 0700). runner_no_path needs it.
hil_nobody_reaches() { # <path>...
  for _p in "$@"; do
    setpriv --reuid=65534 --regid=65534 --clear-groups test -r "$_p" -a -x "$_p" || return 1
  done
  return 0
}
