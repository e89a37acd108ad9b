/* arm.c: ODE world of the two-link arm, friction, stops and libccd contacts with the torso. */
#include "sim/arm.h"

#include "sim/contact.h"
#include "sim/shape.h"

#include <ccd/ccd.h>
#include <ccd/vec3.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#define MM 0.001
#define ODE_PI 3.14159265358979323846 /* M_PI, as hinge.cpp compares the stops with it */
/* The torso's surface: soft (ERP 0.2, CFM 1e-5), frictionless (mu = 0: one normal row). */
#define TORSO_SOFT_ERP 0.2
#define TORSO_SOFT_CFM 1e-5

static int g_ode_ready;
static unsigned long long g_steps_total;
/* 1: the hinges' own step matched the ODE linked here when this process first checked it
 * (probe_own_step); 0: it did not, or the check runs now; -1: not checked yet */
static int g_own_ok = -1;

static int probe_own_step(const sim_plant_t *p);

int sim_arm_own_step_ok(void)
{
    return g_own_ok == 1;
}

unsigned long long sim_arm_steps_total(void)
{
    return g_steps_total;
}

/* World point of a body-frame offset (x along the link, z) of body b (0 the upper arm, 1 the
 * forearm): R p + pos, as dBodyGetRelPointPos computes it. */
static void body_point(double out[3], const sim_arm_t *a, int b, double x, double z)
{
    dVector3 prel = {x, 0, z, 0}, w;
    dMultiply0_331(w, a->ode[b].rot, prel);
    for (int i = 0; i < 3; i++)
        out[i] = w[i] + a->ode[b].pos[i];
}

/* The link's visible segment in its body frame: from the joint to the tip (minus the marker
 * for the forearm), x measured from the body's centre of mass (m). */
static void link_span(const sim_arm_t *a, int j, double *x0, double *x1)
{
    const sim_plant_t *p = a->plant;
    double len = p->link_mm[j] * MM;
    double tip = j == 1 ? len - (p->marker_radius_mm + p->link_radius_mm) * MM : len;
    if (tip < 0.2 * len)
        tip = 0.2 * len;
    *x0 = -a->com_m[j];
    *x1 = tip - a->com_m[j];
}

/* qa = qb^-1 qc, as ODE 0.16.2's dQMultiply1 (its order of products and sums). */
static void q_mul1(double qa[4], const double qb[4], const double qc[4])
{
    qa[0] = qb[0] * qc[0] + qb[1] * qc[1] + qb[2] * qc[2] + qb[3] * qc[3];
    qa[1] = qb[0] * qc[1] - qb[1] * qc[0] - qb[2] * qc[3] + qb[3] * qc[2];
    qa[2] = qb[0] * qc[2] - qb[2] * qc[0] - qb[3] * qc[1] + qb[1] * qc[3];
    qa[3] = qb[0] * qc[3] - qb[3] * qc[0] - qb[1] * qc[2] + qb[2] * qc[1];
}

/* q (rad) of hinge j as ODE 0.16.2's dJointGetHingeAngle computes it: qrel = q0^-1 q1 qrel0^-1
 * (getHingeAngle: dQMultiply1 then dQMultiply2; dQMultiply3 for the shoulder, whose second body
 * is the world), then getHingeAngleFromRelativeQuat: theta = 2 atan2(|v|, +-w) by the sign of
 * v . axis1, wrapped to (-pi, pi], negated. Node 0: the upper arm (shoulder), the forearm
 * (elbow); node 1: the upper arm (elbow). Every product and sum in ODE's order. */
static double hinge_angle(const sim_arm_t *a, int j)
{
    const dReal *q0 = a->ode[j == 0 ? 0 : 1].quat, *qi = a->hinge_qrel[j];
    double qr[4];
    if (j == 1) {
        const dReal *q1 = a->ode[0].quat;
        double qq[4];
        q_mul1(qq, q0, q1);
        qr[0] = qq[0] * qi[0] + qq[1] * qi[1] + qq[2] * qi[2] + qq[3] * qi[3];
        qr[1] = -qq[0] * qi[1] + qq[1] * qi[0] - qq[2] * qi[3] + qq[3] * qi[2];
        qr[2] = -qq[0] * qi[2] + qq[2] * qi[0] - qq[3] * qi[1] + qq[1] * qi[3];
        qr[3] = -qq[0] * qi[3] + qq[3] * qi[0] - qq[1] * qi[2] + qq[2] * qi[1];
    } else {
        qr[0] = q0[0] * qi[0] - q0[1] * qi[1] - q0[2] * qi[2] - q0[3] * qi[3];
        qr[1] = -q0[0] * qi[1] - q0[1] * qi[0] + q0[2] * qi[3] - q0[3] * qi[2];
        qr[2] = -q0[0] * qi[2] - q0[2] * qi[0] + q0[3] * qi[1] - q0[1] * qi[3];
        qr[3] = -q0[0] * qi[3] - q0[3] * qi[0] + q0[1] * qi[2] - q0[2] * qi[1];
    }
    const double *ax = a->hinge_axis[j][0];
    double cost2 = qr[0];
    double sint2 = sqrt(qr[1] * qr[1] + qr[2] * qr[2] + qr[3] * qr[3]);
    double theta = qr[1] * ax[0] + qr[2] * ax[1] + qr[3] * ax[2] >= 0 ? 2 * atan2(sint2, cost2)
                                                                       : 2 * atan2(sint2, -cost2);
    if (theta > ODE_PI)
        theta -= (double)(2 * ODE_PI);
    return -theta;
}

/* qd (rad/s) of hinge j as dJointGetHingeAngleRate: axis . w0 - axis . w1, for the joint's
 * world axis (a->axis_w). */
static double hinge_rate(const sim_arm_t *a, int j)
{
    const double *axis = a->axis_w[j];
    double rate = dCalcVectorDot3(axis, a->ode[j == 0 ? 0 : 1].avel);
    if (j == 1)
        rate -= dCalcVectorDot3(axis, a->ode[0].avel);
    return rate;
}

/* Read the hinge axes, angles and rates of the bodies' state into the arm's copy: ODE's
 * getAxis, dJointGetHingeAngle and dJointGetHingeAngleRate, bit for bit (tests/sim/test_arm.c),
 * computed here, or the latter two called with a->ode_step_only. */
static void read_joints(sim_arm_t *a)
{
    for (int j = 0; j < DR_N_JOINTS; j++) {
        /* the world axis R0 axis1 of the state (getAxis): the joint torque, the hinge rows and
         * a stop row of the next step use it too */
        dMultiply0_331(a->axis_w[j], a->ode[j == 0 ? 0 : 1].rot, a->hinge_axis[j][0]);
        if (a->ode_step_only) { /* the reference: ODE's own calls */
            a->q_rad[j] = dJointGetHingeAngle(a->hinge[j]);
            a->qd_radps[j] = dJointGetHingeAngleRate(a->hinge[j]);
        } else {
            a->q_rad[j] = hinge_angle(a, j);
            a->qd_radps[j] = hinge_rate(a, j);
        }
    }
}

void sim_arm_read_joints(sim_arm_t *a)
{
    read_joints(a);
}

