/* plant.c: plant file parser, defaults, kinematics of the arm and of the head. */
#include "sim/plant.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#define PI_ 3.14159265358979323846

typedef enum { K_DBL, K_INT } kind_t;

typedef struct {
    const char *name;  /* section.key */
    kind_t kind;
    int n;             /* number of values */
    size_t off;        /* offset in sim_plant_t */
    double lo, hi;     /* accepted range of every value */
    const char *def;   /* default, as the file writes it */
    const char *doc;   /* meaning and unit */
} key_t_;

#define OFF(f) offsetof(sim_plant_t, f)
static const key_t_ KEYS[] = {
    {"arm.link_mm", K_DBL, 2, OFF(link_mm), 10, 2000, "300, 300", "upper arm, forearm length (mm)"},
    {"arm.mass_kg", K_DBL, 2, OFF(mass_kg), 0.01, 100, "1.0, 0.8", "link masses (kg)"},
    {"arm.inertia_kgm2", K_DBL, 2, OFF(inertia_kgm2), 1e-6, 100, "0.0075, 0.006",
     "link inertia about its centre of mass, vertical axis (kg m^2)"},
    {"arm.com_frac", K_DBL, 2, OFF(com_frac), 0, 1, "0.5, 0.5",
     "centre of mass along each link (0 joint, 1 tip)"},
    {"arm.hand_kg", K_DBL, 1, OFF(hand_kg), 0, 100, "0.2", "point mass at the hand (kg)"},
    {"arm.elbow_dir", K_INT, 1, OFF(elbow_dir), -1, 1, "1",
     "+1: elbow angle counter-clockwise (firmware/field.h), -1: clockwise"},
    {"arm.viscous_nmsprad", K_DBL, 2, OFF(viscous_nmsprad), 0, 100, "0.8, 0.5",
     "joint viscous friction (N m s/rad)"},
    {"arm.coulomb_nm", K_DBL, 2, OFF(coulomb_nm), 0, 100, "0.08, 0.05",
     "joint Coulomb friction (N m)"},
    {"arm.coulomb_vel_radps", K_DBL, 1, OFF(coulomb_vel_radps), 1e-4, 10, "0.02",
     "Coulomb friction is tau_c tanh(qd / this) (rad/s)"},
    {"arm.q_min_rad", K_DBL, 2, OFF(q_min_rad), -6.3, 6.3, "-1.6, 0.9",
     "lower joint stops (rad), just outside the actuators' resting positions"},
    {"arm.q_max_rad", K_DBL, 2, OFF(q_max_rad), -6.3, 6.3, "0.7, 2.9", "upper joint stops (rad)"},
    {"arm.q_rest_rad", K_DBL, 2, OFF(q_rest_rad), -6.3, 6.3, "-1.231, 2.462",
     "posture at start (rad): hand near (200, 0) mm"},
    {"arm.link_radius_mm", K_DBL, 1, OFF(link_radius_mm), 1, 200, "20",
     "radius of the grey capsules of the links (mm)"},
    {"arm.link_z_mm", K_DBL, 1, OFF(link_z_mm), 0, 1000, "40", "height of the links' axis (mm)"},
    {"arm.marker_radius_mm", K_DBL, 1, OFF(marker_radius_mm), 1, 200, "25",
     "radius of the red disc on the hand (mm)"},
    {"arm.marker_height_mm", K_DBL, 1, OFF(marker_height_mm), 0.1, 500, "3",
     "top of the red disc over the table (mm)"},
    {"body.min_mm", K_DBL, 2, OFF(body_min_mm), -5000, 5000, "-250, -50",
     "torso box corner (x, y) (mm), behind the shoulder"},
    {"body.max_mm", K_DBL, 2, OFF(body_max_mm), -5000, 5000, "-30, 350",
     "torso box opposite corner (x, y) (mm)"},
    {"body.height_mm", K_DBL, 1, OFF(body_height_mm), 1, 5000, "150",
     "torso box height (mm); keep it under the head's line of sight"},
    {"drivers.torque_limit_nm", K_DBL, 2, OFF(torque_limit_nm), 0, 1000, "4, 3",
     "per-axis torque limit of the virtual drivers (N m)"},
    {"drivers.encoder_rate_hz", K_DBL, 1, OFF(encoder_rate_hz), 1, 100000, "1000",
     "Get_Encoder_Estimates frames per second"},
    {"drivers.heartbeat_rate_hz", K_DBL, 1, OFF(heartbeat_rate_hz), 0.1, 10000, "10",
     "heartbeat frames per second"},
    {"drivers.watchdog_ms", K_DBL, 1, OFF(watchdog_ms), 0, 60000, "100",
     "no Set_Input_Torque for this long: WATCHDOG_TIMER_EXPIRED, IDLE (0: off)"},
    {"drivers.encoder_cpr", K_DBL, 1, OFF(encoder_cpr), 0, 1e9, "16384",
     "encoder counts per joint turn (0: no quantisation)"},
    {"drivers.node_id", K_INT, 2, OFF(node_id), 0, 63, "0, 1", "CAN node ids: shoulder, elbow"},
    {"head.position_mm", K_DBL, 3, OFF(head_mm), -5000, 5000, "0, 0, 400",
     "pan/tilt centre relative to the shoulder (mm), unknown to the firmware"},
    {"head.pan_range_rad", K_DBL, 2, OFF(pan_range_rad), -3.2, 3.2, "-1.2, 1.2",
     "pan joint limits (rad, counter-clockwise from +x)"},
    {"head.tilt_range_rad", K_DBL, 2, OFF(tilt_range_rad), -1.57, 1.57, "-1.4, -0.3",
     "tilt joint limits (rad, negative looks down)"},
    {"head.rest_rad", K_DBL, 2, OFF(head_rest_rad), -3.2, 3.2, "0.5, -0.9",
     "pan, tilt at start and while searching for a blob (rad)"},
    {"head.tau_s", K_DBL, 1, OFF(head_tau_s), 1e-3, 10, "0.03",
     "time constant of the head's antagonist actuators (s)"},
    {"head.gaze_gain", K_DBL, 1, OFF(gaze_gain), 0.01, 1, "0.5",
     "share of the image error the activations correct per camera frame"},
    {"head.fix_error_deg", K_DBL, 1, OFF(fix_error_deg), 0.01, 20, "0.4",
     "image error under which the head fixates (deg)"},
    {"head.fix_speed_degps", K_DBL, 1, OFF(fix_speed_degps), 0.01, 1000, "5",
     "head speed under which the head fixates (deg/s)"},
    {"head.search_step_deg", K_DBL, 1, OFF(search_step_deg), 1, 90, "20",
     "spacing of the postures the head visits while the blob is not in view (deg)"},
    {"head.search_dwell", K_INT, 1, OFF(search_dwell), 1, 1000, "4",
     "camera frames spent at each search posture"},
    {"head.seek_timeout_s", K_DBL, 1, OFF(seek_timeout_s), 0.05, 100, "4",
     "a gaze request that has not fixated by then is dropped (s)"},
    {"head.track_rate_hz", K_DBL, 1, OFF(track_rate_hz), 0.1, 100, "5",
     "TARGET fixations per second while tracking a moving target"},
    {"head.angle_noise_deg", K_DBL, 1, OFF(angle_noise_deg), 0, 10, "0",
     "extra s.d. on published head angles (deg); the retina's own is always there"},
    {"head.gaze_map", K_INT, 1, OFF(gaze_map), 0, 1, "0",
     "image-to-motor gaze map: 0 tuned beforehand (paper section 3), 1 learned from saccades"},
    {"head.servo_gain", K_DBL, 2, OFF(servo_gain), 0.1, 10, "1, 1",
     "joint motion per commanded motion, pan and tilt, about the range's middle (1: calibrated)"},
    {"head.axis_sign", K_INT, 2, OFF(axis_sign), -1, 1, "1, 1",
     "pan and tilt: +1, or -1 for an axis that turns the other way than commanded"},
    {"camera.rate_hz", K_DBL, 1, OFF(camera_rate_hz), 1, 1000, "50",
     "camera frames per second while a gaze is active"},
    {"camera.fov_deg", K_DBL, 1, OFF(fov_deg), 1, 170, "110", "full field of view (deg)"},
    {"camera.fovea_deg", K_DBL, 1, OFF(fovea_deg), 0.01, 90, "2", "fovea diameter (deg)"},
    {"camera.rings", K_INT, 1, OFF(rings), 2, 1024, "64", "rings of receptors, fovea included"},
    {"camera.fovea_rings", K_INT, 1, OFF(fovea_rings), 1, 1023, "6",
     "linearly spaced rings inside the fovea; the rest are log-polar"},
    {"camera.sectors", K_INT, 1, OFF(sectors), 3, 1024, "32", "receptors per ring"},
    {"camera.pixel_noise", K_DBL, 1, OFF(pixel_noise), 0, 1, "0.05",
     "s.d. of the noise on each colour channel (colours in [0, 1])"},
    {"camera.min_blob", K_DBL, 1, OFF(min_blob), 1, 10000, "3",
     "receptors a colour blob needs to count as seen"},
    {"camera.roll_deg", K_DBL, 1, OFF(roll_deg), -180, 180, "0",
     "camera rolled about its optical axis (deg, counter-clockwise seen from behind)"},
    {"target.size_mm", K_DBL, 1, OFF(target_mm), 1, 1000, "50",
     "side of the green target square (paper: 5 x 5 cm)"},
    {"target.height_mm", K_DBL, 1, OFF(target_height_mm), 0.1, 500, "2",
     "top of the target over the table (mm)"},
    {"target.eval1_mm", K_DBL, 2, OFF(eval_mm[0]), -5000, 5000, "350, 100",
     "calibrated evaluation target 1 (mm, section 3.4)"},
    {"target.eval2_mm", K_DBL, 2, OFF(eval_mm[1]), -5000, 5000, "260, 210",
     "calibrated evaluation target 2 (mm)"},
    {"target.eval3_mm", K_DBL, 2, OFF(eval_mm[2]), -5000, 5000, "200, 330",
     "calibrated evaluation target 3 (mm)"},
    {"target.track_from_mm", K_DBL, 2, OFF(track_from_mm), -5000, 5000, "350, 100",
     "tracking: start of the target's path (mm, Fig. 13)"},
    {"target.track_to_mm", K_DBL, 2, OFF(track_to_mm), -5000, 5000, "200, 330",
     "tracking: end of the path (mm)"},
    {"target.track_speed_mmps", K_DBL, 1, OFF(track_speed_mmps), 0.1, 10000, "80",
     "tracking: target speed (mm/s)"},
    {"target.train_r_mm", K_DBL, 2, OFF(train_r_mm), 0, 5000, "180, 480",
     "training targets: distance from the shoulder (mm)"},
    {"target.train_angle_rad", K_DBL, 2, OFF(train_angle_rad), -3.2, 3.2, "-0.2, 1.3",
     "training targets: direction from +x (rad)"},
    {"target.train_margin_rad", K_DBL, 1, OFF(train_margin_rad), 0, 1, "0.15",
     "training targets: their IK must clear the joint stops by this (rad)"},
    {"sim.dt_s", K_DBL, 1, OFF(dt_s), 1e-5, 0.01, "0.001", "physics step (s): 1 kHz"},
    {"sim.truth_rate_hz", K_DBL, 1, OFF(truth_rate_hz), 0, 100000, "100",
     "ground-truth CSV rows per second (0: reach records only)"},
    {"sim.torque_noise_nm", K_DBL, 1, OFF(torque_noise_nm), 0, 100, "0",
     "s.d. of noise added to the applied joint torques (N m)"},
};
#define N_KEYS (sizeof KEYS / sizeof KEYS[0])

