/* test_exp_csv.c: tools/experiment/exp_csv.c: the map CSV has one row per cell with the header's
 * columns, the visited cells' activations and the empty cells' blanks; the basis CSV has the
 * header's columns in every row, for every primitive; an unwritable path is an error. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "firmware/map.h"
#include "tests/testlib.h"
#include "tools/experiment/exp_csv.h"
#include "tools/experiment/exp_fit.h"
#include "tools/experiment/exp_oracle.h"

static dr_map_t g_map; /* large: static */

static int fields(const char *line)
{
    int n = 1;
    for (const char *c = line; *c && *c != '\n'; c++)
        n += *c == ',';
    return n;
}

static void map_csv(void)
{
    sim_plant_t p;
    sim_plant_default(&p);
    dr_core_cfg_t cfg;
    dr_core_cfg_default(&cfg);
    exp_fit_cfg_to_plant(&cfg, &p);
    int filled = exp_oracle_fill(&g_map, &cfg, &p, 1.0);
    char path[] = "/tmp/test_exp_csv_XXXXXX";
    int fd = mkstemp(path);
    CHECK(fd >= 0);
    if (fd < 0)
        return;
    close(fd);
    CHECK_EQ(exp_write_map_csv(path, &g_map, &cfg.map), 0);
    FILE *f = fopen(path, "r");
    char line[512];
    CHECK(f && fgets(line, sizeof line, f));
    int cols = fields(line);
    CHECK_EQ(cols, 10);
    int rows = 0, same_cols = 1, visited = 0;
    while (f && fgets(line, sizeof line, f)) {
        same_cols &= fields(line) == cols;
        int idx, pi, ti;
        double pr, tr;
        unsigned v;
        if (sscanf(line, "%d,%d,%d,%lf,%lf,%u", &idx, &pi, &ti, &pr, &tr, &v) == 6) {
            same_cols &= idx == rows && pi == idx % cfg.map.n_pan && ti == idx / cfg.map.n_pan;
            visited += v > 0;
        }
        rows++;
    }
    if (f)
        fclose(f);
    CHECK(same_cols);
    CHECK_EQ(rows, cfg.map.n_pan * cfg.map.n_tilt);
    CHECK_EQ(visited, filled);
    remove(path);
    CHECK_EQ(exp_write_map_csv("/nonexistent/dir/map.csv", &g_map, &cfg.map), -1);
}

static void basis_csv(void)
{
    sim_plant_t p;
    sim_plant_default(&p);
    dr_core_cfg_t cfg;
    dr_core_cfg_default(&cfg);
    exp_fit_cfg_to_plant(&cfg, &p);
    char path[] = "/tmp/test_exp_basis_XXXXXX";
    int fd = mkstemp(path);
    CHECK(fd >= 0);
    if (fd < 0)
        return;
    close(fd);
    CHECK_EQ(exp_write_basis_csv(path, &cfg, &p), 0);
    FILE *f = fopen(path, "r");
    char line[512];
    CHECK(f && fgets(line, sizeof line, f));
    int cols = fields(line), rows = 0, same_cols = 1, prim_seen[DR_N_PRIMS + 1] = {0};
    while (f && fgets(line, sizeof line, f)) {
        same_cols &= fields(line) == cols;
        int prim = atoi(line);
        if (prim >= 1 && prim <= DR_N_PRIMS)
            prim_seen[prim] = 1;
        rows++;
    }
    if (f)
        fclose(f);
    CHECK(same_cols);
    CHECK(rows > 4 * DR_N_PRIMS);
    for (int j = 1; j <= DR_N_PRIMS; j++)
        CHECK(prim_seen[j]);
    remove(path);
    CHECK_EQ(exp_write_basis_csv("/nonexistent/dir/basis.csv", &cfg, &p), -1);
}

int main(void)
{
    DR_RUN(map_csv);
    DR_RUN(basis_csv);
    return dr_test_end();
}