int sim_arm_init(sim_arm_t *a, const sim_plant_t *p)
{
    memset(a, 0, sizeof *a);
    a->plant = p;
    if (!g_ode_ready) {
        if (!dInitODE2(0))
            return -1;
        g_ode_ready = 1;
    }
    a->world = dWorldCreate();
    dWorldSetGravity(a->world, 0, 0, 0);
    a->contacts = dJointGroupCreate(0);
    double z = p->link_z_mm * MM;
    double l1 = p->link_mm[0] * MM, l2 = p->link_mm[1] * MM;
    /* upper arm */
    a->com_m[0] = p->com_frac[0] * l1;
    /* forearm + hand point mass: combined centre of mass and inertia about it */
    double m2 = p->mass_kg[1], mh = p->hand_kg;
    double c2 = p->com_frac[1] * l2;
    double cc = (m2 * c2 + mh * l2) / (m2 + mh);
    a->com_m[1] = cc;
    double i2 = p->inertia_kgm2[1] + m2 * (c2 - cc) * (c2 - cc) + mh * (l2 - cc) * (l2 - cc);
    double mass[2] = {p->mass_kg[0], m2 + mh};
    double iz[2] = {p->inertia_kgm2[0], i2};
    for (int j = 0; j < DR_N_JOINTS; j++) {
        a->body[j] = dBodyCreate(a->world);
        dMass m;
        dMassSetZero(&m);
        dMassSetParameters(&m, mass[j], 0, 0, 0, iz[j], iz[j], iz[j], 0, 0, 0);
        dBodySetMass(a->body[j], &m);
        dBodySetGyroscopicMode(a->body[j], 0);
    }
    /* build at q = 0 (both links along +x), then attach hinges there */
    dBodySetPosition(a->body[0], a->com_m[0], 0, z);
    dBodySetPosition(a->body[1], l1 + a->com_m[1], 0, z);
    a->hinge[0] = dJointCreateHinge(a->world, 0);
    dJointAttach(a->hinge[0], a->body[0], 0);
    dJointSetHingeAnchor(a->hinge[0], 0, 0, z);
    dJointSetHingeAxis(a->hinge[0], 0, 0, 1);
    a->hinge[1] = dJointCreateHinge(a->world, 0);
    dJointAttach(a->hinge[1], a->body[1], a->body[0]);
    dJointSetHingeAnchor(a->hinge[1], l1, 0, z);
    dJointSetHingeAxis(a->hinge[1], 0, 0, (double)p->elbow_dir);
    /* what ODE keeps inside: the anchors and axes in the bodies' frames as setAnchors and
     * setAxes computed them from the bodies' pose now (joint.cpp), and I^-1 as dBodySetMass */
    {
        const double anchor[DR_N_JOINTS][3] = {{0, 0, z}, {l1, 0, z}};
        const double axis[DR_N_JOINTS][3] = {{0, 0, 1}, {0, 0, (double)p->elbow_dir}};
        for (int j = 0; j < DR_N_JOINTS; j++) {
            dBodyID nb[2] = {a->body[j], j == 0 ? 0 : a->body[0]};
            dReal ax[4] = {axis[j][0], axis[j][1], axis[j][2], 0};
            dNormalize3(ax);
            for (int k = 0; k < 2; k++) {
                double *an = a->hinge_anchor_m[j][k], *xs = a->hinge_axis[j][k];
                if (!nb[k]) {
                    for (int i = 0; i < 3; i++) {
                        an[i] = anchor[j][i];
                        xs[i] = axis[j][i];
                    }
                } else {
                    const dReal *pos = dBodyGetPosition(nb[k]), *rot = dBodyGetRotation(nb[k]);
                    dReal d[4] = {anchor[j][0] - pos[0], anchor[j][1] - pos[1],
                                  anchor[j][2] - pos[2], 0};
                    dMultiply1_331(an, rot, d);
                    dMultiply1_331(xs, rot, ax);
                }
                an[3] = xs[3] = 0;
            }
        }
        /* qrel as computeInitialRelativeRotation left it (the bodies have not turned yet) */
        const dReal *qu = dBodyGetQuaternion(a->body[0]), *qf = dBodyGetQuaternion(a->body[1]);
        double *qs = a->hinge_qrel[0], *qe = a->hinge_qrel[1];
        qs[0] = qu[0];
        qs[1] = -qu[1];
        qs[2] = -qu[2];
        qs[3] = -qu[3];
        q_mul1(qe, qf, qu);
        for (int b = 0; b < 2; b++) {
            dBodyID bd = a->body[b];
            a->ode[b].pos = dBodyGetPosition(bd);
            a->ode[b].rot = dBodyGetRotation(bd);
            a->ode[b].quat = dBodyGetQuaternion(bd);
            a->ode[b].lvel = dBodyGetLinearVel(bd);
            a->ode[b].avel = dBodyGetAngularVel(bd);
            a->ode[b].force = dBodyGetForce(bd);
            a->ode[b].torque = dBodyGetTorque(bd);
            dMass m;
            dBodyGetMass(a->body[b], &m);
            if (dInvertPDMatrix(m.I, a->inv_i_body[b], 3) == 0)
                dRSetIdentity(a->inv_i_body[b]);
            a->inv_mass_kg[b] = 1.0 / m.mass;
        }
        a->erp = dWorldGetERP(a->world);
        a->cfm = dWorldGetCFM(a->world);
        /* planar_step's conditions on the plant: the axes along z, the anchors in the plane of
         * the centres of mass, I^-1's z row and column uncoupled */
        a->plane_z_m = z;
        int planar = 1;
        for (int j = 0; j < DR_N_JOINTS; j++)
            for (int k = 0; k < 2; k++) {
                const double *an = a->hinge_anchor_m[j][k], *xs = a->hinge_axis[j][k];
                planar &= xs[0] == 0 && xs[1] == 0 && fabs(xs[2]) == 1;
                planar &= an[2] == (j == 0 && k == 1 ? z : 0); /* the shoulder's: the world's */
            }
        for (int b = 0; b < 2; b++) {
            const double *ii = a->inv_i_body[b];
            planar &= ii[2] == 0 && ii[6] == 0 && ii[8] == 0 && ii[9] == 0;
        }
        a->planar_plant = planar;
    }
    for (int j = 0; j < DR_N_JOINTS; j++) {
        dJointSetHingeParam(a->hinge[j], dParamLoStop, p->q_min_rad[j]);
        dJointSetHingeParam(a->hinge[j], dParamHiStop, p->q_max_rad[j]);
        dJointSetHingeParam(a->hinge[j], dParamBounce, 0.0);
        a->stop_erp[j] = dJointGetHingeParam(a->hinge[j], dParamStopERP);
        a->stop_cfm[j] = dJointGetHingeParam(a->hinge[j], dParamStopCFM);
    }
    /* geoms (no space: the camera and the contact code test them one by one) */
    dMatrix3 r;
    /* capsule axis (local z) along the link (x) */
    dRFromAxisAndAngle(r, 0, 1, 0, 1.57079632679489662);
    for (int j = 0; j < DR_N_JOINTS; j++) {
        double x0, x1;
        link_span(a, j, &x0, &x1);
        a->link_geom[j] = dCreateCapsule(0, p->link_radius_mm * MM, x1 - x0);
        dGeomSetBody(a->link_geom[j], a->body[j]);
        dGeomSetOffsetPosition(a->link_geom[j], 0.5 * (x0 + x1), 0, 0);
        dGeomSetOffsetRotation(a->link_geom[j], r);
    }
    a->marker_geom = dCreateCylinder(0, p->marker_radius_mm * MM, p->marker_height_mm * MM);
    dGeomSetBody(a->marker_geom, a->body[1]);
    dGeomSetOffsetPosition(a->marker_geom, l2 - a->com_m[1], 0,
                           0.5 * p->marker_height_mm * MM - z);
    /* the torso box and the forearm's shapes along it (torso_contacts) */
    a->torso_c_m[0] = 0.5 * (p->body_min_mm[0] + p->body_max_mm[0]) * MM;
    a->torso_c_m[1] = 0.5 * (p->body_min_mm[1] + p->body_max_mm[1]) * MM;
    a->torso_c_m[2] = 0.5 * p->body_height_mm * MM;
    a->torso_e_m[0] = 0.5 * (p->body_max_mm[0] - p->body_min_mm[0]) * MM;
    a->torso_e_m[1] = 0.5 * (p->body_max_mm[1] - p->body_min_mm[1]) * MM;
    a->torso_e_m[2] = 0.5 * p->body_height_mm * MM;
    link_span(a, 1, &a->forearm_x_m[0], &a->forearm_x_m[1]);
    a->hand_x_m = l2 - a->com_m[1];
    sim_arm_set_state(a, p->q_rest_rad, NULL);
    if (g_own_ok < 0) {
        g_own_ok = 0; /* while the probe runs: its arms start with dWorldStep, it sets them */
        g_own_ok = probe_own_step(p);
        if (!g_own_ok)
            fprintf(stderr, "sim/arm: the hinges' own step differs from the dWorldStep of the "
                            "ODE linked here (not ODE 0.16.2's arithmetic): every step goes "
                            "through dWorldStep\n");
    }
    a->ode_step_only = !g_own_ok;
    read_joints(a);
    return 0;
}

/* 1 if the hinges' own step leaves the bits dWorldStep leaves, and the joints read after it
 * are dJointGetHingeAngle/Rate's, over 3 states x 20 steps of plant p away from its stops (the
 * ODE this process runs on may be another build than the 0.16.2 whose arithmetic own_step and
 * hinge_angle repeat); the probe's steps are not counted. */
static int probe_own_step(const sim_plant_t *p)
{
    static sim_arm_t own, ref;
    unsigned long long steps0 = g_steps_total;
    if (sim_arm_init(&own, p) != 0)
        return 0;
    if (sim_arm_init(&ref, p) != 0) {
        sim_arm_free(&own);
        return 0;
    }
    own.ode_step_only = 0;
    ref.ode_step_only = 1;
    int same = 1;
    for (int s = 0; s < 3 && same; s++) {
        double q[DR_N_JOINTS], qd[DR_N_JOINTS], tau[DR_N_JOINTS];
        for (int j = 0; j < DR_N_JOINTS; j++) {
            double lo = p->q_min_rad[j], hi = p->q_max_rad[j];
            q[j] = lo + (0.3 + 0.2 * s) * (hi - lo);
            qd[j] = (j ? -0.4 : 0.7) * (s + 1);
            tau[j] = (j ? 0.2 : -0.3) * (s + 1);
        }
        sim_arm_set_state(&own, q, qd);
        sim_arm_set_state(&ref, q, qd);
        for (int k = 0; k < 20 && same; k++) {
            sim_arm_step(&own, tau);
            sim_arm_step(&ref, tau);
            same = sim_arm_same_state(&own, &ref) &&
                   !memcmp(own.q_rad, ref.q_rad, sizeof own.q_rad) &&
                   !memcmp(own.qd_radps, ref.qd_radps, sizeof own.qd_radps);
        }
    }
    sim_arm_free(&own);
    sim_arm_free(&ref);
    g_steps_total = steps0;
    return same;
}

void sim_arm_copy_state(sim_arm_t *dst, const sim_arm_t *src)
{
    for (int b = 0; b < 2; b++) {
        dBodyID bd = dst->body[b];
        const dReal *ps = src->ode[b].pos, *lv = src->ode[b].lvel, *av = src->ode[b].avel;
        dBodySetPosition(bd, ps[0], ps[1], ps[2]);
        dBodySetQuaternion(bd, src->ode[b].quat); /* marks the geoms moved; R rebuilt... */
        dBodySetLinearVel(bd, lv[0], lv[1], lv[2]);
        dBodySetAngularVel(bd, av[0], av[1], av[2]);
        /* ...and the quaternion normalised again: the source's bits, as they are */
        memcpy((dReal *)dst->ode[b].quat, src->ode[b].quat, 4 * sizeof(dReal));
        memcpy((dReal *)dst->ode[b].rot, src->ode[b].rot, 12 * sizeof(dReal));
    }
    read_joints(dst);
}

int sim_arm_same_state(const sim_arm_t *x, const sim_arm_t *y)
{
    for (int b = 0; b < 2; b++)
        if (memcmp(x->ode[b].pos, y->ode[b].pos, 3 * sizeof(dReal)) ||
            memcmp(x->ode[b].quat, y->ode[b].quat, 4 * sizeof(dReal)) ||
            memcmp(x->ode[b].rot, y->ode[b].rot, 12 * sizeof(dReal)) ||
            memcmp(x->ode[b].lvel, y->ode[b].lvel, 3 * sizeof(dReal)) ||
            memcmp(x->ode[b].avel, y->ode[b].avel, 3 * sizeof(dReal)))
            return 0;
    return 1;
}

