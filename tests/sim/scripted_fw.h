/* scripted_fw.h: a scripted stand-in for the firmware, for the simulator's tests and benchmark
 * only. It speaks CANSimple to the virtual drivers (its own float32 encoding), follows the gaze
 * protocol (TARGET at rest, HAND after a reach) and reaches with a joint PD controller to the
 * ground-truth IK of the fixation point: it cheats on purpose (it knows the plant) so that the
 * simulator's loop can be checked without the firmware. */
#ifndef SIM_TEST_ORACLE_H
#define SIM_TEST_ORACLE_H

#include "sim/world.h"

typedef struct {
    sim_world_t *w;
    hal_can_t *can;
    double q[2], qd[2];      /* latest estimates (rad, rad/s) */
    double goal[2];          /* joint goal (rad) */
    int phase;               /* 0 start, 1 wait target fix, 2 reach, 3 wait hand fix, 4 return */
    double t_phase_s, t_still_s;
    int got_fix, fix_kind;
    double fix_pan, fix_tilt;
    unsigned long estimates, fixations;
} scripted_fw_t;

/* Attach to world w, talking on can (the world's host port). */
void scripted_fw_init(scripted_fw_t *o, sim_world_t *w, hal_can_t *can);

/* The fixation sink to give the world (ctx = the scripted firmware). */
void scripted_fw_on_fixation(void *ctx, const sim_fixation_t *f);

/* One 1 ms firmware tick at now_us: read estimates, run the protocol, send torques. */
void scripted_fw_tick(scripted_fw_t *o, dr_us_t now_us);

#endif
