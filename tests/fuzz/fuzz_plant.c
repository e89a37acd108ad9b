/* fuzz_plant.c: the plant-file parser of the simulator (sim/plant.c, sim_plant_parse) on
 * arbitrary text.
 *
 * Input: plant-file text (up to the first NUL, as a file read would be); an odd length parses
 * with SIM_PLANT_REQUIRE_ALL, an even one without (the text itself is never altered).
 * Properties:
 *   - the result is 0 or -1; -1 comes with a non-empty message, and *out is left untouched;
 *   - a plant that parses passes sim_plant_check, has finite positive lengths, masses and
 *     step, and its forward and inverse kinematics agree at the rest posture's hand position;
 *   - (once) the documented complete file sim_plant_write_ini writes parses with
 *     SIM_PLANT_REQUIRE_ALL into exactly the defaults. */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <string.h>

#include "sim/plant.h"
#include "tests/fuzz/fuzz.h"

#define MAX_TEXT 65536

static void check_default_roundtrip(void)
{
    static int done;
    if (done)
        return;
    done = 1;
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    FUZZ_CHECK(f != NULL);
    sim_plant_write_ini(f);
    FUZZ_CHECK(fclose(f) == 0);
    sim_plant_t p, d;
    char err[512] = "";
    int rc = sim_plant_parse(buf, "default.ini", SIM_PLANT_REQUIRE_ALL, &p, err, sizeof err);
    if (rc != 0)
        fprintf(stderr, "fuzz_plant: %s\n", err);
    FUZZ_CHECK(rc == 0);
    sim_plant_default(&d);
    FUZZ_CHECK(memcmp(&p, &d, sizeof p) == 0);
    free(buf);
}

static void check_plant(const sim_plant_t *p)
{
    char err[512];
    FUZZ_CHECK(sim_plant_check(p, err, sizeof err) == 0);
    for (int j = 0; j < 2; j++) {
        FUZZ_CHECK(isfinite(p->link_mm[j]) && p->link_mm[j] > 0.0);
        FUZZ_CHECK(isfinite(p->mass_kg[j]) && p->mass_kg[j] > 0.0);
        FUZZ_CHECK(isfinite(p->torque_limit_nm[j]) && p->torque_limit_nm[j] >= 0.0);
        FUZZ_CHECK(p->q_min_rad[j] < p->q_max_rad[j]);
    }
    FUZZ_CHECK(isfinite(p->dt_s) && p->dt_s > 0.0);
    FUZZ_CHECK(p->elbow_dir == 1 || p->elbow_dir == -1);
    double hand[2], elbow[2], q[2];
    sim_plant_fk(hand, elbow, p, p->q_rest_rad);
    FUZZ_CHECK(isfinite(hand[0]) && isfinite(hand[1]));
    if (sim_plant_ik(q, p, hand, 0.0) == 0) {
        double h2[2];
        sim_plant_fk(h2, NULL, p, q);
        double tol = 1e-6 * (p->link_mm[0] + p->link_mm[1]) + 1e-9;
        FUZZ_CHECK(fabs(h2[0] - hand[0]) <= tol && fabs(h2[1] - hand[1]) <= tol);
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    check_default_roundtrip();
    if (size > MAX_TEXT)
        return 0;
    static char text[MAX_TEXT + 1];
    memcpy(text, data, size);
    text[size] = '\0';
    unsigned flags = (size & 1u) ? SIM_PLANT_REQUIRE_ALL : 0u;
    static sim_plant_t out, before;
    memset(&out, 0xA5, sizeof out);
    before = out;
    char err[512];
    err[0] = '\0';
    int rc = sim_plant_parse(text, "fuzz.ini", flags, &out, err, sizeof err);
    FUZZ_CHECK(rc == 0 || rc == -1);
    if (rc != 0) {
        FUZZ_CHECK(err[0] != '\0');
        FUZZ_CHECK(memcmp(&out, &before, sizeof out) == 0);
        return 0;
    }
    check_plant(&out);
    return 0;
}