void sim_arm_free(sim_arm_t *a)
{
    if (!a->world)
        return;
    for (int j = 0; j < DR_N_JOINTS; j++)
        dGeomDestroy(a->link_geom[j]);
    dGeomDestroy(a->marker_geom);
    dJointGroupDestroy(a->contacts);
    dWorldDestroy(a->world);
    a->world = 0;
}

void sim_arm_set_state(sim_arm_t *a,
                       const double q_rad[DR_N_JOINTS], const double qd_radps[DR_N_JOINTS])
{
    const sim_plant_t *p = a->plant;
    double z = p->link_z_mm * MM, l1 = p->link_mm[0] * MM;
    double s = (double)p->elbow_dir;
    double a1 = q_rad[0], a2 = q_rad[0] + s * q_rad[1];
    double w1 = qd_radps ? qd_radps[0] : 0, w2 = qd_radps ? qd_radps[0] + s * qd_radps[1] : 0;
    dMatrix3 r;
    dRFromAxisAndAngle(r, 0, 0, 1, a1);
    dBodySetRotation(a->body[0], r);
    dBodySetPosition(a->body[0], a->com_m[0] * cos(a1), a->com_m[0] * sin(a1), z);
    dBodySetLinearVel(a->body[0], -w1 * a->com_m[0] * sin(a1), w1 * a->com_m[0] * cos(a1), 0);
    dBodySetAngularVel(a->body[0], 0, 0, w1);
    double ex = l1 * cos(a1), ey = l1 * sin(a1);
    double evx = -w1 * l1 * sin(a1), evy = w1 * l1 * cos(a1);
    dRFromAxisAndAngle(r, 0, 0, 1, a2);
    dBodySetRotation(a->body[1], r);
    dBodySetPosition(a->body[1], ex + a->com_m[1] * cos(a2), ey + a->com_m[1] * sin(a2), z);
    dBodySetLinearVel(a->body[1], evx - w2 * a->com_m[1] * sin(a2),
                      evy + w2 * a->com_m[1] * cos(a2), 0);
    dBodySetAngularVel(a->body[1], 0, 0, w2);
    read_joints(a);
}

/* Contacts of the forearm's capsule and the hand's disc with the torso box, into a->contact
 * (the step makes them rows). Both lie within the box's height (the links' axis at link_z_mm,
 * the disc on the table), so a contact is planar: sim/contact.c's exact penetration of the
 * outlines; libccd's MPR in 3-D for a shape outside the box's height (an arm tilted out of its
 * plane by a test), its direction projected onto the plane. */
static void torso_contacts(sim_arm_t *a)
{
    const sim_plant_t *p = a->plant;
    a->n_contacts = 0;
    sim_shape_t box, sh[2]; /* the fields each kind reads (support, center) */
    box.kind = SIM_SHAPE_BOX;
    for (int i = 0; i < 3; i++) {
        box.c[i] = a->torso_c_m[i];
        box.e[i] = a->torso_e_m[i];
    }
    sh[0].kind = SIM_SHAPE_CAPSULE;
    body_point(sh[0].a, a, 1, a->forearm_x_m[0], 0);
    body_point(sh[0].b, a, 1, a->forearm_x_m[1], 0);
    sh[0].r = p->link_radius_mm * MM;
    sh[1].kind = SIM_SHAPE_CYLINDER;
    body_point(sh[1].c, a, 1, a->hand_x_m, 0);
    sh[1].c[2] = 0.5 * p->marker_height_mm * MM;
    sh[1].r = p->marker_radius_mm * MM;
    sh[1].h = 0.5 * p->marker_height_mm * MM;
    for (int k = 0; k < 2; k++) {
        /* cheap reject on the plane's bounding boxes first */
        double lo[2], hi[2];
        for (int i = 0; i < 2; i++) {
            double u = k == 0 ? fmin(sh[0].a[i], sh[0].b[i]) : sh[1].c[i];
            double v = k == 0 ? fmax(sh[0].a[i], sh[0].b[i]) : sh[1].c[i];
            lo[i] = u - sh[k].r;
            hi[i] = v + sh[k].r;
        }
        if (hi[0] < box.c[0] - box.e[0] || lo[0] > box.c[0] + box.e[0] ||
            hi[1] < box.c[1] - box.e[1] || lo[1] > box.c[1] + box.e[1])
            continue;
        /* within the box's height (always, for the arm in its plane): the exact planar
         * penetration (sim/contact.c); else libccd's MPR in 3-D */
        double blo[2] = {box.c[0] - box.e[0], box.c[1] - box.e[1]};
        double bhi[2] = {box.c[0] + box.e[0], box.c[1] + box.e[1]};
        double zlo = k == 0 ? fmin(sh[0].a[2], sh[0].b[2]) - sh[0].r : sh[1].c[2] - sh[1].h;
        double zhi = k == 0 ? fmax(sh[0].a[2], sh[0].b[2]) + sh[0].r : sh[1].c[2] + sh[1].h;
        double depth, n[2], pos[2];
        if (zlo >= box.c[2] - box.e[2] && zhi <= box.c[2] + box.e[2]) {
            sim_contact_t pc;
            const double *sa = k == 0 ? sh[0].a : sh[1].c, *sb = k == 0 ? sh[0].b : sh[1].c;
            if (!sim_contact_capsule_rect(&pc, sa, sb, sh[k].r, blo, bhi))
                continue;
            depth = pc.depth_m;
            for (int i = 0; i < 2; i++) {
                n[i] = pc.normal[i];
                pos[i] = pc.pos_m[i];
            }
        } else {
            ccd_t c;
            sim_shape_ccd(&c);
            ccd_real_t cdepth;
            ccd_vec3_t dir, cpos;
            if (ccdMPRPenetration(&box, &sh[k], &c, &cdepth, &dir, &cpos) != 0)
                continue;
            double nn = hypot(ccdVec3X(&dir), ccdVec3Y(&dir));
            if (nn < 1e-9)
                continue;
            depth = cdepth;
            n[0] = ccdVec3X(&dir) / nn;
            n[1] = ccdVec3Y(&dir) / nn;
            pos[0] = ccdVec3X(&cpos);
            pos[1] = ccdVec3Y(&cpos);
        }
        if (depth / MM > a->max_depth_mm)
            a->max_depth_mm = depth / MM;
        double *cp = a->contact[a->n_contacts].pos_m, *cn = a->contact[a->n_contacts].normal;
        cp[0] = pos[0];
        cp[1] = pos[1];
        cp[2] = p->link_z_mm * MM;
        cn[0] = n[0];
        cn[1] = n[1];
        cn[2] = 0;
        a->contact[a->n_contacts].depth_m = depth;
        a->n_contacts++;
        a->contacts_made++;
    }
}

/* The step's contacts as ODE contact joints on the forearm (for dWorldStep). */
static void make_contact_joints(sim_arm_t *a)
{
    for (int c = 0; c < a->n_contacts; c++) {
        dContact ct;
        memset(&ct, 0, sizeof ct);
        ct.surface.mode = dContactSoftERP | dContactSoftCFM;
        ct.surface.mu = 0;
        ct.surface.soft_erp = TORSO_SOFT_ERP;
        ct.surface.soft_cfm = TORSO_SOFT_CFM;
        for (int i = 0; i < 3; i++) {
            ct.geom.pos[i] = a->contact[c].pos_m[i];
            ct.geom.normal[i] = a->contact[c].normal[i];
        }
        ct.geom.depth = a->contact[c].depth_m;
        dJointID j = dJointCreateContact(a->world, a->contacts, &ct);
        dJointAttach(j, a->body[1], 0);
    }
}

/* p, q completing the unit n to an orthonormal basis, as ODE 0.16.2's dxPlaneSpace. */
static void plane_space(const double n[3], double p[3], double q[3])
{
    if (fabs(n[2]) > 0.70710678118654752440) { /* M_SQRT1_2: p in the y-z plane */
        double a = n[1] * n[1] + n[2] * n[2];
        double k = 1.0 / sqrt(a);
        p[0] = 0;
        p[1] = -n[2] * k;
        p[2] = n[1] * k;
        q[0] = a * k;
        q[1] = -n[0] * p[2];
        q[2] = n[0] * p[1];
    } else { /* p in the x-y plane */
        double a = n[0] * n[0] + n[1] * n[1];
        double k = 1.0 / sqrt(a);
        p[0] = -n[1] * k;
        p[1] = n[0] * k;
        p[2] = 0;
        q[0] = -n[2] * p[1];
        q[1] = n[2] * p[0];
        q[2] = a * k;
    }
}

/* dq = 1/2 (0, w) q, as ODE 0.16.2's dDQfromW. */
static void dq_from_w(double dq[4], const double w[3], const double q[4])
{
    dq[0] = 0.5 * (-w[0] * q[1] - w[1] * q[2] - w[2] * q[3]);
    dq[1] = 0.5 * (w[0] * q[0] + w[1] * q[3] - w[2] * q[2]);
    dq[2] = 0.5 * (-w[0] * q[3] + w[1] * q[0] + w[2] * q[1]);
    dq[3] = 0.5 * (w[0] * q[2] - w[1] * q[1] + w[2] * q[0]);
}

/* Both bodies' new positions ps (m) and quaternions q, as dxStepBody leaves them through
 * dBodySetQuaternion (ODE 0.16.2's dxNormalize4: q / sqrt(((q0^2 + q1^2) + q2^2) + q3^2), then
 * dQtoR for R), written into the bodies' own arrays (those dBodyGet* point at), and their geoms
 * marked moved by dBodySetPosition. The two bodies side by side: their square roots and
 * divisions overlap. */
