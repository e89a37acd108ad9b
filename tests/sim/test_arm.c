/* test_arm.c: sim/arm.c: passive dynamics of the ODE arm. A spring field tau = -k (q - q*)
 * (Eq. 1 with one actuator per joint) drives it to q*; energy decays with damping and does not
 * grow without it; stops and the torso hold. The own step leaves ODE's dWorldStep's state bit
 * for bit where only the hinges constrain the arm, and agrees with it to rounding at the stops
 * and the torso. */
#include <math.h>
#include <stdio.h>

#include <string.h>

#include "sim/arm.h"
#include "sim/rng.h"
#include "tests/testlib.h"

static double spring_energy(const double q[2], const double qs[2], double k)
{
    return 0.5 * k * ((q[0] - qs[0]) * (q[0] - qs[0]) + (q[1] - qs[1]) * (q[1] - qs[1]));
}

/* Run n steps of the spring field; return the largest energy growth over any step (J). */
static double run_spring(sim_arm_t *a, const double qs[2], double k, int n, double *e_end)
{
    double q[2], tau[2];
    sim_arm_q(a, q);
    double e_prev = sim_arm_kinetic_j(a) + spring_energy(q, qs, k);
    double grow = 0;
    for (int i = 0; i < n; i++) {
        for (int j = 0; j < 2; j++)
            tau[j] = -k * (q[j] - qs[j]);
        sim_arm_step(a, tau);
        sim_arm_q(a, q);
        double e = sim_arm_kinetic_j(a) + spring_energy(q, qs, k);
        if (e - e_prev > grow)
            grow = e - e_prev;
        e_prev = e;
    }
    *e_end = e_prev;
    return grow;
}

static sim_plant_t p;
static sim_arm_t a;

/* the ODE arm matches the kinematics at rest and elsewhere */
static void arm_matches_kinematics(void)
{
    CHECK_EQ(sim_arm_init(&a, &p), 0);
    /* the first init checked the own step against this ODE's dWorldStep, steps not counted */
    CHECK(sim_arm_own_step_ok());
    CHECK_EQ(sim_arm_steps_total(), 0ull);
    CHECK_EQ(a.ode_step_only, 0);
    double q[2], h[2], hk[2];
    sim_arm_q(&a, q);
    CHECK_NEAR(q[0], p.q_rest_rad[0], 1e-9);
    CHECK_NEAR(q[1], p.q_rest_rad[1], 1e-9);
    sim_arm_hand_mm(&a, h);
    sim_plant_fk(hk, NULL, &p, q);
    CHECK_NEAR(h[0], hk[0], 1e-6);
    CHECK_NEAR(h[1], hk[1], 1e-6);
    sim_arm_free(&a);
}

/* spring equilibrium is reached (within the Coulomb band tau_c / k) */
static void spring_equilibrium(void)
{
    CHECK_EQ(sim_arm_init(&a, &p), 0);
    double q[2], qd[2], h[2], hk[2];
    const double qs[2] = {-0.8, 2.0};
    const double k = 6.0;
    double e0, e1;
    sim_arm_q(&a, q);
    e0 = spring_energy(q, qs, k);
    double grow = run_spring(&a, qs, k, 6000, &e1);
    sim_arm_q(&a, q);
    sim_arm_qd(&a, qd);
    printf("damped: q = %.4f %.4f (q* %.2f %.2f), E %.4f -> %.6f J, max growth %.2e J\n", q[0],
           q[1], qs[0], qs[1], e0, e1, grow);
    CHECK_NEAR(q[0], qs[0], 0.02);
    CHECK_NEAR(q[1], qs[1], 0.02);
    CHECK(fabs(qd[0]) < 1e-2 && fabs(qd[1]) < 1e-2);
    CHECK(e1 < 0.01 * e0);
    CHECK(grow < 1e-6 * e0); /* friction only takes energy */
    sim_arm_hand_mm(&a, h);
    sim_plant_fk(hk, NULL, &p, q);
    CHECK_NEAR(h[0], hk[0], 0.5);
    CHECK_NEAR(h[1], hk[1], 0.5);
    sim_arm_free(&a);
}

