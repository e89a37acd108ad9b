/* bench_gaze.c: the head's learned gaze map on an uncalibrated head (issue 18 part 3). For each
 * seed, a head with sim/plants/uncalibrated_head.ini's faults (or --plant FILE's) looks at
 * random points of the workspace (tests/sim/gaze_probe.h: sim/head.c's saccades on projected
 * points) and prints: saccades until fixation accuracy is within 0.5 deg (the saccades made
 * until the end of the first of 10 gaze requests in a row that each fixate within 0.5 deg of
 * the point),
 * saccades per fixation before learning (the prior map, frozen) and after (the last 50 of
 * --looks requests), the residual after each request's first saccade, and the tuned map on the
 * same head and on a calibrated one. Not a test: run
 *   build/release/tools/bench/bench_gaze [SEEDS] [--looks N] [--plant FILE]
 * (default seeds 1-10, 200 requests). Measured at its commit (seeds 1-10): 14.1 saccades to
 * 0.5 deg (7 to 23; 15.6, 6 to 35 before saccades waited for a steady blob and a clipped
 * saccade that made no progress turned the next one); the frozen prior 19.2 saccades per
 * request and 1 % fixated (4 s timeouts; the turned saccades find a blob now and then), the
 * learned map 2.13 saccades per fixation, every request fixated, 0.17 deg from the point; the
 * tuned map fixates none on this head. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tests/sim/gaze_probe.h"

#define RUN_OK 10 /* requests in a row within 0.5 deg */

typedef struct {
    double sac_to_acc;     /* saccades until accuracy (-1: never) */
    double before_spf, before_fix; /* frozen prior: saccades per request, share fixated */
    double after_spf, after_fix, after_err, after_land, first_land;
    double after_t;
} seed_res_t;

static gaze_probe_t g;

/* n requests; stats over [from, n). */
static void run(const sim_plant_t *p, uint32_t seed, int n, int from, int learn, double *spf,
                double *fixed, double *err, double *land, double *t_s, double *sac_to_acc,
                double *first_land)
{
    gaze_probe_init(&g, p, seed);
    g.h.learn = learn;
    double sacs = 0, fx = 0, e = 0, l = 0, nl = 0, tt = 0, fl = -1;
    int run_ok = 0;
    unsigned long sac_before = 0;
    if (sac_to_acc)
        *sac_to_acc = -1;
    for (int i = 0; i < n; i++) {
        double xyz[3];
        unsigned long s0 = g.h.saccades;
        gaze_probe_point(&g, xyz);
        gaze_probe_look_t o = gaze_probe_look(&g, xyz);
        if (i == 0)
            fl = o.first_land_deg;
        int ok = o.fixated && o.err_deg <= 0.5;
        if (ok && run_ok == 0)
            sac_before = s0 + o.saccades;
        run_ok = ok ? run_ok + 1 : 0;
        if (run_ok == RUN_OK && sac_to_acc && *sac_to_acc < 0)
            *sac_to_acc = (double)sac_before;
        if (i < from)
            continue;
        sacs += (double)o.saccades;
        tt += o.time_s;
        if (o.fixated) {
            fx++;
            e += o.err_deg;
        }
        if (o.first_land_deg >= 0) {
            l += o.first_land_deg;
            nl++;
        }
    }
    double m = n - from;
    *spf = sacs / m;
    *fixed = fx / m;
    if (err)
        *err = fx > 0 ? e / fx : -1;
    if (land)
        *land = nl > 0 ? l / nl : -1;
    if (t_s)
        *t_s = tt / m;
    if (first_land)
        *first_land = fl;
}