static void set_poses(sim_arm_t *a, const double ps[2][3], const double q[2][4])
{
    double l[2], n[2][4];
    for (int b = 0; b < 2; b++)
        l[b] = q[b][0] * q[b][0] + q[b][1] * q[b][1] + q[b][2] * q[b][2] + q[b][3] * q[b][3];
    if (!(l[0] > 0 && l[1] > 0)) { /* what dxNormalize4 does with a zero quaternion */
        for (int b = 0; b < 2; b++) {
            dBodySetPosition(a->body[b], ps[b][0], ps[b][1], ps[b][2]);
            dBodySetQuaternion(a->body[b], q[b]);
        }
        return;
    }
    for (int b = 0; b < 2; b++)
        l[b] = 1.0 / sqrt(l[b]);
    for (int b = 0; b < 2; b++) {
        for (int i = 0; i < 4; i++)
            n[b][i] = q[b][i] * l[b];
        const double *w = n[b];
        double qq1 = 2 * w[1] * w[1], qq2 = 2 * w[2] * w[2], qq3 = 2 * w[3] * w[3];
        double R[12] = {1 - qq2 - qq3,
                        2 * (w[1] * w[2] - w[0] * w[3]),
                        2 * (w[1] * w[3] + w[0] * w[2]),
                        0,
                        2 * (w[1] * w[2] + w[0] * w[3]),
                        1 - qq1 - qq3,
                        2 * (w[2] * w[3] - w[0] * w[1]),
                        0,
                        2 * (w[1] * w[3] - w[0] * w[2]),
                        2 * (w[2] * w[3] + w[0] * w[1]),
                        1 - qq1 - qq2,
                        0};
        memcpy((dReal *)a->ode[b].quat, w, 4 * sizeof(dReal));
        memcpy((dReal *)a->ode[b].rot, R, sizeof R);
    }
    for (int b = 0; b < 2; b++)
        dBodySetPosition(a->body[b], ps[b][0], ps[b][1], ps[b][2]);
}

/* One hinge's 5 rows as dxJointHinge::getInfo2 writes them (setBall's 3, then p and q of
 * dPlaneSpace(axis)), for body k = 0 (node 0) and 1 (node 1, absent for the shoulder): J[row][k]
 * = (linear 3, angular 3), rhs = c / h and cfm / h as stage 2a leaves them. */
static void hinge_rows(const sim_arm_t *a, int j, double fps, double erp, double cfm,
                       double J[5][2][6], double rhs[5], double cfm_h[5])
{
    int b1 = j == 0 ? 0 : 1; /* node 1: the upper arm, or none (the shoulder) */
    const dReal *r0 = a->ode[j].rot, *p0 = a->ode[j].pos;
    int nk = b1 ? 2 : 1; /* the halves ODE reads: no second body, no second half */
    for (int r = 0; r < 5; r++)
        for (int k = 0; k < nk; k++)
            for (int i = 0; i < 6; i++)
                J[r][k][i] = 0; /* dSetCrossMatrix* writes the non-zero entries alone */
    /* setBall */
    dVector3 a1, a2;
    J[0][0][0] = 1;
    J[1][0][1] = 1;
    J[2][0][2] = 1;
    dMultiply0_331(a1, r0, a->hinge_anchor_m[j][0]);
    dSetCrossMatrixMinus(&J[0][0][3], a1, 12);
    if (b1) {
        J[0][1][0] = -1;
        J[1][1][1] = -1;
        J[2][1][2] = -1;
        dMultiply0_331(a2, a->ode[0].rot, a->hinge_anchor_m[j][1]);
        dSetCrossMatrixPlus(&J[0][1][3], a2, 12);
    }
    double k = fps * erp;
    if (b1) {
        const dReal *p1 = a->ode[0].pos;
        for (int i = 0; i < 3; i++)
            rhs[i] = k * (a2[i] + p1[i] - a1[i] - p0[i]);
    } else {
        for (int i = 0; i < 3; i++)
            rhs[i] = k * (a->hinge_anchor_m[j][1][i] - a1[i] - p0[i]);
    }
    /* the two hinge rows */
    const double *ax1 = a->axis_w[j];
    dVector3 pp, qq, bb;
    plane_space(ax1, pp, qq);
    for (int i = 0; i < 3; i++) {
        J[3][0][3 + i] = pp[i];
        J[4][0][3 + i] = qq[i];
        if (b1) {
            J[3][1][3 + i] = -pp[i];
            J[4][1][3 + i] = -qq[i];
        }
    }
    if (b1) {
        dVector3 ax2;
        dMultiply0_331(ax2, a->ode[0].rot, a->hinge_axis[j][1]);
        dCalcVectorCross3(bb, ax1, ax2);
    } else {
        dCalcVectorCross3(bb, ax1, a->hinge_axis[j][1]);
    }
    rhs[3] = k * dCalcVectorDot3(bb, pp);
    rhs[4] = k * dCalcVectorDot3(bb, qq);
    for (int i = 0; i < 5; i++) {
        rhs[i] *= fps;
        cfm_h[i] = cfm * fps;
    }
}

/* x . y over a row of 6 (linear 3, angular 3), summed in the order of ODE's
 * MultiplyAddJinvMxJToA and MultiplySubJxRhsTmpFromRHS: lx, ly, lz, ax, ay, az. */
static inline double dot6(const double x[6], const double y[6])
{
    double sum = x[0] * y[0];
    sum += x[1] * y[1];
    sum += x[2] * y[2];
    sum += x[3] * y[3];
    sum += x[4] * y[4];
    sum += x[5] * y[5];
    return sum;
}

/* rhs -= J . tmp over a hinge's 5 rows (MultiplySubJxRhsTmpFromRHS). */
static void sub_jt(double rhs[5], double J[5][2][6], int half, const double t[6])
{
    for (int r = 0; r < 5; r++)
        rhs[r] -= dot6(J[r][half], t);
}

/* cf += J^T lambda over a hinge's 5 rows (MultiplyAddJxLambdaToCForce). */
static void add_jl(double cf[6], double J[5][2][6], int half, const double *lambda, int first)
{
    double s[6] = {0, 0, 0, 0, 0, 0};
    for (int r = 0; r < 5; r++)
        for (int i = 0; i < 6; i++)
            s[i] += J[r][half][i] * lambda[r];
    for (int i = 0; i < 6; i++)
        cf[i] = (first ? 0.0 : cf[i]) + s[i]; /* ODE's force starts at zero */
}

/* A = L D L^T for ODE's 10 x 10 A (lower triangle, row stride 12): L in place below the
 * diagonal, d = 1 / D; ODE 0.16.2's dFactorLDLT for n = 10 (fastldltfactor_impl.h: blocks of
 * 2 rows, scaleAndFactorizeL1FirstRowStripe_2, then solveL1Stripe_2 and
 * scaleAndFactorizeL1Stripe_2), every sum in its order. */
static void ldlt10_factor(double A[10][12], double d[10])
{
    {
        double Y11 = A[0][0], Y21 = A[1][0], Y22 = A[1][1];
        double dd = 1.0 / Y11;
        d[0] = dd;
        double q2 = Y21 * dd;
        A[1][0] = q2;
        double sum = Y21 * q2;
        d[1] = 1.0 / (Y22 - sum);
    }
    #pragma GCC unroll 8
    for (int i = 2; i < 10; i += 2) {
        double *B1 = A[i], *B2 = A[i + 1];
        /* L X = B for the two rows' entries left of the diagonal, 2 x 2 blocks */
        #pragma GCC unroll 8
        for (int bs = 0; bs < i; bs += 2) {
            double Z11 = 0, Z12 = 0, Z21 = 0, Z22 = 0;
            #pragma GCC unroll 8
            for (int k = 0; k < bs; k++) {
                double p1 = A[bs][k], q1 = B1[k], q2 = B2[k], p2 = A[bs + 1][k];
                Z11 += p1 * q1;
                Z12 += p1 * q2;
                Z21 += p2 * q1;
                Z22 += p2 * q2;
            }
            double Y11 = B1[bs] - Z11, Y12 = B2[bs] - Z12;
            double p2 = A[bs + 1][bs];
            B1[bs] = Y11;
            B2[bs] = Y12;
            B1[bs + 1] = B1[bs + 1] - Z21 - p2 * Y11;
            B2[bs + 1] = B2[bs + 1] - Z22 - p2 * Y12;
        }
        /* scale them by D^-1 and factor the 2 x 2 diagonal block */
        double Z11 = 0, Z21 = 0, Z22 = 0;
        #pragma GCC unroll 10
        for (int k = 0; k < i; k++) {
            double p1 = B1[k], p2 = B2[k], dd = d[k];
            double q1 = p1 * dd, q2 = p2 * dd;
            B1[k] = q1;
            B2[k] = q2;
            Z11 += p1 * q1;
            Z21 += p2 * q1;
            Z22 += p2 * q2;
        }
        double Y11 = B1[i] - Z11, Y21 = B2[i] - Z21, Y22 = B2[i + 1] - Z22;
        double dd = 1.0 / Y11;
        d[i] = dd;
        double q2 = Y21 * dd;
        B2[i] = q2;
        double sum = Y21 * q2;
        d[i + 1] = 1.0 / (Y22 - sum);
    }
}

/* The forward half of ldlt10_solve: b = L^-1 b. */
static inline void ldlt10_forward(double L[10][12], double b[10])
{
    #pragma GCC unroll 8
    for (int bs = 0; bs < 8; bs += 4) {
        double Z[4] = {0, 0, 0, 0};
        #pragma GCC unroll 8
        for (int k = 0; k < bs; k++)
            for (int r = 0; r < 4; r++)
                Z[r] += L[bs + r][k] * b[k];
        double Y11 = b[bs] - Z[0];
        b[bs] = Y11;
        double Y21 = b[bs + 1] - Z[1] - L[bs + 1][bs] * Y11;
        b[bs + 1] = Y21;
        double Y31 = b[bs + 2] - Z[2] - L[bs + 2][bs] * Y11 - L[bs + 2][bs + 1] * Y21;
        b[bs + 2] = Y31;
        b[bs + 3] = b[bs + 3] - Z[3] - L[bs + 3][bs] * Y11 - L[bs + 3][bs + 1] * Y21 -
                    L[bs + 3][bs + 2] * Y31;
    }
    #pragma GCC unroll 8
    for (int i = 8; i < 10; i++) {
        double Z11 = 0, Z12 = 0;
        int k = 0;
        #pragma GCC unroll 8
        for (; k + 1 < i; k += 2) {
            Z11 += L[i][k] * b[k];
            Z12 += L[i][k + 1] * b[k + 1];
        }
        if (k < i)
            Z11 += L[i][k] * b[k];
        b[i] = b[i] - (Z11 + Z12);
    }
}