/* without friction the energy does not grow (it oscillates; ODE's step is semi-implicit) */
static void energy_conserved_without_friction(void)
{
    const double qs[2] = {-0.8, 2.0};
    const double k = 6.0;
    double q[2], e0;
    sim_plant_t pf = p;
    pf.viscous_nmsprad[0] = pf.viscous_nmsprad[1] = 0;
    pf.coulomb_nm[0] = pf.coulomb_nm[1] = 0;
    CHECK_EQ(sim_arm_init(&a, &pf), 0);
    sim_arm_q(&a, q);
    e0 = spring_energy(q, qs, k);
    double emax = e0, emin = e0, first = 0, last = 0;
    double tau[2];
    for (int i = 0; i < 6000; i++) {
        for (int j = 0; j < 2; j++)
            tau[j] = -k * (q[j] - qs[j]);
        sim_arm_step(&a, tau);
        sim_arm_q(&a, q);
        double e = sim_arm_kinetic_j(&a) + spring_energy(q, qs, k);
        if (e > emax)
            emax = e;
        if (e < emin)
            emin = e;
        if (i < 1000 && e > first)
            first = e;
        if (i >= 5000 && e > last)
            last = e;
    }
    printf("undamped: E0 %.5f J, range [%.5f, %.5f] J over 6 s, peak 1st s %.5f, 6th s %.5f\n",
           e0, emin, emax, first, last);
    /* bounded oscillation of the step's energy error, no drift upwards */
    CHECK(emax < e0 * 1.02);
    CHECK(last <= first * 1.001);
    CHECK(emin > e0 * 0.9); /* and it is not lost either */
    sim_arm_free(&a);
}

/* stops: a constant torque pushes the joints onto their stops and no further (two
 * pushes that keep the hand off the torso: shoulder up with elbow down, and reverse) */
static void stops_hold(void)
{
    double q[2];
    for (int kk = 0; kk < 2; kk++) {
        CHECK_EQ(sim_arm_init(&a, &p), 0);
        const double push[2] = {kk ? -2.0 : 2.0, kk ? 2.0 : -2.0};
        for (int i = 0; i < 3000; i++)
            sim_arm_step(&a, push);
        sim_arm_q(&a, q);
        double s0 = kk ? p.q_min_rad[0] : p.q_max_rad[0], s1 = kk ? p.q_max_rad[1] : p.q_min_rad[1];
        printf("stops: q = %.4f %.4f (stops %.2f %.2f)\n", q[0], q[1], s0, s1);
        CHECK(fabs(q[0] - s0) < 0.02);
        CHECK(fabs(q[1] - s1) < 0.02);
        sim_arm_free(&a);
    }
}

/* torso: driving the hand into the body is stopped by libccd contacts */
static void torso_contacts(void)
{
    double q[2], h[2], hk[2], tau[2];
    CHECK_EQ(sim_arm_init(&a, &p), 0);
    const double in_body[2] = {0.65, 2.85}; /* its kinematic hand lies inside the torso */
    sim_plant_fk(hk, NULL, &p, in_body);
    CHECK(hk[0] > p.body_min_mm[0] && hk[0] < p.body_max_mm[0] && hk[1] > p.body_min_mm[1] &&
          hk[1] < p.body_max_mm[1]);
    sim_arm_q(&a, q);
    for (int i = 0; i < 4000; i++) {
        for (int j = 0; j < 2; j++)
            tau[j] = -8.0 * (q[j] - in_body[j]) - 0.5 * 0;
        sim_arm_step(&a, tau);
        sim_arm_q(&a, q);
    }
    sim_arm_hand_mm(&a, h);
    printf("torso: hand at (%.1f, %.1f), contacts %lu, deepest %.2f mm\n", h[0], h[1],
           a.contacts_made, a.max_depth_mm);
    CHECK(a.contacts_made > 0);
    CHECK(a.max_depth_mm < 10.0);
    sim_arm_free(&a);
}

