/* arm.h: the ODE model of the arm (paper section 3): two links on two hinge joints with
 * vertical axes, so that the arm moves in the horizontal plane; the table carries its weight
 * (no gravity in the model). Joint friction is viscous plus Coulomb, applied as joint torques:
 * tau_f = -b qd - tau_c tanh(qd / v_c). Joint stops are ODE hinge stops. Contacts between the
 * forearm or the hand and the torso are found in the plane (sim/contact.h) and resolved as ODE
 * contact joints' rows (frictionless, soft). Torques reach the joints through
 * dJointAddHingeTorque, one fixed step at a time; a step with no stop row and no contact is
 * ODE's own arithmetic done here, and a step with them the same rows solved here as ODE's LCP
 * defines them (sim_arm_step).
 *
 * ODE works in SI units inside; this API speaks millimetres and radians (sim/plant.h frame).
 * The firmware never sees any of this: it only sees the drivers' encoder estimates. */
#ifndef SIM_ARM_H
#define SIM_ARM_H

#include <ode/ode.h>

#include "sim/plant.h"

typedef struct {
    const sim_plant_t *plant;
    dWorldID world;
    dJointGroupID contacts;
    dBodyID body[2];      /* upper arm, forearm (with the hand's mass) */
    dJointID hinge[DR_N_JOINTS];    /* shoulder (world, upper arm), elbow (upper arm, forearm) */
    dGeomID link_geom[DR_N_JOINTS]; /* grey capsules (camera and contacts) */
    dGeomID marker_geom;  /* red disc on the hand */
    double com_m[DR_N_JOINTS];      /* centre of mass of each body along its link (m) */
    double applied_nm[DR_N_JOINTS]; /* torques applied at the last step (commanded + friction) */
    unsigned long contacts_made; /* torso contacts found so far (one per shape and step) */
    int n_contacts;       /* the contacts of this step (torso_contacts), at most 2: */
    struct {
        double pos_m[3], normal[3], depth_m; /* ODE's dContactGeom of the forearm's contact */
    } contact[2];
    /* the hinges' own step (sim_arm_step): what ODE keeps inside its joints and bodies,
     * computed as ODE computed it at sim_arm_init (setAnchors, setAxes, dBodySetMass) */
    double hinge_anchor_m[DR_N_JOINTS][2][4]; /* anchor in each attached body's frame */
    double hinge_axis[DR_N_JOINTS][2][4];     /* axis in each attached body's frame */
    double hinge_qrel[DR_N_JOINTS][4];        /* the bodies' relative rotation at 0 rad
                                                 (computeInitialRelativeRotation) */
    double inv_i_body[2][12];                 /* I^-1 in the body frame (dMatrix3) */
    double inv_mass_kg[2];
    int ode_step_only;     /* 1: every step through dWorldStep (the reference; tests; set by
                              sim_arm_init when the own step is not ODE's here) */
    struct {               /* ODE's own arrays of each body (dBodyGet*: fixed for its life) */
        const dReal *pos, *rot, *quat, *lvel, *avel, *force, *torque;
    } ode[2];
    double erp, cfm;       /* the world's (dWorldGetERP, dWorldGetCFM: never changed) */
    double stop_erp[DR_N_JOINTS], stop_cfm[DR_N_JOINTS]; /* each hinge's (dParamStopERP/CFM) */
    double q_rad[DR_N_JOINTS], qd_radps[DR_N_JOINTS]; /* ODE's hinge angles and rates of the
                          state as it is: read once after every change of it (init, set, step) */
    double axis_w[DR_N_JOINTS][3]; /* each hinge's axis in the world (R0 axis1), read with them */
    unsigned long own_steps, ode_steps; /* steps taken each way (own: with or without LCP) */
    unsigned long planar_steps; /* own steps with no extra row taken in the plane (planar_step) */
    int planar_plant;     /* 1: the hinges' axes are z and the anchors, centres of mass and I^-1
                             leave the plane's rows uncoupled (sim_arm_init), so a state in the
                             plane steps by planar_step */
    double plane_z_m;     /* the links' plane (m): both bodies' and both anchors' z */
    unsigned long lcp_steps;     /* own steps with a stop or contact row (the LCP solved here) */
    unsigned long lcp_multi;     /* of them, steps with 2 or more such rows */
    unsigned long lcp_clamped;   /* of them, steps that left a row clamped (x = 0, w != 0) */
    unsigned long lcp_fallbacks; /* such steps handed to dWorldStep: more rows than the own
                                    LCP takes, or its pivoting did not settle */
    double max_depth_mm;  /* deepest torso penetration seen (mm) */
    double torso_c_m[3], torso_e_m[3]; /* the torso box: centre, half sizes (m) */
    double forearm_x_m[2]; /* the forearm capsule's ends along the forearm from its centre of
                              mass (m, link_span), and the hand's disc (hand_x_m) */
    double hand_x_m;
} sim_arm_t;