/* The backward half of ldlt10_solve: b = L^-T b. */
static inline void ldlt10_backward(double L[10][12], double b[10])
{
    b[8] = b[8] - L[9][8] * b[9];
    #pragma GCC unroll 8
    for (int top = 7; top >= 3; top -= 4) {
        double Z[4] = {0, 0, 0, 0}; /* rows top, top - 1, top - 2, top - 3 */
        #pragma GCC unroll 8
        for (int j = 9; j > top; j--)
            for (int r = 3; r >= 0; r--)
                Z[r] += L[j][top - r] * b[j];
        double Y11 = b[top] - Z[0];
        b[top] = Y11;
        double Y21 = b[top - 1] - Z[1] - L[top][top - 1] * Y11;
        b[top - 1] = Y21;
        double Y31 = b[top - 2] - Z[2] - L[top][top - 2] * Y11 - L[top - 1][top - 2] * Y21;
        b[top - 2] = Y31;
        b[top - 3] = b[top - 3] - Z[3] - L[top][top - 3] * Y11 - L[top - 1][top - 3] * Y21 -
                     L[top - 2][top - 3] * Y31;
    }
}

/* b = (L D L^T)^-1 b from ldlt10_factor; ODE 0.16.2's dSolveLDLT for n = 10
 * (fastlsolve_impl.h solveL1Straight: rows 0-3 and 4-7 as 4 x 1 blocks, rows 8 and 9 with
 * even and odd columns summed apart; the scaling; fastltsolve_impl.h solveL1Transposed: rows 9
 * and 8, then 7-4 and 3-0, the solved rows summed from the last), every sum in its order. */
static void ldlt10_solve(double L[10][12], const double d[10], double b[10])
{
    ldlt10_forward(L, b);
    for (int k = 0; k < 10; k++)
        b[k] *= d[k];
    ldlt10_backward(L, b);
}

/* A row beyond the hinges' 10 (a joint at its stop, a torso contact) as getInfo2 writes it:
 * J per body (0 the upper arm, 1 the forearm; linear 3, angular 3, zero for a body it does not
 * touch), c (m/s or rad/s) and cfm, and its bound: sign +1 for lo = 0, hi = inf, -1 for
 * lo = -inf, hi = 0. */
typedef struct {
    double J[2][6];
    double c, cfm;
    int sign;
} xrow_t;

#define XROWS_MAX 4 /* two stops, two contacts */

/* x = A^-1 b for the rows in[0..n) of the symmetric positive definite A (lower triangle
 * read), by Cholesky: A_ss = L L^T. 0, or -1 if a pivot is not positive. */
static int chol_solve(int n, const int in[XROWS_MAX], double A[XROWS_MAX][XROWS_MAX],
                      const double b[XROWS_MAX], double x[XROWS_MAX])
{
    double L[XROWS_MAX][XROWS_MAX], y[XROWS_MAX];
    for (int r = 0; r < n; r++) {
        for (int c = 0; c <= r; c++) {
            double s = A[in[r]][in[c]];
            for (int k = 0; k < c; k++)
                s -= L[r][k] * L[c][k];
            if (c == r) {
                if (!(s > 0))
                    return -1;
                L[r][r] = sqrt(s);
            } else {
                L[r][c] = s / L[c][c];
            }
        }
        double s = b[in[r]];
        for (int k = 0; k < r; k++)
            s -= L[r][k] * y[k];
        y[r] = s / L[r][r];
    }
    for (int r = n - 1; r >= 0; r--) {
        double s = y[r];
        for (int k = r + 1; k < n; k++)
            s -= L[k][r] * x[in[k]];
        x[in[r]] = s / L[r][r];
    }
    return 0;
}

/* The LCP A x = b + w of ODE's dLCP (lcp.cpp) for n <= XROWS_MAX rows bounded on one side
 * (sign[i] x >= 0, sign[i] w >= 0, x w = 0), A symmetric positive definite (lower triangle
 * read): Murty's least-index principal pivoting, each row either free (w = 0) or clamped
 * (x = 0); finite for a positive definite A. 0 (and the count of rows left clamped in
 * *clamped), or -1 if it did not settle in 4 * 2^n pivots. */
static int lcp_solve(int n, double A[XROWS_MAX][XROWS_MAX], const double b[XROWS_MAX],
                     const int sign[XROWS_MAX], double x[XROWS_MAX], int *clamped)
{
    int freed[XROWS_MAX];
    for (int i = 0; i < n; i++)
        freed[i] = 1;
    for (int it = 0; it < 4 << n; it++) {
        int in[XROWS_MAX] = {0}, m = 0;
        for (int i = 0; i < n; i++) {
            if (freed[i])
                in[m++] = i;
            else
                x[i] = 0;
        }
        if (chol_solve(m, in, A, b, x) != 0)
            return -1;
        int flip = -1;
        for (int i = 0; i < n && flip < 0; i++) {
            if (freed[i]) {
                if (sign[i] * x[i] < 0)
                    flip = i;
            } else {
                double w = -b[i];
                for (int k = 0; k < n; k++)
                    w += (k <= i ? A[i][k] : A[k][i]) * x[k];
                if (sign[i] * w < 0)
                    flip = i;
            }
        }
        if (flip < 0) {
            *clamped = 0;
            for (int i = 0; i < n; i++)
                *clamped += !freed[i];
            return 0;
        }
        freed[flip] = !freed[flip];
    }
    return -1;
}

/* ODE 0.16.2's dxStepIsland for the two bodies and the two hinges, in its order: M^-1 J^T
 * lambda with (J M^-1 J^T + CFM/h) lambda = c/h - J (v/h + M^-1 f) (step.cpp stages 0-4),
 * then dxStepBody's explicit update, written back through ODE's setters (dBodySetQuaternion
 * normalises and rebuilds R as dxStepBody does). The island's order: the shoulder's rows
 * first, then the elbow's (node 0 the forearm, node 1 the upper arm). With no extra row the
 * 10 unbounded rows are solved as dxSolveLCP_AllUnbounded does (ODE's bits); with nx rows x
 * (stops, contacts) the LCP of all 10 + nx, the hinges' rows eliminated through their LDLT and
 * the nx rows' LCP solved by lcp_solve. 0, or -1 (nothing written: the caller
 * steps with dWorldStep) if the LCP was not solved. */