/* hand on target: GJK overlap of the marker and the square */
static void hand_on_target(void)
{
    double h[2];
    CHECK_EQ(sim_arm_init(&a, &p), 0);
    sim_arm_hand_mm(&a, h);
    double t1[2] = {h[0] + 40, h[1]}, t2[2] = {h[0] + 90, h[1]};
    CHECK_EQ(sim_arm_hand_on_target(&a, t1, 50), 1);
    CHECK_EQ(sim_arm_hand_on_target(&a, t2, 50), 0);
    sim_arm_free(&a);
}

static sim_arm_t a_own, a_ode;

/* The largest difference between arms x and y over both bodies' position (m), quaternion, and
 * linear (m/s) and angular (rad/s) velocity. */
static double state_diff(const sim_arm_t *x, const sim_arm_t *y)
{
    double d = 0;
    for (int b = 0; b < 2; b++)
        for (int i = 0; i < 4; i++) {
            if (i < 3) {
                d = fmax(d, fabs(x->ode[b].pos[i] - y->ode[b].pos[i]));
                d = fmax(d, fabs(x->ode[b].lvel[i] - y->ode[b].lvel[i]));
                d = fmax(d, fabs(x->ode[b].avel[i] - y->ode[b].avel[i]));
            }
            d = fmax(d, fabs(x->ode[b].quat[i] - y->ode[b].quat[i]));
        }
    return d;
}

/* 1 if arm x's joint angles and rates (read by sim/arm.c itself) are ODE's dJointGetHingeAngle
 * and dJointGetHingeAngleRate of its bodies, bit for bit. */
static int joints_are_odes(const sim_arm_t *x)
{
    for (int j = 0; j < 2; j++) {
        double q = dJointGetHingeAngle(x->hinge[j]), qd = dJointGetHingeAngleRate(x->hinge[j]);
        if (memcmp(&q, &x->q_rad[j], sizeof q) || memcmp(&qd, &x->qd_radps[j], sizeof qd))
            return 0;
    }
    return 1;
}
static int g_joints_bad, g_joints_checked;

/* The reference arm's velocities (both bodies: linear m/s, angular rad/s) before a step. */
static void snap_vel(double v[2][6])
{
    for (int b = 0; b < 2; b++)
        for (int i = 0; i < 3; i++) {
            v[b][i] = a_ode.ode[b].lvel[i];
            v[b][3 + i] = a_ode.ode[b].avel[i];
        }
}

/* A step with stop or contact rows (the own LCP) leaves dWorldStep's state to rounding: no
 * component further than this times the step's largest velocity change (+ 1 m/s, rad/s) (seen:
 * 2e-14 at worst). A pivoting that stops early moves them by ~10 m/s, a doubled contact CFM by
 * ~0.1, a contact point 0.1 mm off by ~1e-5 of the change. */
#define LCP_TOL 1e-12

/* After both arms stepped from velocities v0: a step of the own arm with no extra row must
 * leave dWorldStep's bits; one with stop or contact rows must agree to LCP_TOL, and the own arm
 * then takes the reference's state so that the next steps compare bit for bit again. Counts
 * into *bits_bad, *lcp_bad and the worst relative LCP difference into *lcp_worst. */