void sim_errf(char *err, size_t n, const char *fmt, ...)
{
    if (!err || n == 0)
        return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, n, fmt, ap);
    va_end(ap);
}

static char *trim(char *s)
{
    while (*s == ' ' || *s == '\t' || *s == '\r' || *s == '\n')
        s++;
    size_t n = strlen(s);
    while (n > 0 && (s[n - 1] == ' ' || s[n - 1] == '\t' || s[n - 1] == '\r' || s[n - 1] == '\n'))
        s[--n] = '\0';
    return s;
}

/* Parse "v1, v2, ..." into key k of *p. 0 or -1 with a message. */
static int set_value(sim_plant_t *p, const key_t_ *k, const char *val, const char *where,
                     char *err, size_t errlen)
{
    double v[4];
    int n = 0;
    const char *s = val;
    if (*s == '\0') {
        sim_errf(err, errlen, "%s: key '%s' has no value (expected %d number%s)", where, k->name,
             k->n, k->n > 1 ? "s" : "");
        return -1;
    }
    for (;;) {
        while (*s == ' ' || *s == '\t')
            s++;
        char *end = NULL;
        errno = 0;
        double x = strtod(s, &end);
        if (end == s || errno == ERANGE || !isfinite(x)) {
            sim_errf(err, errlen, "%s: key '%s': '%s' is not a number", where, k->name, val);
            return -1;
        }
        if (n >= k->n) {
            sim_errf(err, errlen, "%s: key '%s': too many values in '%s' (expected %d)", where,
                 k->name, val, k->n);
            return -1;
        }
        if (k->kind == K_INT && x != floor(x)) {
            sim_errf(err, errlen, "%s: key '%s': '%s' must be an integer", where, k->name, val);
            return -1;
        }
        if (x < k->lo || x > k->hi) {
            sim_errf(err, errlen, "%s: key '%s': %g is out of range [%g, %g]", where, k->name, x,
                 k->lo, k->hi);
            return -1;
        }
        v[n++] = x;
        s = end;
        while (*s == ' ' || *s == '\t')
            s++;
        if (*s == '\0')
            break;
        if (*s != ',') {
            sim_errf(err, errlen, "%s: key '%s': unexpected '%s' in '%s'", where, k->name, s, val);
            return -1;
        }
        s++;
    }
    if (n != k->n) {
        sim_errf(err, errlen, "%s: key '%s': %d value%s given, expected %d", where, k->name, n,
             n > 1 ? "s" : "", k->n);
        return -1;
    }
    unsigned char *base = (unsigned char *)p + k->off;
    for (int i = 0; i < n; i++) {
        if (k->kind == K_DBL)
            ((double *)(void *)base)[i] = v[i];
        else
            ((int *)(void *)base)[i] = (int)v[i];
    }
    return 0;
}

