/* test_plant.c: sim/plant.c: defaults, the plant file, errors naming the key, kinematics. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "firmware/field.h"
#include "common/fixed_host.h"
#include "sim/plant.h"
#include "tests/testlib.h"

/* The firmware's actuator resting positions (firmware/field.h), rad: the ends of the joint
 * ranges the firmware's field can reach. The plant's stops must enclose them. */
#define Q16_TO_D(x) dr_q16_to_double(x)

static int parse(const char *text, unsigned flags, char *err, size_t n)
{
    sim_plant_t p;
    return sim_plant_parse(text, "t.ini", flags, &p, err, n);
}

static sim_plant_t d;                 /* the built-in defaults */
static const char *g_default_ini;      /* sim/plants/default.ini (argv[1]), or NULL */
static const double pts[4][2] = {{350, 100}, {200, 330}, {260, 210}, {200, 0}};

/* the shipped default.ini has every key and equals the built-in defaults */
static void shipped_default_ini(void)
{
    sim_plant_t f;
    char err[512];
    if (g_default_ini) {
        int rc = sim_plant_load_ex(g_default_ini, SIM_PLANT_REQUIRE_ALL, &f, err, sizeof err);
        if (rc != 0)
            printf("%s\n", err);
        CHECK_EQ(rc, 0);
        CHECK(memcmp(&d, &f, sizeof d) == 0);
    }
}

/* a value overrides its default, others keep theirs */
static void value_overrides_default(void)
{
    sim_plant_t f;
    char err[512];
    CHECK_EQ(sim_plant_parse("[arm]\nlink_mm = 310, 290 # comment\n", "t.ini", 0, &f, err,
                             sizeof err), 0);
    CHECK_NEAR(f.link_mm[0], 310, 0);
    CHECK_NEAR(f.link_mm[1], 290, 0);
    CHECK_NEAR(f.mass_kg[0], d.mass_kg[0], 0);
}

/* errors name the key and the line */
static void errors_name_key_and_line(void)
{
    sim_plant_t f;
    char err[512];
    CHECK_EQ(parse("[arm]\n\nlink_mmm = 1, 2\n", 0, err, sizeof err), -1);
    CHECK(strstr(err, "arm.link_mmm") && strstr(err, "t.ini:3") && strstr(err, "unknown"));
    CHECK_EQ(parse("[arm]\nlink_mm = 300\n", 0, err, sizeof err), -1);
    CHECK(strstr(err, "arm.link_mm") && strstr(err, "expected 2"));
    CHECK_EQ(parse("[arm]\nlink_mm = 300, abc\n", 0, err, sizeof err), -1);
    CHECK(strstr(err, "arm.link_mm") && strstr(err, "not a number"));
    CHECK_EQ(parse("[camera]\nrings =\n", 0, err, sizeof err), -1);
    CHECK(strstr(err, "camera.rings") && strstr(err, "no value"));
    CHECK_EQ(parse("[camera]\nrings = 2.5\n", 0, err, sizeof err), -1);
    CHECK(strstr(err, "camera.rings") && strstr(err, "integer"));
    CHECK_EQ(parse("[arm]\nmass_kg = -1, 1\n", 0, err, sizeof err), -1);
    CHECK(strstr(err, "arm.mass_kg") && strstr(err, "out of range"));
    CHECK_EQ(parse("[arm]\nmass_kg = nan, 1\n", 0, err, sizeof err), -1);
    CHECK(strstr(err, "arm.mass_kg"));
    CHECK_EQ(parse("[arm]\nhand_kg = 1\nhand_kg = 2\n", 0, err, sizeof err), -1);
    CHECK(strstr(err, "twice"));
    CHECK_EQ(parse("[arm\nhand_kg = 1\n", 0, err, sizeof err), -1);
    CHECK(strstr(err, "section"));
    CHECK_EQ(parse("[arm]\nhand_kg 1\n", 0, err, sizeof err), -1);
    CHECK(strstr(err, "key = value"));
    CHECK_EQ(parse("[arm]\nq_rest_rad = 3, 1\n", 0, err, sizeof err), -1);
    CHECK(strstr(err, "arm.q_rest_rad"));
    CHECK_EQ(parse("[head]\ntilt_range_rad = -1, 0.2\n", 0, err, sizeof err), -1);
    CHECK(strstr(err, "head.tilt_range_rad"));
    CHECK_EQ(parse("[arm]\nhand_kg = 1\n", SIM_PLANT_REQUIRE_ALL, err, sizeof err), -1);
    CHECK(strstr(err, "missing key 'arm.link_mm'"));
    CHECK_EQ(sim_plant_load("/nonexistent/x.ini", &f, err, sizeof err), -1);
    CHECK(strstr(err, "/nonexistent/x.ini") && strstr(err, "cannot open"));
}