/* Create the ODE world for plant p (kept by pointer: it must outlive the arm) at its rest
 * posture. 0 on success, -1 if ODE could not be initialised. */
int sim_arm_init(sim_arm_t *a, const sim_plant_t *p);

/* 1 if the hinges' own step is in use: the first sim_arm_init of the process checked it, and
 * the joint angles and rates read after it, against the dWorldStep and dJointGetHingeAngle/Rate
 * of the ODE it runs on (3 states x 20 steps, bit for bit) and found them the same; 0 if they
 * differed (then every step is dWorldStep's and every angle ODE's, and sim_arm_init said so on
 * stderr) or no arm was made yet. */
int sim_arm_own_step_ok(void);

/* 1 if arms x and y hold the same bits in both bodies: position, quaternion, rotation, linear
 * and angular velocity (what a step of one is compared by against the other's). */
int sim_arm_same_state(const sim_arm_t *x, const sim_arm_t *y);

/* Destroy the ODE objects. */
void sim_arm_free(sim_arm_t *a);

/* Put the arm at joint angles q (rad) with speeds qd (rad/s, may be NULL for zero). */
void sim_arm_set_state(sim_arm_t *a,
                       const double q_rad[DR_N_JOINTS], const double qd_radps[DR_N_JOINTS]);

/* One physics step of plant->dt_s with joint torques tau (N m) from the drivers:
 * A(q) qdd + B(q, qd) = tau - b qd - tau_c tanh(qd / v_c) + contact forces (Eq. 13).
 * When no joint is at a stop and no contact holds (every step of the default experiment), the
 * step is ODE 0.16.2's dWorldStep done here, for this arm: the same arithmetic in the same order
 * (the two hinges' 10 rows, A = J M^-1 J^T + CFM, its LDLT as ODE's dFactorLDLT and
 * dSolveLDLT compute it for 10 rows, the bodies' update), without the island search, the
 * threading and the memory arena; the state it leaves is ODE's bit for bit
 * (tests/sim/test_arm.c; sim_arm_own_step_ok).
 * With a joint at a stop or a torso contact, the same 10 rows plus the stop rows (hinge.cpp's
 * addLimot: lo = 0 or hi = 0) and the contacts' normal rows (contact.cpp, no friction: lo = 0)
 * make the LCP that ODE's dLCP solves, A x = b + w with x = lo, w >= 0 or x = hi, w <= 0 or
 * w = 0 between; solved here by principal pivoting on the bounded rows (unique for this
 * positive definite A). The state agrees with dWorldStep's to rounding (not bit for bit: the
 * sums are in another order). More than 4 such rows, or a pivoting that does not settle, go to
 * dWorldStep (a->lcp_fallbacks). With a->ode_step_only, dWorldStep for every step.
 * A state in the links' plane (the arm as the simulator moves it; not one tilted out of it)
 * takes the same step on the 4 rows and 3 components per body the plane leaves non-zero
 * (a->planar_steps): the out-of-plane rows' entries are exact zeros, dropped from the same sums,
 * so it leaves the same bits. */
void sim_arm_step(sim_arm_t *a, const double tau_nm[DR_N_JOINTS]);

/* Read the joint angles and rates again from the bodies, after their state was changed
 * through ODE directly (dBodySet*: tests that tilt the arm out of its plane); sim_arm_init,
 * sim_arm_set_state and sim_arm_step keep them current themselves. */
void sim_arm_read_joints(sim_arm_t *a);

/* dst takes src's state bit for bit: both bodies' position, quaternion, rotation, linear and
 * angular velocity, and the joint angles read from them (arms of the same plant). */
void sim_arm_copy_state(sim_arm_t *dst, const sim_arm_t *src);

/* Physics steps taken by every arm of this process so far (sim_arm_step calls): benchmarks
 * turn it into simulated seconds (steps x dt) of a run they cannot see into. */
unsigned long long sim_arm_steps_total(void);

/* Joint angles (rad). */
void sim_arm_q(const sim_arm_t *a, double q_rad[DR_N_JOINTS]);

/* Joint speeds (rad/s). */
void sim_arm_qd(const sim_arm_t *a, double qd_radps[DR_N_JOINTS]);

/* Hand position in the plane (mm), from ODE's bodies (not from the kinematics). */
void sim_arm_hand_mm(const sim_arm_t *a, double xy_mm[DR_N_PLANE]);

/* Kinetic energy of the arm (J): sum of 1/2 m v^2 + 1/2 w I w over both bodies. */
double sim_arm_kinetic_j(const sim_arm_t *a);

/* 1 if the hand's marker disc overlaps the target square centred at xy (side size_mm), found
 * with libccd's GJK; 0 otherwise. */
int sim_arm_hand_on_target(const sim_arm_t *a, const double xy_mm[DR_N_PLANE], double size_mm);

#endif
