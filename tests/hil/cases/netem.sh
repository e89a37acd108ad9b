#!/bin/sh
# netem: learning on a lossy, late bus. The kernel's netem qdisc on $HIL_CAN loses 1 % of the
# frames and delays every frame by 5 ms, both directions (tests/faults' drop1 and delay5ms at
# once, on a real SocketCAN bus: in the VM, vcan has echo=1, so every socket receives a frame
# only after the qdisc). Then the learning case's three phases (tests/hil/lib.sh: hil_learn).
# The bounds of tests/faults (test_fault_inject.c) that one run can check:
#   - the firmware never goes to its safe state (no lost heartbeat, no watchdog);
#   - no commanded torque leaves its limits: every Set_Input_Torque on the wire (candump, after
#     netem) is finite and within the firmware's torque_max, 8 N m (netem.check, on the host);
#   - the loss netem made is its probability within 5 standard deviations (tc -s: dropped over
#     dropped + sent), and the delay is there (a probe's round trip through the qdisc >= 5 ms);
#   - the firmware rejected no frame (no corruption: rej=0) and counted no CAN error;
#   - learning still converges: the evaluation error falls by at least 30 % (the learning
#     case's bound). tests/faults bounds the trained error by 1.5 x the fault-free one averaged
#     over 6 seeds of 134 trials: one seed's ratio measures the seed-to-seed scatter (its own
#     note), so a single hil run checks convergence instead.
# The firmware's feedback watchdog and driver-heartbeat timeout are scaled by HIL_SLOW (real
# time on a VM whose speed varies), and a safe state on a lost heartbeat or estimate stream that
# the firmware recovers from is reported, not failed (see below); any other fault fails.
# Environment: HIL_TRAIN_TRIALS (default 40), HIL_EVAL_REACHES (default 2: 6 reaches per
# evaluation; with 20 trials and 3 reaches one run fell 27 %, a target not yet trained), HIL_SEED (1).
. "$HIL_SRC/tests/hil/lib.sh"
hil_realtime_ok
hil_need "$HIL_FW" "$HIL_SIM"
command -v tc >/dev/null || { echo "FAIL: no tc (iproute2) here"; exit 1; }

loss_pct=1
delay_ms=5
trials=${HIL_TRAIN_TRIALS:-40}
reps=${HIL_EVAL_REACHES:-2}
seed=${HIL_SEED:-1}
tc qdisc del dev "$HIL_CAN" root 2>/dev/null
if ! tc qdisc add dev "$HIL_CAN" root netem loss "$loss_pct%" delay "${delay_ms}ms" limit 100000; then
  echo "FAIL: tc qdisc add dev $HIL_CAN root netem failed (sch_netem not loaded?)"
  exit 1
fi
trap 'tc qdisc del dev "$HIL_CAN" root 2>/dev/null; hil_stop_all' EXIT
hil_note "$(tc qdisc show dev "$HIL_CAN")"

# The delay: one socket sends probe frames (id 0x7FF, unused by devreach) and receives its own
# (CAN_RAW_RECV_OWN_MSGS): they come back through the qdisc, so each round trip takes at least
# the netem delay (lost probes, 1 %, are allowed). On a vcan with echo=0 the CAN core loops them
# back before the qdisc: no delay, and this check says so.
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
echo "probe round trips through the qdisc (ms): $delays"
set -- $delays
mind=$(echo "$delays" | awk '{ m = 1e9; for (i = 1; i <= NF; i++) if ($i < m) m = $i; print (NF ? m : -1) }')
if [ $# -ge 15 ] && awk -v m="$mind" -v d="$delay_ms" 'BEGIN { exit !(m >= d) }'; then
  hil_ok "netem delays the frames: $# of 20 probes back, the fastest after $mind ms (>= $delay_ms ms)"
else
  hil_fail "probes: $# of 20 back, the fastest after $mind ms (want >= 15 back, each >= $delay_ms ms: netem delay not in the path?)"
fi

# The torque set points (0x00E, 0x02E) on the wire, for netem.check.
hil_candump "$HIL_OUT/torque.log" 00E:7FF,02E:7FF
# The firmware's wall-clock timeouts, scaled by the VM's speed (a real-time case, issue 14): its
# feedback watchdog and driver-heartbeat timeout at twice lib.sh's 450 ms and the drivers' 500 ms,
# times HIL_SLOW (at most 5 s). A stalled VM (devreach-sim not scheduled for 0.5 s and more,
# measured on a loaded host) then does not take the arm to its safe state and lose the reaches
# of its evaluation (2 of 6 in one run); netem's 1 % loss and 5 ms delay cannot trip even the
# unscaled ones (5 heartbeats, ~110 estimates lost in a row).
HIL_FW_WATCHDOG_MS=$(hil_scale 900); [ "$HIL_FW_WATCHDOG_MS" -le 5000 ] || HIL_FW_WATCHDOG_MS=5000
hb_ms=$(hil_scale 1000); [ "$hb_ms" -le 5000 ] || hb_ms=5000
HIL_FW_PACE="--hb-timeout-ms $hb_ms"
hil_note "firmware timeouts (HIL_SLOW $HIL_SLOW): feedback watchdog $HIL_FW_WATCHDOG_MS ms, driver heartbeat $hb_ms ms"
hil_learn "$trials" "$reps" "$seed"
learned=$?
hil_stop "$HIL_DUMP_PID"

# What netem did: "Sent B bytes S pkt (dropped D, ...)".
stats=$(tc -s qdisc show dev "$HIL_CAN")
echo "$stats" | sed 's/^/    /'
set -- $(echo "$stats" | awk '/Sent/ { for (i = 1; i <= NF; i++) { if ($i == "pkt") s = $(i - 1); if ($i == "(dropped") d = $(i + 1) } } END { sub(",", "", d); print s + 0, d + 0 }')
sent=$1; dropped=$2
awk -v s="$sent" -v d="$dropped" -v p="$loss_pct" 'BEGIN { n = s + d; p /= 100; sd = sqrt(n * p * (1 - p))
  printf "netem: %d frames, %d lost (%.2f %%), expected %.0f +- %.0f (5 sd)\n", n, d, n ? 100 * d / n : 0, n * p, 5 * sd
  exit !(n > 10000 && d > 0 && (d - n * p) ^ 2 <= (5 * sd + 1) ^ 2) }' \
  && hil_ok "netem lost $dropped of $((sent + dropped)) frames: 1 % within 5 sd" \
  || hil_fail "netem lost $dropped of $((sent + dropped)) frames: not 1 % within 5 sd (or too few frames)"