static void compare_step(unsigned long lcp0, const double v0[2][6], int *bits_bad, int *lcp_bad,
                         double *lcp_worst)
{
    g_joints_bad += !joints_are_odes(&a_own) + !joints_are_odes(&a_ode);
    g_joints_checked += 2;
    if (a_own.lcp_steps == lcp0) {
        *bits_bad += !sim_arm_same_state(&a_own, &a_ode);
        return;
    }
    double v1[2][6], dv = 0;
    snap_vel(v1);
    for (int b = 0; b < 2; b++)
        for (int i = 0; i < 6; i++)
            dv = fmax(dv, fabs(v1[b][i] - v0[b][i]));
    double d = state_diff(&a_own, &a_ode) / (1.0 + dv);
    *lcp_worst = fmax(*lcp_worst, d);
    *lcp_bad += !(d <= LCP_TOL);
    sim_arm_copy_state(&a_own, &a_ode);
    CHECK(sim_arm_same_state(&a_own, &a_ode));
}

/* The own step against dWorldStep (a->ode_step_only), on plant pl: (1) a trajectory of PD
 * reaches to random postures, some beyond the stops and into the torso, compared after every
 * step; (2) single steps from random states and torques, within the stops, at or past them, and
 * in the torso. Steps with no extra row must leave ODE's state bit for bit; steps with stop or
 * contact rows must agree with it to LCP_TOL. */
