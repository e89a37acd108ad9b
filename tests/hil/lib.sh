# tests/hil/lib.sh: helpers of the hil cases (POSIX sh; sourced by tests/hil/cases/*.sh).
# A case runs with HIL_CAN, HIL_LCM, HIL_BUILD, HIL_SRC, HIL_OUT, HIL_PY, HIL_MODE set by
# tests/hil/hil-run. Every helper that fails says why on stdout (the console ctest shows).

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
  hil_bg "$log" "$HIL_SIM" --can "$HIL_CAN" --lcm "$HIL_LCM" --plant "$HIL_PLANT" --realtime \
    --truth-hz 0 "$@"
}

# hil_fw LOG ARGS...: devreach-fw on the bus at the hil rate and watchdog.
hil_fw() {
  log=$1
  shift
  hil_bg "$log" "$HIL_FW" --can "$HIL_CAN" --lcm "$HIL_LCM" --rate "$HIL_RATE" \
    --watchdog-ms "$HIL_FW_WATCHDOG_MS" "$@"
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

# hil_wait_exit PID SECONDS: wait for PID to end by itself; sets HIL_RC (124 on timeout, after
# which the process is killed).
hil_wait_exit() {
  pid=$1
  n=0
  lim=$(($2 * 4))
  while hil_alive "$pid" && [ $n -lt $lim ]; do sleep 0.25; n=$((n + 1)); done
  if hil_alive "$pid"; then
    hil_stop "$pid" KILL
    HIL_RC=124
    return 0
  fi
  HIL_RC=0
  wait "$pid" 2>/dev/null || HIL_RC=$?
}

# hil_wait_grep FILE REGEX SECONDS: wait until FILE has a line matching REGEX (grep -E).
hil_wait_grep() {
  n=0
  lim=$(($3 * 4))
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
