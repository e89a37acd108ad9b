/* head_drv.h: the head's two motors as virtual ODrive axes in position control (prefix
 * sim_hdrv_), on a CAN port of their own (the same bus as the arm's drivers: default nodes 2 pan
 * and 3 tilt; the arm's are 0 and 1). Issue 15, docs/head.md.
 *
 * The protocol side is the arm drivers' (sim/drivers.h, sim_drv_t): axis states, latched
 * errors, Clear_Errors, Estop, Reboot, the command watchdog, heartbeats and encoder estimates
 * at their rates, RTR Get_Encoder_Estimates, the same frame layouts (CANSimple 0.6). On top of
 * it, what a position-controlled ODrive adds:
 *   Set_Input_Pos (0x00C): f32 Input_Pos (turns) at bytes 0-3, i16 Vel_FF (0.001 turns/s) at
 *     4-5, i16 Torque_FF (0.001 N m) at 6-7, little-endian; DLC 4..8 (missing feed-forwards
 *     read 0); NaN or infinite Input_Pos rejected;
 *   Set_Controller_Mode (0x00B): POSITION_CONTROL (3) with input mode PASSTHROUGH (1) or
 *     POS_FILTER (3); other modes are refused (counted, the axis keeps its mode);
 *   entering CLOSED_LOOP_CONTROL: input and set points start at the position estimate (the axis
 *     holds where it is, as ODrive does).
 * The controller is ODrive's (Firmware/MotorControl/controller.cpp), run at cfg.loop_hz:
 *   POS_FILTER: accel = kp (input_pos - pos_sp) + ki (vel_ff - vel_sp), ki = 2 bw, kp = ki^2 / 4
 *     (critically damped, bw = input_filter_bandwidth); vel_sp += accel dt; pos_sp += vel_sp dt;
 *     torque_sp = accel x inertia (turns/s^2 x 2 pi x kg m^2);
 *   PASSTHROUGH: pos_sp = input_pos, vel_sp = vel_ff, torque_sp = torque_ff;
 *   vel_des = clamp(vel_sp + pos_gain (pos_sp - pos), +-vel_limit);
 *   torque = clamp(torque_sp + vel_gain (vel_des - vel) + integrator, +-torque_limit), the
 *     integrator += vel_integrator_gain (vel_des - vel) dt (x 0.99 instead while limited);
 *   |vel| > vel_limit_tolerance x vel_limit latches VELOCITY_LIMIT_VIOLATION (0x8000) and drops
 *     the axis to IDLE (tolerance 0: off).
 * The plant: the motor's rotor and the head's axis, inertia J (kg m^2, at the motor) and viscous
 * friction b: J dw/dt = torque - b w (w rad/s = 2 pi vel), semi-implicit Euler at loop_hz. The
 * joint is q = zero_rad + dir x 2 pi x pos / gear. The head's end stops (min_rad, max_rad) stop
 * the joint dead (counted once per contact). No gravity (a balanced pan-tilt head). In IDLE the
 * axis coasts. The estimates are the motor's position and speed (turns, quantised to
 * encoder_cpr counts per motor turn). */
#ifndef SIM_HEAD_DRV_H
#define SIM_HEAD_DRV_H

#include <stddef.h>
#include <stdint.h>

#include "common/dims.h"
#include "hal/can.h"
#include "sim/drivers.h"
#include "sim/plant.h"

#define SIM_HDRV_ERROR_VELOCITY_LIMIT_VIOLATION 0x00008000u /* ODriveError (0.6) */

typedef struct {
    uint8_t node;                  /* CAN node id (pan 2, tilt 3) */
    double gear;                   /* motor turns per joint turn (1) */
    double dir;                    /* +1 or -1: joint direction per motor direction */
    double zero_rad;               /* joint angle at motor position 0 turns (0) */
    double min_rad, max_rad;       /* the joint's end stops (the plant's head ranges) */
    double pos_gain;               /* controller.config.pos_gain, (turns/s) / turn (40) */
    double vel_gain;               /* controller.config.vel_gain, N m / (turns/s) (0.16) */
    double vel_integrator_gain;    /* controller.config.vel_integrator_gain, N m / turn (0.32) */
    double vel_limit;              /* controller.config.vel_limit, turns/s (2) */
    double vel_limit_tolerance;    /* overspeed error above this x vel_limit (1.2; 0: off) */
    double torque_limit_nm;        /* motor.config.torque_lim (0.5 N m) */
    double input_filter_bandwidth; /* controller.config.input_filter_bandwidth, 1/s (20) */
    double inertia_kgm2;           /* rotor and head axis at the motor (2.5e-4 kg m^2) */
    double friction_nms;           /* viscous friction, N m / (rad/s) (1e-4) */
    double encoder_cpr;            /* counts per motor turn in the estimates (16384; 0: exact) */
    double loop_hz;                /* controller rate (8000; ODrive's current loop rate) */
    uint32_t enc_period_us;        /* estimates period (10000: ODrive's encoder_msg_rate_ms 10) */
    uint32_t hb_period_us;         /* heartbeat period (100000) */
    uint32_t watchdog_us;          /* command watchdog (0: off; axis.config.watchdog_timeout) */
} sim_hdrv_cfg_t;

