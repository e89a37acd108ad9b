/* fw_ls_sync.h: the decisions of the strict lockstep that need no bus (prefix fw_ls_):
 * devreach-sim --lockstep-strict drives devreach-fw --lockstep-strict with the experiment's
 * STEP/ACK control frames (tools/fw/fw_lockstep.h), one physics step per turn:
 *
 *   sim: STEP(now, fixations so far) -> fw: the fixations fenced in, dr_app_poll(now), a tick
 *   when fw_ls_tick_due, ACK(gaze seq) -> sim: its frames to the drivers, the gaze request
 *   fenced in (fw_ls_gaze_t), sim_world_step(now), now += dt, STEP ...
 *
 * Time on both sides is the STEP's simulated time: the firmware's timeouts (feedback watchdog,
 * driver heartbeats, recovery backoff, trial timeouts) count it. The wall clock decides only
 * one thing: fw_ls_watchdog_t, "no progress at all for S seconds", after which each side reports
 * what it saw last and exits. */
#ifndef FW_LS_SYNC_H
#define FW_LS_SYNC_H

#include <stdint.h>

/* Progress watchdog (wall-clock seconds, the caller's clock). */
typedef struct {
    double limit_s; /* no progress for longer than this: expired */
    double last_s;  /* the last progress */
} fw_ls_watchdog_t;

/* Start the watchdog at now_s with limit_s (> 0). */
void fw_ls_watchdog_init(fw_ls_watchdog_t *w, double limit_s, double now_s);
/* Progress was made at now_s. */
void fw_ls_watchdog_progress(fw_ls_watchdog_t *w, double now_s);
/* 1 when nothing progressed for more than limit_s before now_s (now_s - last_s > limit_s). */
int fw_ls_watchdog_expired(const fw_ls_watchdog_t *w, double now_s);

/* Whether the firmware ticks in the STEP at now_us (simulated): 1 when a complete set of
 * estimates is in (ready), or when 2 control periods of simulated time passed since the last
 * tick (the estimates stopped: the core's feedback watchdog and the driver-heartbeat checks
 * then run, in simulated time); else 0. Differences wrap (dr_us_t arithmetic). */
int fw_ls_tick_due(int ready, uint32_t now_us, uint32_t last_tick_us, uint32_t period_us);

/* Whether a periodic event (status line, --duration) with period_us is due at now_us since the
 * simulated time since_us: now_us - since_us >= period_us (wrapping). */
int fw_ls_elapsed(uint32_t now_us, uint32_t since_us, uint32_t period_us);

/* Real-time pacing of the strict lockstep (devreach-sim --lockstep-strict --pace): the wall-clock
 * time (s) before which the next STEP must not start, given the time this STEP was due (due_s),
 * the time it started (start_s >= due_s) and the STEPs' simulated period (period_s > 0):
 * max(due_s + period_s, start_s). A STEP late by less than a period (a sleep's overshoot) keeps
 * the schedule; one later than that (a stalled machine) restarts it there, so lost time is never
 * caught up. Hence in any wall-clock interval of length W at most W / period_s + 2 STEPs start:
 * the simulated time runs no faster than the wall clock (up to 2 periods), and a frame a bus
 * delays by D wall-clock seconds arrives at most D + 2 periods of simulated time late. */
double fw_ls_pace_next(double due_s, double start_s, double period_s);

#define FW_LS_GAZE_Q 16u

/* The simulator's gaze fence: gaze requests come on LCM whenever the network delivers them;
 * the step acts on the one the firmware's answer announces (its gaze seq), never earlier. */
typedef struct {
    uint8_t look_at[FW_LS_GAZE_Q];
    uint16_t seq[FW_LS_GAZE_Q];
    unsigned n;       /* requests received, not yet taken */
    uint16_t taken;   /* the firmware's gaze seq up to which requests were acted on */
    uint32_t dropped; /* requests pushed out of a full fence (the oldest go first) */
} fw_ls_gaze_t;

/* Empty fence; taken: the firmware's gaze seq in its HELLO (requests made before). */
void fw_ls_gaze_init(fw_ls_gaze_t *g, uint16_t taken);
/* A request received (look_at, its seq). A full fence drops its oldest. */
void fw_ls_gaze_push(fw_ls_gaze_t *g, uint8_t look_at, uint16_t seq);
/* The request an answer announced (want_seq: the answer's gaze seq): 0 when none is owed
 * (want_seq == taken); 1 when it is here (*look_at set; older ones and repeats discarded,
 * taken = want_seq); -1 when it was announced but has not arrived yet (wait and call again). */
int fw_ls_gaze_take(fw_ls_gaze_t *g, uint16_t want_seq, uint8_t *look_at);

/* What an answer is to a request (op, the STEP's seq arg): */
#define FW_LS_ACK_OK 0     /* the answer to it */
#define FW_LS_ACK_SKIP 1   /* a repeated HELLO (the firmware announcing itself): ignore */
#define FW_LS_ACK_WRONG -1 /* an answer to another request or step, or an op that failed */
/* Classify answer (op, arg, flags) against the request (want_op, want_arg; want_arg is checked
 * for FW_LS_STEP only). */
int fw_ls_ack_match(uint8_t op, uint8_t arg, uint8_t flags, uint8_t want_op, uint8_t want_arg);

#endif