static void own_step_on(const sim_plant_t *pl, uint64_t seed)
{
    CHECK_EQ(sim_arm_init(&a_own, pl), 0);
    CHECK_EQ(sim_arm_init(&a_ode, pl), 0);
    a_ode.ode_step_only = 1;
    sim_rng_t r;
    sim_rng_seed(&r, seed);
    double goal[2] = {0, 0}, worst = 0;
    int bits_bad = 0, lcp_bad = 0;
    for (int k = 0; k < 12000; k++) {
        if (k % 400 == 0)
            for (int j = 0; j < 2; j++) /* 0.3 rad beyond either stop at most */
                goal[j] = sim_rng_range(&r, pl->q_min_rad[j] - 0.3, pl->q_max_rad[j] + 0.3);
        double q[2], qd[2], tau[2];
        sim_arm_q(&a_own, q);
        sim_arm_qd(&a_own, qd);
        for (int j = 0; j < 2; j++)
            tau[j] = 6.0 * (goal[j] - q[j]) - 0.5 * qd[j];
        unsigned long lcp0 = a_own.lcp_steps;
        double v0[2][6];
        snap_vel(v0);
        sim_arm_step(&a_own, tau);
        sim_arm_step(&a_ode, tau);
        compare_step(lcp0, (const double(*)[6])v0, &bits_bad, &lcp_bad, &worst);
    }
    unsigned long traj_lcp = a_own.lcp_steps, traj_own = a_own.own_steps;
    unsigned long traj_planar = a_own.planar_steps;
    printf("own step, seed %llu: trajectory %lu own steps (%lu with stop or contact rows, %lu in "
           "the plane), %lu through dWorldStep, contacts %lu; %d steps not ODE's bits, %d LCP "
           "steps beyond %.0e of the change (worst %.2e)\n",
           (unsigned long long)seed, traj_own, traj_lcp, traj_planar, a_own.ode_steps,
           a_own.contacts_made, bits_bad, lcp_bad, LCP_TOL, worst);
    /* the trajectory stays in the plane: every step takes planar_step, with or without
     * stop and contact rows */
    CHECK_EQ(traj_planar, traj_own);
    CHECK_EQ(a_ode.planar_steps, 0);
    CHECK_EQ(bits_bad, 0);
    CHECK_EQ(lcp_bad, 0);
    CHECK(traj_own - traj_lcp > 3000);
    CHECK(traj_lcp > 100); /* the LCP ran too, and the switches between the two */
    CHECK_EQ(a_own.ode_steps, 0);
    CHECK_EQ(a_own.lcp_fallbacks, 0);
    CHECK_EQ(a_ode.own_steps, 0);
    worst = 0;
    bits_bad = lcp_bad = 0;
    int tilted_planar = 0, flat_not_planar = 0, planar_lcp = 0;
    unsigned long own0 = a_own.own_steps, lcp_start = a_own.lcp_steps;
    for (int k = 0; k < 3000; k++) {
        double q[2], qd[2], tau[2];
        for (int j = 0; j < 2; j++) {
            q[j] = sim_rng_range(&r, pl->q_min_rad[j], pl->q_max_rad[j]);
            qd[j] = sim_rng_range(&r, -6, 6);
            tau[j] = sim_rng_range(&r, -3, 3);
        }
        if (k % 3 == 2) { /* a third of the states: a joint up to 0.05 rad past a stop */
            int j = (k / 3) % 2;
            double past = sim_rng_range(&r, 0, 0.05);
            q[j] = sim_rng_range(&r, -1, 1) < 0 ? pl->q_min_rad[j] - past : pl->q_max_rad[j] + past;
        }
        sim_arm_set_state(&a_own, q, qd);
        sim_arm_set_state(&a_ode, q, qd);
        if (k % 2) { /* out of the plane a little: the rows that planar motion leaves at zero
                        (z, and the hinges' p and q) carry forces too */
            for (int b = 0; b < 2; b++) {
                const dReal *w = dBodyGetAngularVel(a_own.body[b]);
                const dReal *v = dBodyGetLinearVel(a_own.body[b]);
                const dReal *x = dBodyGetPosition(a_own.body[b]);
                double wx = sim_rng_range(&r, -0.05, 0.05), wy = sim_rng_range(&r, -0.05, 0.05);
                double vz = sim_rng_range(&r, -0.005, 0.005), dz = sim_rng_range(&r, -1e-4, 1e-4);
                double wz = w[2], vx = v[0], vy = v[1], px = x[0], py = x[1], pz = x[2] + dz;
                dBodySetAngularVel(a_own.body[b], wx, wy, wz);
                dBodySetAngularVel(a_ode.body[b], wx, wy, wz);
                dBodySetLinearVel(a_own.body[b], vx, vy, vz);
                dBodySetLinearVel(a_ode.body[b], vx, vy, vz);
                dBodySetPosition(a_own.body[b], px, py, pz);
                dBodySetPosition(a_ode.body[b], px, py, pz);
                dQuaternion tilt, qn; /* and tilted: the rows couple through R */
                dQFromAxisAndAngle(tilt, sim_rng_range(&r, -1, 1), sim_rng_range(&r, -1, 1), 0,
                                   sim_rng_range(&r, -0.02, 0.02));
                dQMultiply0(qn, tilt, dBodyGetQuaternion(a_own.body[b]));
                dBodySetQuaternion(a_own.body[b], qn);
                dBodySetQuaternion(a_ode.body[b], qn);
            }
            sim_arm_read_joints(&a_own);
            sim_arm_read_joints(&a_ode);
        }
        unsigned long lcp0 = a_own.lcp_steps, planar0 = a_own.planar_steps;
        double v0[2][6];
        snap_vel(v0);
        sim_arm_step(&a_own, tau);
        sim_arm_step(&a_ode, tau);
        if (a_own.planar_steps != planar0) { /* taken in the plane: never by a tilted state */
            tilted_planar += k % 2;
            planar_lcp += a_own.lcp_steps != lcp0;
        } else if (k % 2 == 0) {
            flat_not_planar++; /* a state in the plane not taken there */
        }
        compare_step(lcp0, (const double(*)[6])v0, &bits_bad, &lcp_bad, &worst);
    }
    printf("own step, seed %llu: random states: %lu steps in the plane (%d with stop or contact "
           "rows), %d tilted ones taken there, %d in the plane not taken there\n",
           (unsigned long long)seed, a_own.planar_steps - traj_planar, planar_lcp, tilted_planar,
           flat_not_planar);
    CHECK_EQ(tilted_planar, 0);
    CHECK_EQ(flat_not_planar, 0);
    CHECK(a_own.planar_steps - traj_planar > 1000);
    CHECK(planar_lcp > 300);
    unsigned long n_lcp = a_own.lcp_steps - lcp_start, n_own = a_own.own_steps - own0;
    printf("own step, seed %llu: 3000 random states, %lu own steps (%lu with stop or contact "
           "rows): %d not ODE's bits, %d LCP steps beyond %.0e of the change (worst %.2e); over both parts "
           "%lu LCP steps with 2 or more rows, %lu with a row left clamped\n",
           (unsigned long long)seed, n_own, n_lcp, bits_bad, lcp_bad, LCP_TOL, worst,
           a_own.lcp_multi, a_own.lcp_clamped);
    CHECK(a_own.lcp_multi > 10);    /* two stops, a stop and a contact, two contacts */
    CHECK(a_own.lcp_clamped > 100); /* rows the pivoting had to clamp (moving off a stop) */
    CHECK_EQ(bits_bad, 0);
    CHECK_EQ(lcp_bad, 0);
    CHECK(n_own - n_lcp > 1500);
    CHECK(n_lcp > 500);
    sim_arm_free(&a_own);
    sim_arm_free(&a_ode);
}