void sim_plant_default(sim_plant_t *p)
{
    memset(p, 0, sizeof *p);
    for (size_t i = 0; i < N_KEYS; i++) {
        int rc = set_value(p, &KEYS[i], KEYS[i].def, "default", NULL, 0);
        (void)rc;
    }
}

int sim_plant_check(const sim_plant_t *p, char *err, size_t errlen)
{
    for (int j = 0; j < DR_N_JOINTS; j++) {
        if (!(p->q_min_rad[j] < p->q_max_rad[j])) {
            sim_errf(err, errlen, "key 'arm.q_min_rad': joint %d lower stop %g is not below "
                 "arm.q_max_rad %g", j, p->q_min_rad[j], p->q_max_rad[j]);
            return -1;
        }
        if (p->q_rest_rad[j] < p->q_min_rad[j] || p->q_rest_rad[j] > p->q_max_rad[j]) {
            sim_errf(err, errlen, "key 'arm.q_rest_rad': joint %d rest %g is outside the stops "
                 "[%g, %g]", j, p->q_rest_rad[j], p->q_min_rad[j], p->q_max_rad[j]);
            return -1;
        }
        if (!(p->body_min_mm[j] < p->body_max_mm[j])) {
            sim_errf(err, errlen, "key 'body.min_mm': must be below body.max_mm");
            return -1;
        }
    }
    if (p->elbow_dir != 1 && p->elbow_dir != -1) {
        sim_errf(err, errlen, "key 'arm.elbow_dir': must be +1 or -1, not %d", p->elbow_dir);
        return -1;
    }
    if (!(p->pan_range_rad[0] < p->pan_range_rad[1])) {
        sim_errf(err, errlen, "key 'head.pan_range_rad': empty range");
        return -1;
    }
    if (!(p->tilt_range_rad[0] < p->tilt_range_rad[1]) || p->tilt_range_rad[1] >= 0) {
        sim_errf(err, errlen, "key 'head.tilt_range_rad': must be a non-empty range below 0 "
             "(the head looks down at the table)");
        return -1;
    }
    if (p->head_rest_rad[0] < p->pan_range_rad[0] || p->head_rest_rad[0] > p->pan_range_rad[1] ||
        p->head_rest_rad[1] < p->tilt_range_rad[0] || p->head_rest_rad[1] > p->tilt_range_rad[1]) {
        sim_errf(err, errlen,
                 "key 'head.rest_rad': outside head.pan_range_rad/head.tilt_range_rad");
        return -1;
    }
    for (int ax = 0; ax < DR_N_HEAD_AXES; ax++)
        if (p->axis_sign[ax] != 1 && p->axis_sign[ax] != -1) {
            sim_errf(err, errlen, "key 'head.axis_sign': each value must be 1 or -1");
            return -1;
        }
    if (p->head_mm[2] <= p->link_z_mm + p->link_radius_mm) {
        sim_errf(err, errlen, "key 'head.position_mm': the head must be above the arm");
        return -1;
    }
    if (p->fovea_rings >= p->rings) {
        sim_errf(err, errlen,
                 "key 'camera.fovea_rings': must be below camera.rings (%d)", p->rings);
        return -1;
    }
    if (p->fovea_deg >= p->fov_deg) {
        sim_errf(err, errlen, "key 'camera.fovea_deg': must be below camera.fov_deg");
        return -1;
    }
    if ((long)p->rings * p->sectors > 4096) {
        sim_errf(err, errlen, "key 'camera.rings': rings x sectors must be at most 4096");
        return -1;
    }
    if (!(p->train_r_mm[0] < p->train_r_mm[1])) {
        sim_errf(err, errlen, "key 'target.train_r_mm': empty range");
        return -1;
    }
    if (!(p->train_angle_rad[0] < p->train_angle_rad[1])) {
        sim_errf(err, errlen, "key 'target.train_angle_rad': empty range");
        return -1;
    }
    /* explicit friction must stay stable at this step: (b + tau_c / v) dt / I < 1 */
    double i_min = p->inertia_kgm2[1];
    double c = p->viscous_nmsprad[0] + p->coulomb_nm[0] / p->coulomb_vel_radps;
    double c1 = p->viscous_nmsprad[1] + p->coulomb_nm[1] / p->coulomb_vel_radps;
    if (c1 > c)
        c = c1;
    if (c * p->dt_s / i_min > 1.0) {
        sim_errf(err, errlen,
                 "key 'arm.coulomb_vel_radps': friction slope %g N m s/rad is too stiff "
             "for sim.dt_s %g and inertia %g kg m^2 (raise it or lower the step)", c, p->dt_s,
             i_min);
        return -1;
    }
    return 0;
}

