#!/bin/sh
# netem: learning on a lossy, late bus. The kernel's netem qdisc on $HIL_CAN loses 1 % of the
# devreach frames and delays each by 5 ms, both directions (tests/faults' drop1 and delay5ms at
# once, on a real SocketCAN bus: in the VM, vcan has echo=1, so every socket receives a frame
# only after the qdisc). Then the learning case's three phases (tests/hil/lib.sh: hil_learn) in
# strict lockstep, paced:
#   - devreach-sim --lockstep-strict drives devreach-fw --lockstep-strict with STEP/ACK control
#     frames (CAN ids 0x7F0/0x7F1, tools/fw/fw_lockstep.h); the simulated time is the firmware's
#     only clock, so its feedback watchdog, driver-heartbeat timeout, recovery backoff and trial
#     timeouts count simulated time, and a stalled VM cannot cause a safe state.
#   - The control frames bypass netem: the root qdisc is a prio with two bands, a basic filter's
#     canid ematch (sff 0x7F0:0x7FE) sends them to band 1:1 (a plain pfifo); everything else
#     (torque set points, estimates, heartbeats, the probes below) goes to band 1:2, netem.
#     So the lockstep itself is never lost or delayed; what its frames bracket is.
#   - devreach-sim --pace: a STEP starts a STEP period (8 ms at the lockstep's 125 Hz) after the
#     one before at the earliest, and a late one is not caught up (fw_ls_pace_next), so the
#     simulated time never runs ahead of the wall clock: netem's 5 ms delay is at most
#     5 ms + 2 STEP periods (21 ms) of simulated time on a fast machine, less on a slow one
#     (one STEP: a frame sent in a step's turn arrives for the next one, or the one after).
#     Without --pace a fast host would turn 5 ms of wall clock into hundreds of simulated ms.
#     The bounds below then hold at any speed: loss, delay and the firmware's reaction to them
#     are bounded the same on a fast and a slow, loaded machine.
# The bounds of tests/faults (test_fault_inject.c) that one run can check:
#   - the firmware never goes to its safe state (lockstep: no stall can cause one either);
#   - no commanded torque leaves its limits: every Set_Input_Torque on the wire (candump, after
#     netem) is finite and within the firmware's torque_max, 8 N m (netem.check, on the host);
#   - the loss netem made is its probability within 5 standard deviations (tc -s of the netem
#     band: dropped over dropped + sent), the control band lost nothing, and the delay is there
#     (a probe's round trip through the netem band >= 5 ms);
#   - the firmware rejected no frame (no corruption: rej=0) and counted no CAN error;
#   - learning still converges: the evaluation error falls by at least 30 % (the learning
#     case's bound). tests/faults bounds the trained error by 1.5 x the fault-free one averaged
#     over 6 seeds of 134 trials: one seed's ratio measures the seed-to-seed scatter (its own
#     note), so a single hil run checks convergence instead.
# netem's loss is random (the kernel's PRNG) and the arrival of a delayed frame relative to the
# STEPs depends on the machine's speed, so the errors vary a little from run to run (unlike the
# learning case's): the verdict does not.
# Environment: HIL_TRAIN_TRIALS (default 40), HIL_EVAL_REACHES (default 2: 6 reaches per
# evaluation), HIL_SEED (the simulator's seed, default 1).
. "$HIL_SRC/tests/hil/lib.sh"
HIL_LEARN_LOCKSTEP=1
HIL_LS_SIM_ARGS=--pace
hil_need "$HIL_FW" "$HIL_SIM"
command -v tc >/dev/null || { echo "FAIL: no tc (iproute2) here"; exit 1; }