/* The joint angles and rates sim/arm.c reads itself are dJointGetHingeAngle's and
 * dJointGetHingeAngleRate's bits for any orientation of the bodies (random unit quaternions and
 * angular velocities: every term of the quaternion products is non-zero), both elbow senses. */
static void joints_read_as_ode(void)
{
    sim_plant_t m = p;
    m.elbow_dir = -1;
    const sim_plant_t *pl[2] = {&p, &m};
    sim_rng_t r;
    sim_rng_seed(&r, 11);
    int bad = 0, n = 0;
    for (int k = 0; k < 2; k++) {
        CHECK_EQ(sim_arm_init(&a, pl[k]), 0);
        for (int i = 0; i < 10000; i++) {
            for (int b = 0; b < 2; b++) {
                dQuaternion q;
                for (int c = 0; c < 4; c++)
                    q[c] = sim_rng_range(&r, -1, 1);
                dBodySetQuaternion(a.body[b], q); /* normalised by ODE */
                dBodySetAngularVel(a.body[b], sim_rng_range(&r, -9, 9), sim_rng_range(&r, -9, 9),
                                   sim_rng_range(&r, -9, 9));
            }
            sim_arm_read_joints(&a);
            bad += !joints_are_odes(&a);
            n++;
        }
        sim_arm_free(&a);
    }
    printf("joints read in %d random orientations: %d not ODE's bits\n", n, bad);
    CHECK_EQ(bad, 0);
}

/* the default plant, the mirrored elbow, and a changed body (longer forearm, heavier hand) */
static void own_step_is_odes(void)
{
    g_joints_bad = g_joints_checked = 0;
    own_step_on(&p, 1);
    sim_plant_t m = p;
    m.elbow_dir = -1;
    double lo = m.q_min_rad[1];
    m.q_min_rad[1] = -m.q_max_rad[1];
    m.q_max_rad[1] = -lo;
    m.q_rest_rad[1] = -m.q_rest_rad[1];
    own_step_on(&m, 2);
    sim_plant_t c = p;
    c.link_mm[1] *= 1.1;
    c.hand_kg *= 2;
    own_step_on(&c, 3);
    printf("joint angles and rates read after %d steps: %d not dJointGetHingeAngle/Rate's bits\n",
           g_joints_checked, g_joints_bad);
    CHECK(g_joints_checked > 80000);
    CHECK_EQ(g_joints_bad, 0);
}

int main(void)
{
    sim_plant_default(&p);
    DR_RUN(arm_matches_kinematics);
    DR_RUN(spring_equilibrium);
    DR_RUN(energy_conserved_without_friction);
    DR_RUN(stops_hold);
    DR_RUN(torso_contacts);
    DR_RUN(hand_on_target);
    DR_RUN(own_step_is_odes);
    DR_RUN(joints_read_as_ode);
    return dr_test_end();
}