int sim_plant_parse(const char *text, const char *name, unsigned flags, sim_plant_t *out,
                    char *err, size_t errlen)
{
    sim_plant_t p;
    sim_plant_default(&p);
    unsigned char seen[N_KEYS];
    memset(seen, 0, sizeof seen);
    char section[64] = "";
    int lineno = 0;
    const char *s = text;
    while (*s) {
        const char *e = strchr(s, '\n');
        size_t n = e ? (size_t)(e - s) : strlen(s);
        char buf[512];
        lineno++;
        char where[320];
        snprintf(where, sizeof where, "%s:%d", name, lineno);
        if (n >= sizeof buf) {
            sim_errf(err, errlen, "%s: line too long", where);
            return -1;
        }
        memcpy(buf, s, n);
        buf[n] = '\0';
        s = e ? e + 1 : s + n;
        char *c = strpbrk(buf, "#;");
        if (c)
            *c = '\0';
        char *l = trim(buf);
        if (*l == '\0')
            continue;
        if (*l == '[') {
            char *r = strchr(l, ']');
            if (!r || r[1] != '\0' || r == l + 1 || (size_t)(r - l) >= sizeof section) {
                sim_errf(err, errlen, "%s: bad section header '%s'", where, l);
                return -1;
            }
            *r = '\0';
            snprintf(section, sizeof section, "%s", trim(l + 1));
            continue;
        }
        char *eq = strchr(l, '=');
        if (!eq) {
            sim_errf(err, errlen, "%s: expected 'key = value', got '%s'", where, l);
            return -1;
        }
        *eq = '\0';
        char *key = trim(l);
        char *val = trim(eq + 1);
        char full[192];
        if (section[0])
            snprintf(full, sizeof full, "%s.%s", section, key);
        else
            snprintf(full, sizeof full, "%s", key);
        size_t k;
        for (k = 0; k < N_KEYS; k++)
            if (strcmp(KEYS[k].name, full) == 0)
                break;
        if (k == N_KEYS) {
            sim_errf(err, errlen, "%s: unknown key '%s'", where, full);
            return -1;
        }
        if (seen[k]) {
            sim_errf(err, errlen, "%s: key '%s' given twice", where, full);
            return -1;
        }
        seen[k] = 1;
        if (set_value(&p, &KEYS[k], val, where, err, errlen) != 0)
            return -1;
    }
    if (flags & SIM_PLANT_REQUIRE_ALL) {
        for (size_t k = 0; k < N_KEYS; k++) {
            if (!seen[k]) {
                sim_errf(err, errlen, "%s: missing key '%s'", name, KEYS[k].name);
                return -1;
            }
        }
    }
    char cerr[256];
    if (sim_plant_check(&p, cerr, sizeof cerr) != 0) {
        sim_errf(err, errlen, "%s: %s", name, cerr);
        return -1;
    }
    *out = p;
    return 0;
}