# The safe state. tests/faults allows none under 1 % loss and 5 ms delay, and none of netem's
# making is allowed here either: an implausible estimate (DR_FAULT_FEEDBACK_IMPLAUSIBLE, 0x20:
# delayed, bunched estimates once tripped its jump check, issue 14), a driver error, a joint
# limit, a fault that latched. A lost heartbeat or estimate stream (DR_FAULT_DRIVER_HEARTBEAT,
# _FEEDBACK_WATCHDOG: the scaled timeouts above without a frame) is the VM's scheduling, not
# netem's: 1 % loss of a 10 Hz heartbeat and a 250 Hz stream cannot make such a gap (5 and ~110
# frames lost in a row), a stall of devreach-sim on a loaded host does (0.5 s and more). Those
# episodes, each recovered by the firmware's policy, are counted and reported, not failed: the
# verdict must not depend on the machine's load.
# A driver error (DR_FAULT_DRIVER_ERROR, 0x08) is the same when the simulator's drivers say their
# command watchdog tripped in that phase (its log: "watchdog trips A/B"): the firmware's torques
# stopped reaching them for the plant's watchdog_ms (1 s), a stall, not a lost frame.
timing=0; other=""
for ph in eval0 train eval1; do
  trips=$(sed -n 's/.*watchdog trips \([0-9]*\)\/\([0-9]*\).*/\1 \2/p' "$HIL_OUT/$ph-sim.log" 2>/dev/null | awk '{ s += $1 + $2 } END { print s + 0 }')
  ok_bits=3
  [ "$trips" -gt 0 ] && ok_bits=11
  for bits in $(sed -n 's/.*recovery: fault, safe state (DR_FAULT_\* bits) \([0-9]*\).*/\1/p' "$HIL_OUT/$ph-fw.log" 2>/dev/null); do
    if [ $((bits & ~ok_bits)) -eq 0 ]; then timing=$((timing + 1)); else other="$other $ph:0x$(printf %04x "$bits")"; fi
  done
done
if [ -n "$other" ]; then
  hil_fail "the firmware went to its safe state on faults netem may not cause (phase:DR_FAULT_* bits):$other"
elif [ "$timing" -gt 0 ]; then
  hil_note "note: $timing safe-state episode(s) on a lost heartbeat or estimate stream (a stalled VM; ${HIL_SAFE_EPISODES:-0} seen by the status lines), each recovered; no fault of netem's making"
  hil_ok "no safe state on a fault netem causes ($timing recovered episode(s) of the VM's scheduling)"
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
    hil_ok "with 1 % loss and 5 ms delay the error fell by $(awk -v a="$HIL_E0" -v b="$HIL_E1" 'BEGIN { printf "%.0f", 100 * (1 - b / a) }') % (at least 30 % wanted)"
  else
    hil_fail "with 1 % loss and 5 ms delay the error fell from $HIL_E0 to $HIL_E1 mm: less than 30 %"
  fi
fi
hil_end netem