typedef struct {
    uint32_t pos_cmds;             /* Set_Input_Pos accepted */
    uint32_t mode_refused;         /* Set_Controller_Mode with a mode not modelled */
    uint32_t stop_hits;            /* contacts with an end stop */
    uint32_t overspeed;            /* VELOCITY_LIMIT_VIOLATION latched */
    uint32_t torque_limited;       /* controller steps at the torque limit */
} sim_hdrv_stats_t;

typedef struct {
    sim_drv_t drv;                 /* protocol side: state, errors, watchdog, rates, counters
                                      (drv.stats.rejected counts this axis' bad frames too) */
    sim_hdrv_cfg_t cfg;
    double input_pos, input_vel, input_torque; /* turns, turns/s, N m (last Set_Input_Pos) */
    double pos_sp, vel_sp, torque_sp;          /* the controller's set points */
    double integrator_nm;
    double pos_turns, vel_turnsps; /* the motor (ground truth) */
    double torque_nm;              /* applied at the last controller step */
    int at_stop;                   /* in contact with an end stop (-1 low, 1 high, 0 none) */
    sim_hdrv_stats_t stats;
} sim_hdrv_t;

/* The two head axes on one port. */
typedef struct {
    sim_hdrv_t ax[DR_N_HEAD_AXES]; /* pan, tilt */
    hal_can_t *can;
    uint32_t foreign;              /* frames for other nodes (the arm's), ignored */
} sim_hdrv_bank_t;

/* Defaults of axis ax (0 pan, 1 tilt) for plant p: node 2 + ax, the head's range as end stops,
 * the gains and limits above. */
void sim_hdrv_cfg_default(sim_hdrv_cfg_t *c, const sim_plant_t *p, int ax);

/* Set one key of c from "KEY=VALUE" (keys: node, gear, dir, zero_rad, min_rad, max_rad,
 * pos_gain, vel_gain, vel_integrator_gain, vel_limit, vel_limit_tolerance, torque_limit_nm,
 * input_filter_bandwidth, inertia_kgm2, friction_nms, encoder_cpr, loop_hz, encoder_rate_hz,
 * heartbeat_rate_hz, watchdog_ms): 0, or -1 with the reason in err (unknown key, not a number,
 * out of range). */
int sim_hdrv_cfg_set(sim_hdrv_cfg_t *c, const char *kv, char *err, size_t errlen);

/* Check a configuration (gear non-zero, dir +-1, positive gains, rates, inertia; min < max):
 * 0, or -1 with the reason in err. */
int sim_hdrv_cfg_check(const sim_hdrv_cfg_t *c, char *err, size_t errlen);

/* Reset one axis at joint angle q0_rad: IDLE, no error, at rest; first frames due at now_us. */
void sim_hdrv_init(sim_hdrv_t *a, const sim_hdrv_cfg_t *cfg, double q0_rad, dr_us_t now_us);

/* Handle one frame addressed to a's node at now_us (Set_Input_Pos and Set_Controller_Mode here,
 * every other command as the arm's drivers do). */
void sim_hdrv_handle(sim_hdrv_t *a, const hal_can_frame_t *f, dr_us_t now_us);

/* Advance the axis by dt_s: ceil(dt_s x loop_hz) controller and plant steps. */
void sim_hdrv_step(sim_hdrv_t *a, double dt_s);

/* The joint angle (rad) and speed (rad/s) of the axis now. */
void sim_hdrv_joint(const sim_hdrv_t *a, double *q_rad, double *qd_radps);

/* Bank: both axes (cfg[0] pan, cfg[1] tilt) on port can, at joint angles q0 (rad), at now_us. */
void sim_hdrv_bank_init(sim_hdrv_bank_t *b, const sim_hdrv_cfg_t cfg[DR_N_HEAD_AXES],
                        const double q0_rad[DR_N_HEAD_AXES], hal_can_t *can, dr_us_t now_us);

/* Take every waiting frame from the port, dispatch the two nodes' frames, count the others;
 * then run the watchdogs. Returns the number of frames taken. */
int sim_hdrv_bank_poll(sim_hdrv_bank_t *b, dr_us_t now_us);

/* Step both axes by dt_s and give their joint angles and speeds. */
void sim_hdrv_bank_step(sim_hdrv_bank_t *b, double dt_s, double q_rad[DR_N_HEAD_AXES],
                        double qd_radps[DR_N_HEAD_AXES]);

/* Send what is due at now_us: estimates (period or RTR) and heartbeats. Returns frames sent. */
int sim_hdrv_bank_publish(sim_hdrv_bank_t *b, dr_us_t now_us);

#endif