int sim_plant_load_ex(const char *path, unsigned flags, sim_plant_t *out, char *err,
                      size_t errlen)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        sim_errf(err, errlen, "%s: cannot open plant file: %s", path, strerror(errno));
        return -1;
    }
    static char text[1 << 17];
    size_t n = fread(text, 1, sizeof text - 1, f);
    int toolong = !feof(f);
    fclose(f);
    if (toolong) {
        sim_errf(err, errlen, "%s: plant file larger than %zu bytes", path, sizeof text - 1);
        return -1;
    }
    text[n] = '\0';
    if (strlen(text) != n) {
        sim_errf(err, errlen, "%s: plant file contains a NUL byte", path);
        return -1;
    }
    return sim_plant_parse(text, path, flags, out, err, errlen);
}

int sim_plant_load(const char *path, sim_plant_t *out, char *err, size_t errlen)
{
    return sim_plant_load_ex(path, 0, out, err, errlen);
}

void sim_plant_doc(FILE *f)
{
    for (size_t i = 0; i < N_KEYS; i++)
        fprintf(f, "  %-26s = %-16s %s [%g, %g]\n", KEYS[i].name, KEYS[i].def, KEYS[i].doc,
                KEYS[i].lo, KEYS[i].hi);
}

void sim_plant_write_ini(FILE *f)
{
    fprintf(f, "# devreach plant file (sim/plant.h). Every key is listed with its default;\n"
               "# a key left out keeps its default. Frame: mm, shoulder at the origin, x forward,\n"
               "# y to the side, z up; angles in rad, counter-clockwise from above (see arm.elbow_dir).\n"
               "# Accepted range of each value in brackets.\n");
    char sec[32] = "";
    for (size_t i = 0; i < N_KEYS; i++) {
        const char *dot = strchr(KEYS[i].name, '.');
        size_t n = (size_t)(dot - KEYS[i].name);
        if (strlen(sec) != n || strncmp(sec, KEYS[i].name, n) != 0) {
            memcpy(sec, KEYS[i].name, n);
            sec[n] = '\0';
            fprintf(f, "\n[%s]\n", sec);
        }
        fprintf(f, "# %s [%g, %g]\n%s = %s\n", KEYS[i].doc, KEYS[i].lo, KEYS[i].hi, dot + 1,
                KEYS[i].def);
    }
}