static int own_step(sim_arm_t *a, double h, const xrow_t *x, int nx)
{
    const double fps = 1.0 / h, erp = a->erp, cfm = a->cfm;
    double invI[2][12], tmp[2][6];
    for (int b = 0; b < 2; b++) {
        const dReal *r = a->ode[b].rot;
        dMatrix3 t;
        dMultiply2_333(t, a->inv_i_body[b], r);
        dMultiply0_333(invI[b], r, t);
        const dReal *f = a->ode[b].force, *tq = a->ode[b].torque;
        const dReal *lv = a->ode[b].lvel, *av = a->ode[b].avel;
        for (int i = 0; i < 3; i++)
            tmp[b][i] = f[i] * a->inv_mass_kg[b] + lv[i] * fps;
        dMultiply0_331(&tmp[b][3], invI[b], tq);
        for (int i = 0; i < 3; i++)
            tmp[b][3 + i] += av[i] * fps;
    }
    /* rows: 0-4 the shoulder (node 0 the upper arm, body 0), 5-9 the elbow (node 0 the
     * forearm, body 1; node 1 the upper arm) */
    static const int body_of[2][2] = {{0, -1}, {1, 0}};
    double J[2][5][2][6], rhs[10], cfm_h[10], jm[2][2][5][6];
    double A[10][12]; /* ODE's A (nskip dPAD(10) = 12): its lower triangle */
    for (int j = 0; j < 2; j++) {
        hinge_rows(a, j, fps, erp, cfm, J[j], rhs + 5 * j, cfm_h + 5 * j);
        for (int i = 0; i < 5; i++)
            A[5 * j + i][5 * j + i] = cfm_h[5 * j + i];
        for (int k = 0; k < 2; k++) {
            int b = body_of[j][k];
            if (b < 0)
                continue;
            for (int r = 0; r < 5; r++) {
                for (int i = 0; i < 3; i++)
                    jm[j][k][r][i] = J[j][r][k][i] * a->inv_mass_kg[b];
                dMultiply0_133(&jm[j][k][r][3], &J[j][r][k][3], invI[b]);
            }
        }
    }
    /* stage 2c: the shoulder's block, then the elbow's (its forearm half, its upper-arm half,
     * then the upper arm's coupling to the shoulder). ODE's A is zero before the sums but for
     * the diagonal's CFM / h; dFactorLDLT reads its lower triangle alone. */
    for (int r = 0; r < 5; r++) {
        for (int c = 0; c < r; c++) {
            A[r][c] = 0.0 + dot6(jm[0][0][r], J[0][c][0]);
            A[5 + r][5 + c] = (0.0 + dot6(jm[1][0][r], J[1][c][0])) + dot6(jm[1][1][r], J[1][c][1]);
        }
        A[r][r] += dot6(jm[0][0][r], J[0][r][0]);
        A[5 + r][5 + r] = (A[5 + r][5 + r] + dot6(jm[1][0][r], J[1][r][0])) +
                          dot6(jm[1][1][r], J[1][r][1]);
        for (int c = 0; c < 5; c++)
            A[5 + r][c] = 0.0 + dot6(jm[1][1][r], J[0][c][0]);
    }
    sub_jt(rhs, J[0], 0, tmp[0]);
    sub_jt(rhs + 5, J[1], 0, tmp[1]);
    sub_jt(rhs + 5, J[1], 1, tmp[0]);
    double lambda[10 + XROWS_MAX];
    if (nx == 0) {
        /* stage 3: every row unbounded, dxSolveLCP_AllUnbounded */
        double d[10];
        memcpy(lambda, rhs, 10 * sizeof lambda[0]);
        ldlt10_factor(A, d);
        ldlt10_solve(A, d, lambda);
    } else {
        /* the extra rows against the hinges' (a_e = A_he) and each other (A_ee), their
         * right-hand sides; the hinges' block eliminated through its LDLT (u = L^-1 a_e,
         * L^-1 b_h), the extra rows' LCP on the Schur complement S = A_ee - u_e D^-1 u_f,
         * q = b_e - u_e D^-1 L^-1 b_h, then x_h = A_hh^-1 (b_h - sum a_e x_e) */
        double ae[XROWS_MAX][10], z[XROWS_MAX][10], S[XROWS_MAX][XROWS_MAX], q[XROWS_MAX];
        double xe[XROWS_MAX];
        int sign[XROWS_MAX];
        for (int e = 0; e < nx; e++) {
            double xm[2][6]; /* J M^-1 of the row, per body */
            for (int b = 0; b < 2; b++) {
                for (int i = 0; i < 3; i++)
                    xm[b][i] = x[e].J[b][i] * a->inv_mass_kg[b];
                dMultiply0_133(&xm[b][3], &x[e].J[b][3], invI[b]);
            }
            for (int j = 0; j < 2; j++)
                for (int r = 0; r < 5; r++) {
                    double sum = 0;
                    for (int k = 0; k < 2; k++)
                        if (body_of[j][k] >= 0)
                            sum += dot6(xm[body_of[j][k]], J[j][r][k]);
                    ae[e][5 * j + r] = sum;
                }
            for (int f = 0; f <= e; f++)
                S[e][f] = dot6(xm[0], x[f].J[0]) + dot6(xm[1], x[f].J[1]);
            S[e][e] += x[e].cfm * fps;
            q[e] = x[e].c * fps - dot6(x[e].J[0], tmp[0]) - dot6(x[e].J[1], tmp[1]);
            sign[e] = x[e].sign;
        }
        double d[10], ub[10];
        ldlt10_factor(A, d);
        memcpy(ub, rhs, sizeof ub);
        ldlt10_forward(A, ub); /* L^-1 b_h */
        for (int e = 0; e < nx; e++) {
            memcpy(z[e], ae[e], sizeof z[e]);
            ldlt10_forward(A, z[e]); /* u_e = L^-1 a_e: a_e . A^-1 a_f = u_e D^-1 u_f */
            for (int f = 0; f <= e; f++)
                for (int i = 0; i < 10; i++)
                    S[e][f] -= z[e][i] * d[i] * z[f][i];
            for (int i = 0; i < 10; i++)
                q[e] -= z[e][i] * d[i] * ub[i];
        }
        int clamped = 0;
        if (lcp_solve(nx, S, q, sign, xe, &clamped) != 0)
            return -1;
        /* x_h = A_hh^-1 (b_h - sum a_e x_e) */
        memcpy(lambda, rhs, 10 * sizeof lambda[0]);
        for (int e = 0; e < nx; e++) {
            lambda[10 + e] = xe[e];
            for (int i = 0; i < 10; i++)
                lambda[i] -= ae[e][i] * xe[e];
        }
        ldlt10_solve(A, d, lambda);
        a->lcp_clamped += clamped > 0;
        a->lcp_multi += nx > 1;
    }
    /* stage 4: the forearm (the elbow's node 0), the upper arm (the elbow's node 1, then the
     * shoulder's node 0: ODE's list of the body's joints, last linked first); then the extra
     * rows */
    double cf[2][6];
    add_jl(cf[1], J[1], 0, lambda + 5, 1);
    add_jl(cf[0], J[1], 1, lambda + 5, 1);
    add_jl(cf[0], J[0], 0, lambda, 0);
    for (int e = 0; e < nx; e++)
        for (int b = 0; b < 2; b++)
            for (int i = 0; i < 6; i++)
                cf[b][i] += x[e].J[b][i] * lambda[10 + e];
    double pose_p[2][3], pose_q[2][4];
    for (int b = 0; b < 2; b++) {
        const dReal *f = a->ode[b].force, *tq = a->ode[b].torque;
        const dReal *lv0 = a->ode[b].lvel, *av0 = a->ode[b].avel;
        const dReal *ps0 = a->ode[b].pos, *q0 = a->ode[b].quat;
        double k = h * a->inv_mass_kg[b];
        dVector3 lv, av, acc, ps;
        dQuaternion q, dq;
        for (int i = 0; i < 3; i++) {
            lv[i] = lv0[i] + (cf[b][i] + f[i]) * k;
            acc[i] = (cf[b][3 + i] + tq[i]) * h;
            av[i] = av0[i];
        }
        dMultiplyAdd0_331(av, invI[b], acc);
        for (int i = 0; i < 3; i++)
            ps[i] = ps0[i] + h * lv[i];
        dq_from_w(dq, av, q0);
        for (int i = 0; i < 4; i++)
            q[i] = q0[i] + h * dq[i];
        /* what dxStepBody leaves, written into the body's own arrays (those dBodyGet* point
         * at); set_poses normalises q, builds R and marks the geoms moved */
        dReal *wl = (dReal *)a->ode[b].lvel;
        dReal *wa = (dReal *)a->ode[b].avel, *wf = (dReal *)a->ode[b].force;
        dReal *wt = (dReal *)a->ode[b].torque;
        for (int i = 0; i < 3; i++) {
            wl[i] = lv[i];
            wa[i] = av[i];
            wf[i] = 0;
            wt[i] = 0;
            pose_p[b][i] = ps[i];
        }
        memcpy(pose_q[b], q, sizeof pose_q[b]);
    }
    set_poses(a, (const double(*)[3])pose_p, (const double(*)[4])pose_q);
    return 0;
}

/* The rows ODE's step adds to the hinges' 10 for the state as it is, into x: a stop row for a
 * joint at or past a stop (hinge.cpp getInfo1: testRotationalLimit of the same angle; addLimot:
 * J = +-axis, c = -fps stop_erp (q - stop), cfm stop_cfm; no bounce, no motor), then a normal
 * row per torso contact on the forearm (contact.cpp getInfo2 without friction: J = (n, r x n),
 * c = fps soft_erp depth, cfm soft_cfm). The count, or -1 for a case ODE's step alone takes
 * (both stops at one angle, more than XROWS_MAX rows). */
static int extra_rows(const sim_arm_t *a, double fps, xrow_t x[XROWS_MAX])
{
    const sim_plant_t *p = a->plant;
    int n = 0;
    for (int j = 0; j < DR_N_JOINTS; j++) {
        double lo = p->q_min_rad[j], hi = p->q_max_rad[j], q = a->q_rad[j];
        if (!((lo >= -ODE_PI || hi <= ODE_PI) && lo <= hi) || (q > lo && q < hi))
            continue;
        if (lo == hi)
            return -1;
        memset(&x[n], 0, sizeof x[n]);
        int b0 = j == 0 ? 0 : 1; /* node 0: the upper arm, or the forearm (the elbow) */
        const double *ax1 = a->axis_w[j];
        for (int i = 0; i < 3; i++) {
            x[n].J[b0][3 + i] = ax1[i];
            if (j == 1)
                x[n].J[0][3 + i] = -ax1[i]; /* node 1: the upper arm */
        }
        double err = q <= lo ? q - lo : q - hi;
        x[n].c = -(fps * a->stop_erp[j]) * err;
        x[n].cfm = a->stop_cfm[j];
        x[n].sign = q <= lo ? 1 : -1;
        n++;
    }
    if (n + a->n_contacts > XROWS_MAX)
        return -1;
    for (int c = 0; c < a->n_contacts; c++) {
        memset(&x[n], 0, sizeof x[n]);
        const double *nv = a->contact[c].normal, *bp = a->ode[1].pos;
        double r[3];
        for (int i = 0; i < 3; i++) {
            r[i] = a->contact[c].pos_m[i] - bp[i];
            x[n].J[1][i] = nv[i];
        }
        x[n].J[1][3] = r[1] * nv[2] - r[2] * nv[1];
        x[n].J[1][4] = r[2] * nv[0] - r[0] * nv[2];
        x[n].J[1][5] = r[0] * nv[1] - r[1] * nv[0];
        double depth = a->contact[c].depth_m; /* contactp.min_depth 0, max_vel infinite */
        x[n].c = fps * TORSO_SOFT_ERP * (depth < 0 ? 0 : depth);
        x[n].cfm = TORSO_SOFT_CFM;
        x[n].sign = 1;
        n++;
    }
    return n;
}

/* 1 if v is +0 (not -0, not anything else). */
static inline int plus_zero(double v)
{
    uint64_t u;
    memcpy(&u, &v, sizeof u);
    return u == 0;
}

/* 1 if the state lies in the links' plane as planar_step needs it: both bodies at plane_z_m,
 * turned about z alone (quaternion x, y and R's z row and column zero), moving in the
 * plane (z velocity, x and y angular velocity +0) and pushed in it (force z, torque x, y 0). */
static int in_plane(const sim_arm_t *a)
{
    if (!a->planar_plant)
        return 0;
    for (int b = 0; b < 2; b++) {
        const dReal *q = a->ode[b].quat, *r = a->ode[b].rot, *x = a->ode[b].pos;
        const dReal *v = a->ode[b].lvel, *w = a->ode[b].avel;
        const dReal *f = a->ode[b].force, *t = a->ode[b].torque;
        if (!(q[1] == 0 && q[2] == 0 && x[2] == a->plane_z_m && r[2] == 0 && r[6] == 0 &&
              r[8] == 0 && r[9] == 0 && plus_zero(v[2]) && plus_zero(w[0]) &&
              plus_zero(w[1]) && f[2] == 0 && t[0] == 0 && t[1] == 0))
            return 0;
    }
    return 1;
}