/* the written default file parses back to the defaults */
static void written_default_parses_back(void)
{
    sim_plant_t f;
    char err[512];
    {
        static char buf[1 << 16];
        FILE *m = tmpfile();
        CHECK(m != NULL);
        if (m) {
            sim_plant_write_ini(m);
            rewind(m);
            size_t n = fread(buf, 1, sizeof buf - 1, m);
            buf[n] = '\0';
            fclose(m);
            CHECK_EQ(sim_plant_parse(buf, "written", SIM_PLANT_REQUIRE_ALL, &f, err, sizeof err),
                     0);
            CHECK(memcmp(&d, &f, sizeof d) == 0);
        }
    }
}

/* kinematics: rest near (200, 0); the paper's targets reachable; IK inverts FK */
static void kinematics(void)
{
    double h[2], q[2];
    sim_plant_fk(h, NULL, &d, d.q_rest_rad);
    CHECK_NEAR(h[0], 200, 10);
    CHECK_NEAR(h[1], 0, 10);
    for (int i = 0; i < 4; i++) {
        CHECK_EQ(sim_plant_ik(q, &d, pts[i], 0.0), 0);
        sim_plant_fk(h, NULL, &d, q);
        CHECK_NEAR(h[0], pts[i][0], 1e-9);
        CHECK_NEAR(h[1], pts[i][1], 1e-9);
        /* inside the firmware's actuator ranges */
        CHECK(q[0] > Q16_TO_D(DR_FIELD_Q0_SHOULDER_LO) && q[0] < Q16_TO_D(DR_FIELD_Q0_SHOULDER_HI));
        CHECK(q[1] > Q16_TO_D(DR_FIELD_Q0_ELBOW_LO) && q[1] < Q16_TO_D(DR_FIELD_Q0_ELBOW_HI));
    }
    /* the plant's stops enclose the firmware's actuator ranges */
    CHECK(d.q_min_rad[0] < Q16_TO_D(DR_FIELD_Q0_SHOULDER_LO));
    CHECK(d.q_max_rad[0] > Q16_TO_D(DR_FIELD_Q0_SHOULDER_HI));
    CHECK(d.q_min_rad[1] < Q16_TO_D(DR_FIELD_Q0_ELBOW_LO));
    CHECK(d.q_max_rad[1] > Q16_TO_D(DR_FIELD_Q0_ELBOW_HI));
    /* training targets lie inside the firmware's ranges too (stops shrunk by the margin) */
    CHECK(d.q_min_rad[0] + d.train_margin_rad >= Q16_TO_D(DR_FIELD_Q0_SHOULDER_LO));
    CHECK(d.q_max_rad[0] - d.train_margin_rad <= Q16_TO_D(DR_FIELD_Q0_SHOULDER_HI));
    CHECK(d.q_min_rad[1] + d.train_margin_rad >= Q16_TO_D(DR_FIELD_Q0_ELBOW_LO));
    CHECK(d.q_max_rad[1] - d.train_margin_rad <= Q16_TO_D(DR_FIELD_Q0_ELBOW_HI));
    const double far[2] = {700, 0};
    CHECK_EQ(sim_plant_ik(q, &d, far, 0.0), -1);
}

/* head: angles -> point on the plane -> angles, and the workspace inside the head ranges */
static void head_angles(void)
{
    for (int i = 0; i < 4; i++) {
        double pan, tilt, xy[2];
        double p3[3] = {pts[i][0], pts[i][1], 0};
        sim_head_angles(&pan, &tilt, &d, p3);
        CHECK(pan > d.pan_range_rad[0] + 0.1 && pan < d.pan_range_rad[1] - 0.1);
        CHECK(tilt > d.tilt_range_rad[0] + 0.1 && tilt < d.tilt_range_rad[1] - 0.1);
        CHECK_EQ(sim_head_point(xy, &d, pan, tilt, 0), 0);
        CHECK_NEAR(xy[0], pts[i][0], 1e-9);
        CHECK_NEAR(xy[1], pts[i][1], 1e-9);
    }
    double xy[2];
    CHECK_EQ(sim_head_point(xy, &d, 0, 0.1, 0), -1);
}

int main(int argc, char **argv)
{
    char err[512];
    sim_plant_default(&d);
    CHECK_EQ(sim_plant_check(&d, err, sizeof err), 0);
    g_default_ini = argc > 1 ? argv[1] : NULL;
    DR_RUN(shipped_default_ini);
    DR_RUN(value_overrides_default);
    DR_RUN(errors_name_key_and_line);
    DR_RUN(written_default_parses_back);
    DR_RUN(kinematics);
    DR_RUN(head_angles);
    return dr_test_end();
}