loss_pct=1
delay_ms=5
trials=${HIL_TRAIN_TRIALS:-40}
reps=${HIL_EVAL_REACHES:-2}
seed=${HIL_SEED:-1}
t_case=$(date +%s)
tc qdisc del dev "$HIL_CAN" root 2>/dev/null
# Both bands fed by the filter or the priomap (every priority to band 1:2, netem); the control
# band a pfifo with an explicit limit (vcan's txqueuelen is 0: a default pfifo would drop all).
if ! { tc qdisc add dev "$HIL_CAN" root handle 1: prio bands 2 priomap 1 1 1 1 1 1 1 1 1 1 1 1 1 1 1 1 &&
       tc qdisc add dev "$HIL_CAN" parent 1:1 handle 10: pfifo limit 100000 &&
       tc qdisc add dev "$HIL_CAN" parent 1:2 handle 20: netem loss "$loss_pct%" delay "${delay_ms}ms" limit 100000 &&
       tc filter add dev "$HIL_CAN" parent 1: prio 1 basic match 'canid(sff 0x7F0:0x7FE)' flowid 1:1; }; then
  echo "FAIL: the prio/netem qdiscs or the canid filter on $HIL_CAN (sch_prio, sch_netem, cls_basic, em_canid loaded?)"
  exit 1
fi
trap 'tc qdisc del dev "$HIL_CAN" root 2>/dev/null; hil_stop_all' EXIT
tc qdisc show dev "$HIL_CAN" | sed 's/^/    /'
tc filter show dev "$HIL_CAN" | sed 's/^/    /'

# The delay: one socket sends probe frames (id 0x7FF, unused by devreach: the netem band) and
# receives its own (CAN_RAW_RECV_OWN_MSGS): they come back through the qdisc, so each round trip
# takes at least the netem delay (lost probes, 1 %, are allowed). On a vcan with echo=0 the CAN
# core loops them back before the qdisc: no delay, and this check says so.
delays=$("$HIL_PY" - "$HIL_CAN" <<'PY'
import socket, struct, sys, time
s = socket.socket(socket.AF_CAN, socket.SOCK_RAW, socket.CAN_RAW)
s.setsockopt(socket.SOL_CAN_RAW, socket.CAN_RAW_RECV_OWN_MSGS, 1)
s.setsockopt(socket.SOL_CAN_RAW, socket.CAN_RAW_FILTER, struct.pack("=II", 0x7FF, 0x7FF))
s.bind((sys.argv[1],))
s.settimeout(1.0)
out = []
for i in range(20):
    t0 = time.monotonic()
    s.send(struct.pack("=IB3x8s", 0x7FF, 1, bytes([i]) + bytes(7)))
    try:
        while True:
            f = s.recv(16)
            if f[8] == i:
                out.append((time.monotonic() - t0) * 1000)
                break
    except socket.timeout:
        pass
print(" ".join("%.1f" % d for d in out))
PY
)
echo "probe round trips through the netem band (ms): $delays"
set -- $delays
mind=$(echo "$delays" | awk '{ m = 1e9; for (i = 1; i <= NF; i++) if ($i < m) m = $i; print (NF ? m : -1) }')
if [ $# -ge 15 ] && awk -v m="$mind" -v d="$delay_ms" 'BEGIN { exit !(m >= d) }'; then
  hil_ok "netem delays the frames: $# of 20 probes back, the fastest after $mind ms (>= $delay_ms ms)"
else
  hil_fail "probes: $# of 20 back, the fastest after $mind ms (want >= 15 back, each >= $delay_ms ms: netem delay not in the path?)"
fi

# The torque set points (0x00E, 0x02E) on the wire, for netem.check.
hil_candump "$HIL_OUT/torque.log" 00E:7FF,02E:7FF
hil_note "strict lockstep, paced (devreach-sim --pace): netem's ${delay_ms} ms is at most ${delay_ms} ms + 2 STEP periods of simulated time"
hil_learn "$trials" "$reps" "$seed"
learned=$?
hil_stop "$HIL_DUMP_PID"

# What the qdiscs did: per qdisc "Sent B bytes S pkt (dropped D, ...)".
stats=$(tc -s qdisc show dev "$HIL_CAN")
echo "$stats" | sed 's/^/    /'
band() { # <kind>: "sent dropped" of the qdisc of that kind
  echo "$stats" | awk -v k="$1" '/^qdisc/ { q = $2 } /Sent/ && q == k { for (i = 1; i <= NF; i++) { if ($i == "pkt") s = $(i - 1); if ($i == "(dropped") d = $(i + 1) } }
    END { sub(",", "", d); print s + 0, d + 0 }'
}
set -- $(band netem); sent=$1; dropped=$2
set -- $(band pfifo); ctl_sent=$1; ctl_dropped=$2
awk -v s="$sent" -v d="$dropped" -v p="$loss_pct" 'BEGIN { n = s + d; p /= 100; sd = sqrt(n * p * (1 - p))
  printf "netem band: %d frames, %d lost (%.3f %%), expected %.0f +- %.0f (5 sd)\n", n, d, n ? 100 * d / n : 0, n * p, 5 * sd
  exit !(n > 10000 && d > 0 && (d - n * p) ^ 2 <= (5 * sd + 1) ^ 2) }' \
  && hil_ok "netem lost $dropped of $((sent + dropped)) frames: 1 % within 5 sd" \
  || hil_fail "netem lost $dropped of $((sent + dropped)) frames: not 1 % within 5 sd (or too few frames)"