int main(int argc, char **argv)
{
    int seeds[64], ns = 0, looks = 200;
    const char *plant = NULL;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--looks") && i + 1 < argc) {
            looks = atoi(argv[++i]);
        } else if (!strcmp(argv[i], "--plant") && i + 1 < argc) {
            plant = argv[++i];
        } else {
            int a, b;
            if (sscanf(argv[i], "%d-%d", &a, &b) == 2)
                for (int s = a; s <= b && ns < 64; s++)
                    seeds[ns++] = s;
            else if (sscanf(argv[i], "%d", &a) == 1 && ns < 64)
                seeds[ns++] = a;
            else {
                fprintf(stderr, "usage: bench_gaze [SEEDS] [--looks N] [--plant FILE]\n");
                return 2;
            }
        }
    }
    if (looks < 60)
        looks = 60;
    if (ns == 0)
        for (ns = 0; ns < 10; ns++)
            seeds[ns] = ns + 1;
    sim_plant_t cal, unc;
    sim_plant_default(&cal);
    unc = cal;
    char err[512];
    if (plant) {
        if (sim_plant_load(plant, &unc, err, sizeof err) != 0) {
            fprintf(stderr, "bench_gaze: %s\n", err);
            return 2;
        }
    } else {
        unc.servo_gain[0] = 1.3;
        unc.servo_gain[1] = 0.8;
        unc.axis_sign[0] = -1;
        unc.roll_deg = 15;
    }
    sim_plant_t learned = unc, tuned_unc = unc, tuned_cal = cal;
    learned.gaze_map = 1;
    tuned_unc.gaze_map = 0;
    tuned_cal.gaze_map = 0;
    printf("head: servo_gain %g, %g; axis_sign %d, %d; camera roll %g deg; %d requests per "
           "seed\n", unc.servo_gain[0], unc.servo_gain[1], unc.axis_sign[0], unc.axis_sign[1],
           unc.roll_deg, looks);
    printf("| seed | saccades to 0.5 deg | before: saccades/request, fixated | after: "
           "saccades/fixation, fixated, error deg, 1st-saccade residual deg, s | 1st saccade "
           "residual at start deg | tuned map, this head: fixated | tuned, calibrated head: s |\n"
           "|---|---|---|---|---|---|---|\n");
    double sum_acc = 0, sum_b = 0, sum_bf = 0, sum_a = 0, sum_af = 0, sum_e = 0, sum_l = 0,
           sum_fl = 0, sum_tu = 0, sum_tc = 0, sum_t = 0;
    int n_acc = 0;
    for (int k = 0; k < ns; k++) {
        uint32_t sd = (uint32_t)seeds[k];
        double acc, b, bf, a, af, e, l, t, fl, tu, tuf, tc, tcf;
        run(&learned, sd, 30, 0, 0, &b, &bf, NULL, NULL, NULL, NULL, NULL);
        run(&learned, sd, looks, looks - 50, 1, &a, &af, &e, &l, &t, &acc, &fl);
        run(&tuned_unc, sd, 30, 0, 1, &tu, &tuf, NULL, NULL, NULL, NULL, NULL);
        double ta = t;
        run(&tuned_cal, sd, 50, 0, 1, &tc, &tcf, NULL, NULL, &t, NULL, NULL);
        printf("| %u | %s%.0f | %.1f, %.0f %% | %.2f, %.0f %%, %.2f, %.2f, %.2f | %.1f | %.0f %% | "
               "%.2f |\n", sd, acc < 0 ? "never " : "", acc < 0 ? 0 : acc, b, 100 * bf, a,
               100 * af, e, l, ta, fl, 100 * tuf, t);
        if (acc >= 0) {
            sum_acc += acc;
            n_acc++;
        }
        sum_b += b;
        sum_bf += bf;
        sum_a += a;
        sum_af += af;
        sum_e += e;
        sum_l += l;
        sum_fl += fl;
        sum_tu += tuf;
        sum_tc += t;
        sum_t += ta;
    }
    printf("| mean | %.1f (%d of %d seeds) | %.1f, %.0f %% | %.2f, %.0f %%, %.2f, %.2f, %.2f "
           "| %.1f | %.0f %% | %.2f |\n", n_acc ? sum_acc / n_acc : -1, n_acc, ns, sum_b / ns,
           100 * sum_bf / ns, sum_a / ns, 100 * sum_af / ns, sum_e / ns, sum_l / ns, sum_t / ns,
           sum_fl / ns, 100 * sum_tu / ns, sum_tc / ns);
    return 0;
}
