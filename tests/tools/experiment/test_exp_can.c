/* test_exp_can.c: the two-process path of the experiment (tools/experiment/exp_can.c) as far as
 * this host allows: the reaches CSV devreach-sim writes (sim/truth.c's sim_reach_row) is read
 * back into the evaluation figures exactly, training rows (target_index -1) are not counted as
 * evaluation reaches, a missing file is an error, and --can on an interface that does not exist
 * (or a kernel without SocketCAN) fails cleanly, and the starting map written for devreach-fw
 * loads back (firmware/persist.c) with the experiment's reflex cells. The two processes themselves run in the hil
 * tests' VM. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "firmware/persist.h"
#include "hal/linux/storage_file.h"
#include "sim/truth.h"
#include "tests/testlib.h"
#include "tools/experiment/exp_can.h"
#include "tools/experiment/exp_fit.h"

static exp_opts_t o;
static exp_run_t r;

int main(void)
{
    char path[] = "/tmp/test_exp_can_XXXXXX";
    int fd = mkstemp(path);
    CHECK(fd >= 0);
    FILE *f = fdopen(fd, "w");
    CHECK(f != NULL);
    if (!f)
        return dr_test_end();
    sim_reach_header(f);
    const double err[6] = {12.5, 3.25, 40.0, 7.0, 1.5, 99.0};
    for (int i = 0; i < 6; i++) {
        sim_reach_t rr;
        memset(&rr, 0, sizeof rr);
        rr.t_us = (dr_us_t)(1000000u * (unsigned)(i + 1));
        rr.trial = i + 1;
        rr.target_index = i == 5 ? -1 : i % 3; /* the last one is a training reach */
        rr.target_mm[0] = 350;
        rr.target_mm[1] = 100;
        rr.hand_mm[0] = 350 + err[i];
        rr.hand_mm[1] = 100;
        rr.error_mm = err[i];
        sim_reach_row(f, &rr);
    }
    fclose(f);

    exp_eval_t ev;
    memset(&ev, 0, sizeof ev);
    exp_acc_reset(&ev.all);
    for (int t = 0; t < EXP_N_TARGETS; t++)
        exp_acc_reset(&ev.per_target[t]);
    exp_acc_t seed;
    exp_acc_reset(&seed);
    CHECK_EQ(exp_can_read_reaches(&ev, &seed, path), 5);
    CHECK_EQ(ev.all.n, 5);
    CHECK_NEAR(exp_acc_mean(&ev.all), (12.5 + 3.25 + 40.0 + 7.0 + 1.5) / 5.0, 1e-3);
    CHECK_EQ(ev.per_target[0].n, 2);
    CHECK_NEAR(exp_acc_mean(&ev.per_target[0]), (12.5 + 7.0) / 2.0, 1e-3);
    CHECK_NEAR(exp_acc_mean(&ev.per_target[1]), (3.25 + 1.5) / 2.0, 1e-3);
    CHECK_NEAR(exp_acc_mean(&ev.per_target[2]), 40.0, 1e-3);
    CHECK_EQ(seed.n, 5);
    CHECK_EQ(exp_can_read_reaches(NULL, NULL, path), 6); /* counting every row */
    remove(path);
    CHECK_EQ(exp_can_read_reaches(&ev, &seed, path), -1);

    /* the starting map devreach-fw loads: its configuration, the experiment's reflex cells */
    char mdir[] = "/tmp/test_exp_can_map_XXXXXX";
    CHECK(mkdtemp(mdir) != NULL);
    char map[sizeof mdir + 16];
    snprintf(map, sizeof map, "%s/m", mdir);
    static sim_plant_t plant;
    sim_plant_default(&plant);
    CHECK_EQ(exp_can_write_start_map(map, &plant), 0);
    static dr_core_cfg_t def, cfg;
    dr_core_cfg_default(&def);
    cfg = def;
    exp_fit_cfg_to_plant(&cfg, &plant);
    static hal_storage_file_t sto;
    CHECK_EQ(hal_storage_file_open(&sto, map, dr_persist_size(&def.map)), HAL_OK);
    static dr_map_t loaded;
    uint32_t gen = 0;
    CHECK_EQ(dr_persist_load(&loaded, &def.map, &sto.storage, &gen), 0);
    hal_storage_file_close(&sto);
    CHECK_EQ(loaded.n_visited, cfg.learn.n_reflex);
    for (int k = 0; k < cfg.learn.n_reflex; k++) {
        int idx = dr_map_index(&def.map, cfg.learn.reflex_pan[k], cfg.learn.reflex_tilt[k]);
        CHECK(idx >= 0);
        if (idx < 0)
            continue;
        CHECK(loaded.cell[idx].visits > 0);
        dr_act_q16_t c[DR_N_PRIMS];
        dr_map_cell_c(c, &loaded.cell[idx]);
        for (int j = 0; j < DR_N_PRIMS; j++)
            CHECK(abs(c[j] - cfg.learn.reflex_c[k][j]) <= 2); /* Q0.16 storage */
    }
    for (int k = 0; k < 2; k++) {
        char slot[sizeof map + 4];
        snprintf(slot, sizeof slot, "%s.%d", map, k);
        remove(slot);
    }
    remove(mdir);

    char *argv[] = {"devreach-experiment", "--can", "devreach-none0", "--out",
                    "/tmp/test_exp_can_out", "--quiet", NULL};
    CHECK_EQ(exp_cli_parse(&o, 6, argv, stderr), 0);
    CHECK_EQ(exp_run_can(&o, &r), -1);
    return dr_test_end();
}