void sim_plant_fk(double hand_mm[DR_N_PLANE], double elbow_mm[DR_N_PLANE], const sim_plant_t *p,
                  const double q_rad[DR_N_JOINTS])
{
    double a1 = q_rad[0];
    double a2 = q_rad[0] + p->elbow_dir * q_rad[1];
    double ex = p->link_mm[0] * cos(a1), ey = p->link_mm[0] * sin(a1);
    if (elbow_mm) {
        elbow_mm[0] = ex;
        elbow_mm[1] = ey;
    }
    hand_mm[0] = ex + p->link_mm[1] * cos(a2);
    hand_mm[1] = ey + p->link_mm[1] * sin(a2);
}

int sim_plant_ik(double q_rad[DR_N_JOINTS],
                 const sim_plant_t *p, const double xy_mm[DR_N_PLANE], double margin_rad)
{
    double l1 = p->link_mm[0], l2 = p->link_mm[1];
    double r2 = xy_mm[0] * xy_mm[0] + xy_mm[1] * xy_mm[1];
    double c2 = (r2 - l1 * l1 - l2 * l2) / (2 * l1 * l2);
    if (c2 < -1 || c2 > 1)
        return -1;
    /* elbow magnitude; its sign: the one whose joint value is inside the elbow range */
    double m = acos(c2);
    double best = 1e9;
    int ok = -1;
    for (int sgn = -1; sgn <= 1; sgn += 2) {
        double rel = sgn * m;   /* forearm angle minus upper-arm angle */
        double q1 = rel * p->elbow_dir;
        double q0 = atan2(xy_mm[1], xy_mm[0]) - atan2(l2 * sin(rel), l1 + l2 * cos(rel));
        while (q0 > PI_)
            q0 -= 2 * PI_;
        while (q0 < -PI_)
            q0 += 2 * PI_;
        double qq[2] = {q0, q1};
        double viol = 0;
        for (int j = 0; j < DR_N_JOINTS; j++) {
            double lo = p->q_min_rad[j] + margin_rad, hi = p->q_max_rad[j] - margin_rad;
            if (qq[j] < lo)
                viol += lo - qq[j];
            if (qq[j] > hi)
                viol += qq[j] - hi;
        }
        if (viol < best) {
            best = viol;
            q_rad[0] = q0;
            q_rad[1] = q1;
            ok = viol == 0 ? 0 : -1;
        }
    }
    return ok;
}

int sim_head_point(double xy_mm[DR_N_PLANE], const sim_plant_t *p, double pan_rad, double tilt_rad,
                   double z_mm)
{
    double dz = sin(tilt_rad);
    double h = p->head_mm[2] - z_mm;
    if (dz >= -1e-9 || h <= 0)
        return -1;
    double t = h / -dz;
    xy_mm[0] = p->head_mm[0] + t * cos(tilt_rad) * cos(pan_rad);
    xy_mm[1] = p->head_mm[1] + t * cos(tilt_rad) * sin(pan_rad);
    return 0;
}

void sim_head_angles(double *pan_rad, double *tilt_rad, const sim_plant_t *p,
                     const double xyz_mm[3])
{
    double dx = xyz_mm[0] - p->head_mm[0], dy = xyz_mm[1] - p->head_mm[1];
    double dz = xyz_mm[2] - p->head_mm[2];
    *pan_rad = atan2(dy, dx);
    *tilt_rad = atan2(dz, sqrt(dx * dx + dy * dy));
}