# The control band: every STEP and its ACK (2 per step answered), a HELLO and a QUIT per phase.
steps=$(sed -n 's/.*lockstep-strict: .*, \([0-9]*\) steps answered.*/\1/p' "$HIL_OUT"/eval0-sim.log "$HIL_OUT"/train-sim.log "$HIL_OUT"/eval1-sim.log 2>/dev/null | awk '{ s += $1 } END { print s + 0 }')
echo "control band: $ctl_sent frames, $ctl_dropped dropped; $steps steps answered in the three phases"
if [ "$ctl_dropped" -eq 0 ] && [ "$steps" -gt 0 ] && [ "$ctl_sent" -ge $((2 * steps)) ]; then
  hil_ok "the lockstep's control frames bypassed netem: $ctl_sent in the plain band (>= 2 x $steps steps), none lost"
else
  hil_fail "the control band: $ctl_sent frames, $ctl_dropped dropped, for $steps steps (want >= 2 per step, none dropped)"
fi

# The safe state: none at all. tests/faults allows none under 1 % loss and 5 ms delay, and in
# lockstep the VM's scheduling cannot make one (every timeout counts simulated time).
safe=""
for ph in eval0 train eval1; do
  for bits in $(sed -n 's/.*recovery: fault, safe state (DR_FAULT_\* bits) \([0-9]*\).*/\1/p' "$HIL_OUT/$ph-fw.log" 2>/dev/null); do
    safe="$safe $ph:0x$(printf %04x "$bits")"
  done
done
if [ -n "$safe" ] || [ "${HIL_SAFE_EPISODES:-0}" -gt 0 ]; then
  hil_fail "the firmware went to its safe state (phase:DR_FAULT_* bits):$safe (${HIL_SAFE_EPISODES:-0} episode(s) seen by the status lines)"
else
  hil_ok "the firmware never went to its safe state"
fi
if [ $learned -eq 0 ]; then
  for ph in eval0 train eval1; do
    last=$(grep '^t=' "$HIL_OUT/$ph-fw.log" | tail -1)
    case "$last" in
      *" rxerr=0 rej=0 "*) ;;
      *) hil_fail "phase $ph: the firmware rejected frames or counted CAN errors: $(echo "$last" | cut -c1-160)" ;;
    esac
  done
  if awk -v a="$HIL_E0" -v b="$HIL_E1" 'BEGIN { exit !(a > 0 && b <= 0.7 * a) }'; then
    hil_ok "with 1 % loss and 5 ms delay the error fell by $(awk -v a="$HIL_E0" -v b="$HIL_E1" 'BEGIN { printf "%.1f", 100 * (1 - b / a) }') % (at least 30 % wanted; seed $seed)"
  else
    hil_fail "with 1 % loss and 5 ms delay the error fell from $HIL_E0 to $HIL_E1 mm: less than 30 % (seed $seed)"
  fi
fi
grep -h -- '--pace:' "$HIL_OUT"/eval0-sim.log "$HIL_OUT"/train-sim.log "$HIL_OUT"/eval1-sim.log 2>/dev/null | sed 's/^/    /'
hil_note "netem: $(( $(date +%s) - t_case )) s in all"
hil_end netem