/* x . y over the plane's components (lx, ly, az) of a row of 6, in dot6's order: the
 * out-of-plane products dot6 adds between ly and az are zeros in the plane. */
static inline double dot3p(const double x[3], const double y[3])
{
    double sum = x[0] * y[0];
    sum += x[1] * y[1];
    sum += x[2] * y[2];
    return sum;
}

/* The LDLT factor of A's plane block (ODE's rows 0, 1, 5, 6 as ldlt10_factor leaves them:
 * L's entries below the diagonal, d = 1 / D). */
typedef struct {
    double L10, L50, L51, L60, L61, L65;
    double d[4];
} plane_ldlt_t;

/* v = L^-1 v for the plane's rows (v[0..3]: ODE's rows 0, 1, 5, 6), ldlt10_forward's sums. */
static inline void plane_forward(const plane_ldlt_t *f, double v[4])
{
    v[1] = v[1] - f->L10 * v[0];
    v[2] = v[2] - ((0.0 + f->L50 * v[0]) + f->L51 * v[1]);
    v[3] = (v[3] - ((0.0 + f->L60 * v[0]) + f->L61 * v[1])) - f->L65 * v[2];
}

/* v = (L D L^T)^-1 v for the plane's rows, ldlt10_solve's sums: forward, D^-1, backward. */
static inline void plane_solve(const plane_ldlt_t *f, double v[4])
{
    plane_forward(f, v);
    for (int i = 0; i < 4; i++)
        v[i] *= f->d[i];
    v[2] = v[2] - f->L65 * v[3];
    v[1] = v[1] - ((0.0 + f->L61 * v[3]) + f->L51 * v[2]);
    v[0] = (v[0] - ((0.0 + f->L60 * v[3]) + f->L50 * v[2])) - f->L10 * v[1];
}

/* 1 if extra row x has no component out of the plane (linear z, angular x and y). */
static int xrow_in_plane(const xrow_t *x)
{
    for (int b = 0; b < 2; b++)
        if (!(x->J[b][2] == 0 && x->J[b][3] == 0 && x->J[b][4] == 0))
            return 0;
    return 1;
}

/* own_step for a state in the plane (in_plane), on the rows and components the plane leaves
 * non-zero. In the plane the ball joints' z rows and the hinges' p and q rows (rows 2-4 and
 * 7-9), and each body's z velocity and x, y angular velocity, are uncoupled from the rest:
 * their entries of J M^-1, A, its LDLT factor, the right-hand side and lambda are all zeros
 * (+0 or -0). own_step adds them into sums whose other terms are the plane's; x + 0 = x, so
 * with no extra row dropping them leaves every non-zero sum's bits, and each sum that can come
 * out zero starts from 0.0 + or ends in a non-zero term as own_step's do: ODE's bits
 * (tests/sim/test_arm.c compares the states bit for bit). Rows kept: the shoulder's x, y (ODE's
 * rows 0, 1) and the elbow's x, y (rows 5, 6); components: lx, ly, az. With nx extra rows x in
 * the plane (stops; torso contacts, whose normals and points lie in it) their LCP is solved as
 * own_step solves it, on the Schur complement of these 4 rows: to rounding, as there. The
 * bodies' out-of-plane state stays +0 (z velocity, x, y angular velocity: +0 plus zeros) and at
 * plane_z_m, as dxStepBody leaves it. 0, or -1 (nothing written) if the LCP was not solved. */
static int planar_step(sim_arm_t *a, double h, const xrow_t *x, int nx)
{
    const double fps = 1.0 / h, erp = a->erp, cfm_h = a->cfm * fps;
    double c[2], tmp[2][3];
    for (int b = 0; b < 2; b++) {
        /* (R I^-1 R^T)_zz for R's z row and column zero (dMultiply2_333, dMultiply0_333):
         * R22 (I^-1_zz R22); R22 is 1 after a step, 1 +- 1 ulp after dBodySetRotation */
        const double r22 = a->ode[b].rot[10];
        c[b] = r22 * (a->inv_i_body[b][10] * r22);
        const dReal *f = a->ode[b].force, *tq = a->ode[b].torque;
        const dReal *lv = a->ode[b].lvel, *av = a->ode[b].avel;
        tmp[b][0] = f[0] * a->inv_mass_kg[b] + lv[0] * fps;
        tmp[b][1] = f[1] * a->inv_mass_kg[b] + lv[1] * fps;
        tmp[b][2] = c[b] * tq[2];
        tmp[b][2] += av[2] * fps;
    }
    /* J[j][r][k] for hinge j's ball rows r = x, y and its nodes k (lx, ly, az): setBall's
     * rows with the anchors a1 = R0 anchor0 (node 0), a2 = R1 anchor1 (node 1) */
    double J[2][2][2][3], jm[2][2][2][3], rhs[2][2];
    const double k_erp = fps * erp;
    for (int j = 0; j < 2; j++) {
        const dReal *r0 = a->ode[j].rot, *p0 = a->ode[j].pos;
        const double *an0 = a->hinge_anchor_m[j][0];
        double a1x = r0[0] * an0[0] + r0[1] * an0[1], a1y = r0[4] * an0[0] + r0[5] * an0[1];
        J[j][0][0][0] = 1;
        J[j][0][0][1] = 0;
        J[j][0][0][2] = -a1y;
        J[j][1][0][0] = 0;
        J[j][1][0][1] = 1;
        J[j][1][0][2] = a1x;
        if (j == 1) {
            const dReal *r1 = a->ode[0].rot, *p1 = a->ode[0].pos;
            const double *an1 = a->hinge_anchor_m[1][1];
            double a2x = r1[0] * an1[0] + r1[1] * an1[1], a2y = r1[4] * an1[0] + r1[5] * an1[1];
            J[1][0][1][0] = -1;
            J[1][0][1][1] = 0;
            J[1][0][1][2] = a2y;
            J[1][1][1][0] = 0;
            J[1][1][1][1] = -1;
            J[1][1][1][2] = -a2x;
            rhs[1][0] = k_erp * (a2x + p1[0] - a1x - p0[0]);
            rhs[1][1] = k_erp * (a2y + p1[1] - a1y - p0[1]);
        } else {
            const double *aw = a->hinge_anchor_m[0][1];
            rhs[0][0] = k_erp * (aw[0] - a1x - p0[0]);
            rhs[0][1] = k_erp * (aw[1] - a1y - p0[1]);
        }
        for (int r = 0; r < 2; r++) {
            rhs[j][r] *= fps;
            for (int k = 0; k <= j; k++) {
                int b = j == 0 ? 0 : (k == 0 ? 1 : 0);
                jm[j][r][k][0] = J[j][r][k][0] * a->inv_mass_kg[b];
                jm[j][r][k][1] = J[j][r][k][1] * a->inv_mass_kg[b];
                jm[j][r][k][2] = J[j][r][k][2] * c[b];
            }
        }
    }
    /* A's plane block, own_step's sums (rows 0, 1, 5, 6) */
    double A00 = cfm_h + dot3p(jm[0][0][0], J[0][0][0]);
    double A10 = 0.0 + dot3p(jm[0][1][0], J[0][0][0]);
    double A11 = cfm_h + dot3p(jm[0][1][0], J[0][1][0]);
    double A50 = 0.0 + dot3p(jm[1][0][1], J[0][0][0]);
    double A51 = 0.0 + dot3p(jm[1][0][1], J[0][1][0]);
    double A60 = 0.0 + dot3p(jm[1][1][1], J[0][0][0]);
    double A61 = 0.0 + dot3p(jm[1][1][1], J[0][1][0]);
    double A55 = (cfm_h + dot3p(jm[1][0][0], J[1][0][0])) + dot3p(jm[1][0][1], J[1][0][1]);
    double A65 = (0.0 + dot3p(jm[1][1][0], J[1][0][0])) + dot3p(jm[1][1][1], J[1][0][1]);
    double A66 = (cfm_h + dot3p(jm[1][1][0], J[1][1][0])) + dot3p(jm[1][1][1], J[1][1][1]);
    double bh[4]; /* the right-hand side of rows 0, 1, 5, 6 */
    bh[0] = rhs[0][0] - dot3p(J[0][0][0], tmp[0]);
    bh[1] = rhs[0][1] - dot3p(J[0][1][0], tmp[0]);
    bh[2] = rhs[1][0] - dot3p(J[1][0][0], tmp[1]);
    bh[3] = rhs[1][1] - dot3p(J[1][1][0], tmp[1]);
    bh[2] -= dot3p(J[1][0][1], tmp[0]);
    bh[3] -= dot3p(J[1][1][1], tmp[0]);
    /* ldlt10_factor on those rows: the first block; row 5 in the block of rows 4, 5; row 6 in
     * that of rows 6, 7 (the other rows' entries are zeros) */
    plane_ldlt_t f;
    f.d[0] = 1.0 / A00;
    f.L10 = A10 * f.d[0];
    f.d[1] = 1.0 / (A11 - A10 * f.L10);
    double L51u = A51 - f.L10 * A50; /* unscaled, before the block's D^-1 */
    f.L50 = A50 * f.d[0];
    f.L51 = L51u * f.d[1];
    f.d[2] = 1.0 / (A55 - ((0.0 + A50 * f.L50) + L51u * f.L51));
    double L61u = A61 - f.L10 * A60;
    double L65u = A65 - ((0.0 + f.L50 * A60) + f.L51 * L61u);
    f.L60 = A60 * f.d[0];
    f.L61 = L61u * f.d[1];
    f.L65 = L65u * f.d[2];
    f.d[3] = 1.0 / (A66 - (((0.0 + A60 * f.L60) + L61u * f.L61) + L65u * f.L65));
    double lam[4], xe[XROWS_MAX];
    memcpy(lam, bh, sizeof lam);
    if (nx > 0) {
        /* own_step's Schur complement on the plane's rows: a_e = A_he, u = L^-1 a_e,
         * S = A_ee - u_e D^-1 u_f, q = b_e - u_e D^-1 L^-1 b_h; x_h = A_hh^-1 (b_h - a_e x_e) */
        static const int row_j[4] = {0, 0, 1, 1}, row_r[4] = {0, 1, 0, 1};
        double ae[XROWS_MAX][4], z[XROWS_MAX][4], S[XROWS_MAX][XROWS_MAX], q[XROWS_MAX];
        double xm[XROWS_MAX][2][3], ub[4];
        int sign[XROWS_MAX];
        memcpy(ub, bh, sizeof ub);
        plane_forward(&f, ub);
        for (int e = 0; e < nx; e++) {
            for (int b = 0; b < 2; b++) {
                xm[e][b][0] = x[e].J[b][0] * a->inv_mass_kg[b];
                xm[e][b][1] = x[e].J[b][1] * a->inv_mass_kg[b];
                xm[e][b][2] = x[e].J[b][5] * c[b];
            }
            for (int i = 0; i < 4; i++) {
                int j = row_j[i], r = row_r[i];
                double sum = dot3p(xm[e][j], J[j][r][0]); /* node 0: body j */
                if (j == 1)
                    sum += dot3p(xm[e][0], J[1][r][1]);
                ae[e][i] = sum;
            }
            double je[2][3] = {{x[e].J[0][0], x[e].J[0][1], x[e].J[0][5]},
                               {x[e].J[1][0], x[e].J[1][1], x[e].J[1][5]}};
            for (int g = 0; g <= e; g++) {
                double jg[2][3] = {{x[g].J[0][0], x[g].J[0][1], x[g].J[0][5]},
                                   {x[g].J[1][0], x[g].J[1][1], x[g].J[1][5]}};
                S[e][g] = dot3p(xm[e][0], jg[0]) + dot3p(xm[e][1], jg[1]);
            }
            S[e][e] += x[e].cfm * fps;
            q[e] = x[e].c * fps - dot3p(je[0], tmp[0]) - dot3p(je[1], tmp[1]);
            sign[e] = x[e].sign;
            memcpy(z[e], ae[e], sizeof z[e]);
            plane_forward(&f, z[e]);
            for (int g = 0; g <= e; g++)
                for (int i = 0; i < 4; i++)
                    S[e][g] -= z[e][i] * f.d[i] * z[g][i];
            for (int i = 0; i < 4; i++)
                q[e] -= z[e][i] * f.d[i] * ub[i];
        }
        int clamped = 0;
        if (lcp_solve(nx, S, q, sign, xe, &clamped) != 0)
            return -1;
        for (int e = 0; e < nx; e++)
            for (int i = 0; i < 4; i++)
                lam[i] -= ae[e][i] * xe[e];
        a->lcp_clamped += clamped > 0;
        a->lcp_multi += nx > 1;
    }
    plane_solve(&f, lam);
    /* stage 4: J^T lambda (add_jl's order), the extra rows', then dxStepBody */
    double cf[2][3];
    for (int i = 0; i < 3; i++) {
        cf[1][i] = 0.0 + ((0.0 + J[1][0][0][i] * lam[2]) + J[1][1][0][i] * lam[3]);
        cf[0][i] = 0.0 + ((0.0 + J[1][0][1][i] * lam[2]) + J[1][1][1][i] * lam[3]);
        cf[0][i] = cf[0][i] + ((0.0 + J[0][0][0][i] * lam[0]) + J[0][1][0][i] * lam[1]);
    }
    for (int e = 0; e < nx; e++)
        for (int b = 0; b < 2; b++) {
            cf[b][0] += x[e].J[b][0] * xe[e];
            cf[b][1] += x[e].J[b][1] * xe[e];
            cf[b][2] += x[e].J[b][5] * xe[e];
        }
    double pose_p[2][3], pose_q[2][4];
    for (int b = 0; b < 2; b++) {
        const dReal *fo = a->ode[b].force, *tq = a->ode[b].torque;
        const dReal *q0 = a->ode[b].quat;
        dReal *wp = (dReal *)a->ode[b].pos, *wl = (dReal *)a->ode[b].lvel;
        dReal *wa = (dReal *)a->ode[b].avel, *wf = (dReal *)a->ode[b].force;
        dReal *wt = (dReal *)a->ode[b].torque;
        double k = h * a->inv_mass_kg[b];
        double lx = wl[0] + (cf[b][0] + fo[0]) * k, ly = wl[1] + (cf[b][1] + fo[1]) * k;
        double w[3] = {0.0, 0.0, wa[2] + c[b] * ((cf[b][2] + tq[2]) * h)};
        pose_p[b][0] = wp[0] + h * lx;
        pose_p[b][1] = wp[1] + h * ly;
        pose_p[b][2] = wp[2];
        wl[0] = lx;
        wl[1] = ly;
        wa[2] = w[2];
        for (int i = 0; i < 3; i++)
            wf[i] = wt[i] = 0;
        dQuaternion dq;
        dq_from_w(dq, w, q0);
        for (int i = 0; i < 4; i++)
            pose_q[b][i] = q0[i] + h * dq[i];
    }
    set_poses(a, (const double(*)[3])pose_p, (const double(*)[4])pose_q);
    return 0;
}

void sim_arm_step(sim_arm_t *a, const double tau_nm[DR_N_JOINTS])
{
    const sim_plant_t *p = a->plant;
    for (int j = 0; j < DR_N_JOINTS; j++) {
        double qd = a->qd_radps[j];
        double t = tau_nm[j] - p->viscous_nmsprad[j] * qd -
                   p->coulomb_nm[j] * tanh(qd / p->coulomb_vel_radps);
        a->applied_nm[j] = t;
        /* dJointAddHingeTorque: R0 axis1 t onto node 0, its negative onto node 1 */
        int b0 = j == 0 ? 0 : 1;
        double ax[3] = {a->axis_w[j][0] * t, a->axis_w[j][1] * t, a->axis_w[j][2] * t};
        dBodyAddTorque(a->body[b0], ax[0], ax[1], ax[2]);
        if (j == 1)
            dBodyAddTorque(a->body[0], -ax[0], -ax[1], -ax[2]);
    }
    torso_contacts(a);
    g_steps_total++;
    int own = 0;
    if (!a->ode_step_only) {
        xrow_t x[XROWS_MAX];
        int nx = extra_rows(a, 1.0 / p->dt_s, x);
        int plane = nx >= 0 && in_plane(a);
        for (int e = 0; e < nx && plane; e++)
            plane = xrow_in_plane(&x[e]);
        if (plane)
            own = planar_step(a, p->dt_s, x, nx) == 0;
        else
            own = nx >= 0 && own_step(a, p->dt_s, x, nx) == 0;
        a->planar_steps += plane && own;
        if (own)
            a->lcp_steps += nx > 0;
        else
            a->lcp_fallbacks++;
    }
    if (own) {
        a->own_steps++;
    } else {
        make_contact_joints(a);
        dWorldStep(a->world, p->dt_s);
        dJointGroupEmpty(a->contacts);
        a->ode_steps++;
    }
    read_joints(a);
}

void sim_arm_q(const sim_arm_t *a, double q_rad[DR_N_JOINTS])
{
    for (int j = 0; j < DR_N_JOINTS; j++)
        q_rad[j] = a->q_rad[j];
}

void sim_arm_qd(const sim_arm_t *a, double qd_radps[DR_N_JOINTS])
{
    for (int j = 0; j < DR_N_JOINTS; j++)
        qd_radps[j] = a->qd_radps[j];
}

void sim_arm_hand_mm(const sim_arm_t *a, double xy_mm[DR_N_PLANE])
{
    double h[3];
    body_point(h, a, 1, a->plant->link_mm[1] * MM - a->com_m[1], 0);
    xy_mm[0] = h[0] / MM;
    xy_mm[1] = h[1] / MM;
}

double sim_arm_kinetic_j(const sim_arm_t *a)
{
    double e = 0;
    for (int j = 0; j < DR_N_JOINTS; j++) {
        dMass m;
        dBodyGetMass(a->body[j], &m);
        const dReal *v = dBodyGetLinearVel(a->body[j]);
        const dReal *w = dBodyGetAngularVel(a->body[j]);
        e += 0.5 * m.mass * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        e += 0.5 * m.I[10] * w[2] * w[2] + 0.5 * m.I[0] * w[0] * w[0] + 0.5 * m.I[5] * w[1] * w[1];
    }
    return e;
}

int sim_arm_hand_on_target(const sim_arm_t *a, const double xy_mm[DR_N_PLANE], double size_mm)
{
    const sim_plant_t *p = a->plant;
    sim_shape_t box = {0}, disc = {0};
    box.kind = SIM_SHAPE_BOX;
    box.c[0] = xy_mm[0] * MM;
    box.c[1] = xy_mm[1] * MM;
    box.c[2] = 0.5 * p->target_height_mm * MM;
    box.e[0] = box.e[1] = 0.5 * size_mm * MM;
    box.e[2] = 0.5 * p->target_height_mm * MM;
    disc.kind = SIM_SHAPE_CYLINDER;
    double h[DR_N_PLANE];
    sim_arm_hand_mm(a, h);
    disc.c[0] = h[0] * MM;
    disc.c[1] = h[1] * MM;
    disc.c[2] = 0.5 * p->marker_height_mm * MM;
    disc.r = p->marker_radius_mm * MM;
    disc.h = 0.5 * p->marker_height_mm * MM;
    ccd_t c;
    sim_shape_ccd(&c);
    return ccdGJKIntersect(&box, &disc, &c) ? 1 : 0;
}
