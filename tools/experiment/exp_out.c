/* exp_out.c: results.json (schema: tools/experiment/SCHEMA.md, results.schema.json) and
 * table.md (Table 1 of the paper beside devreach's figures). */
#include <errno.h>
#include <string.h>
#include <sys/stat.h>

#include "tools/experiment/exp.h"
#include "tools/experiment/exp_json.h"

const int exp_paper_trials[3] = {0, 51, 134};
const double exp_paper_mean_mm[3] = {77.8, 39.5, 28.8};
const double exp_paper_sd_mm[3] = {15.0, 12.0, 8.9};

int exp_path(char *out, const char *dir, const char *name)
{
    int n = snprintf(out, EXP_PATH_MAX, "%s/%s", dir, name);
    return (n < 0 || n >= EXP_PATH_MAX) ? -1 : 0;
}

int exp_mkdirs(const char *dir)
{
    char buf[EXP_PATH_MAX];
    if (strlen(dir) >= sizeof buf)
        return -1;
    snprintf(buf, sizeof buf, "%s", dir);
    for (char *p = buf + 1; *p; p++) {
        if (*p == '/') {
            *p = '\0';
            if (mkdir(buf, 0777) != 0 && errno != EEXIST)
                return -1;
            *p = '/';
        }
    }
    if (mkdir(buf, 0777) != 0 && errno != EEXIST)
        return -1;
    return 0;
}

static void json_learner(exp_json_t *j, const char *key, const exp_learner_t *l)
{
    exp_json_obj(j, key);
    exp_json_str(j, "learner", l->name);
    exp_json_arr(j, "grid");
    exp_json_int(j, NULL, l->grid_pan);
    exp_json_int(j, NULL, l->grid_tilt);
    exp_json_end(j, ']');
    exp_json_str(j, "readout", exp_readout_name(l->readout));
    exp_json_num(j, "lr_floor", l->lr_floor);
    exp_json_num(j, "noise", l->noise);
    exp_json_num(j, "spread_gain", l->spread_gain);
    exp_json_num(j, "spread_sigma", l->spread_sigma);
    exp_json_end(j, '}');
}

static void json_eval_body(exp_json_t *j, const exp_eval_t *e)
{
    exp_json_num(j, "mean_mm", exp_acc_mean(&e->all));
    exp_json_num(j, "sd_mm", exp_acc_sd(&e->all));
    exp_json_num(j, "min_mm", e->all.n ? e->all.min : 0.0);
    exp_json_num(j, "max_mm", e->all.n ? e->all.max : 0.0);
    exp_json_int(j, "reaches", e->all.n);
    exp_json_int(j, "timeouts", e->timeouts);
    exp_json_int(j, "missing", e->missing);
    exp_json_arr(j, "per_target");
    for (int t = 0; t < EXP_N_TARGETS; t++) {
        exp_json_obj(j, NULL);
        exp_json_int(j, "target", t + 1);
        exp_json_num(j, "mean_mm", exp_acc_mean(&e->per_target[t]));
        exp_json_num(j, "sd_mm", exp_acc_sd(&e->per_target[t]));
        exp_json_int(j, "reaches", e->per_target[t].n);
        exp_json_end(j, '}');
    }
    exp_json_end(j, ']');
    exp_json_arr(j, "per_seed_mean_mm");
    for (int s = 0; s < e->n_seed_means; s++)
        exp_json_num(j, NULL, e->seed_mean_mm[s]);
    exp_json_end(j, ']');
}

static void json_checkpoints(exp_json_t *j, const exp_result_t *res)
{
    exp_json_arr(j, "checkpoints");
    for (int c = 0; c < res->n_checkpoints; c++) {
        exp_json_obj(j, NULL);
        exp_json_int(j, "trials", res->checkpoints[c].trials);
        json_eval_body(j, &res->checkpoints[c]);
        exp_json_end(j, '}');
    }
    exp_json_end(j, ']');
    if (res->has_oracle) {
        exp_json_obj(j, "oracle");
        json_eval_body(j, &res->oracle);
        exp_json_end(j, '}');
    } else {
        exp_json_null(j, "oracle");
    }
}

static void json_adapt(exp_json_t *j, const exp_opts_t *o, const exp_result_t *res)
{
    if (!res->has_adapt) {
        exp_json_null(j, "adaptation");
        return;
    }
    exp_json_obj(j, "adaptation");
    exp_json_str(j, "link", exp_change_name(o->change.link));
    exp_json_num(j, "scale", o->change.scale);
    exp_json_int(j, "at_trial", o->change.at_trial);
    exp_json_int(j, "every", o->change.every);
    exp_json_int(j, "extra_trials", o->change.extra_trials);
    exp_json_num(j, "pre_change_mean_mm", res->adapt_pre_mm);
    exp_json_num(j, "post_change_mean_mm", res->adapt_post_mm);
    exp_json_num(j, "recover_ratio", o->change.recover_ratio);
    exp_json_num(j, "threshold_mm", o->change.recover_ratio * res->adapt_pre_mm);
    if (res->adapt_recovered_after >= 0)
        exp_json_int(j, "recovered_after_trials", res->adapt_recovered_after);
    else
        exp_json_null(j, "recovered_after_trials");
    exp_json_obj(j, "detector");
    exp_json_bool(j, "on", res->learner.adapt != 0);
    exp_json_num(j, "ratio", res->learner.adapt_ratio);
    exp_json_num(j, "thresh", res->learner.adapt_thresh);
    exp_json_num(j, "boost", res->learner.adapt_boost);
    exp_json_num(j, "sigma", res->learner.adapt_sigma);
    exp_json_int(j, "radius", res->learner.adapt_radius);
    exp_json_int(j, "warmup", res->learner.adapt_warmup);
    exp_json_int(j, "decay_shift", res->learner.adapt_decay);
    exp_json_int(j, "fired", (long long)res->adapt_fired);
    exp_json_int(j, "submovements", res->learner.adapt_sub);
    exp_json_num(j, "sub_dist_rad", res->learner.adapt_sub_dist);
    exp_json_num(j, "sub_min", res->learner.adapt_sub_min);
    exp_json_int(j, "sub_decay", res->learner.adapt_sub_decay);
    exp_json_int(j, "sub_updates", (long long)res->adapt_subs);
    exp_json_end(j, '}');
    exp_json_int(j, "train_trials_after_change", res->adapt_train_trials);
    exp_json_int(j, "updates_after_change", (long long)res->adapt_updates);
    exp_json_num(j, "train_sim_s_after_change", res->adapt_train_s);
    if (res->adapt_floor_mm > 0)
        exp_json_num(j, "changed_oracle_mm", res->adapt_floor_mm);
    else
        exp_json_null(j, "changed_oracle_mm");
    exp_json_arr(j, "curve");
    for (int k = 0; k < res->n_adapt; k++) {
        exp_json_obj(j, NULL);
        exp_json_int(j, "trials_after_change", res->adapt_trials[k]);
        exp_json_num(j, "mean_mm", res->adapt_mean_mm[k]);
        exp_json_num(j, "sd_mm", res->adapt_sd_mm[k]);
        exp_json_end(j, '}');
    }
    exp_json_end(j, ']');
    exp_json_end(j, '}');
}

int exp_write_results_json(const exp_opts_t *o, const exp_run_t *r)
{
    char path[EXP_PATH_MAX], tmp[EXP_PATH_MAX];
    if (exp_path(path, o->out, "results.json") != 0 ||
        exp_path(tmp, o->out, "results.json.tmp") != 0)
        return -1;
    FILE *f = fopen(tmp, "w");
    if (!f) {
        fprintf(stderr, "devreach-experiment: cannot write %s: %s\n", tmp, strerror(errno));
        return -1;
    }
    const exp_result_t *main_res = &r->results[0];
    exp_json_t j;
    exp_json_init(&j, f);
    exp_json_obj(&j, NULL);
    exp_json_int(&j, "schema_version", 1);
    exp_json_str(&j, "program", "devreach-experiment");
    exp_json_str(&j, "mode", r->mode_can ? "can" : "inproc");
    /* --head node / both: which head made the main result's fixations (absent: the built-in
     * retina, or --direct's ideal head) */
    if (o->head != EXP_HEAD_RETINA) {
        exp_json_str(&j, "head", main_res->head_node ? "node" : "retina");
        exp_json_str(&j, "head_lcm", o->head_lcm);
        exp_json_arr(&j, "head_image_px");
        exp_json_int(&j, NULL, o->head_width);
        exp_json_int(&j, NULL, o->head_height);
        exp_json_end(&j, ']');
        exp_json_num(&j, "head_hfov_deg", o->head_hfov_deg);
    }
    exp_json_arr(&j, "seeds");
    for (int s = 0; s < o->n_seeds; s++)
        exp_json_int(&j, NULL, o->seeds[s]);
    exp_json_end(&j, ']');
    exp_json_int(&j, "trials", o->trials);

    exp_json_obj(&j, "protocol");
    exp_json_int(&j, "reaches_per_target", o->reaches);
    exp_json_bool(&j, "noise_in_evaluation", 0);
    exp_json_bool(&j, "map_frozen_in_evaluation", 1);
    exp_json_arr(&j, "targets");
    for (int t = 0; t < EXP_N_TARGETS; t++) {
        exp_json_obj(&j, NULL);
        exp_json_int(&j, "target", t + 1);
        exp_json_num(&j, "x_mm", r->plant.targets_mm[t].x_mm);
        exp_json_num(&j, "y_mm", r->plant.targets_mm[t].y_mm);
        exp_json_end(&j, '}');
    }
    exp_json_end(&j, ']');
    exp_json_end(&j, '}');

    exp_json_obj(&j, "plant");
    exp_json_str(&j, "file", r->plant.file[0] ? r->plant.file : "(default)");
    exp_json_arr(&j, "link_mm");
    exp_json_num(&j, NULL, r->plant.link_mm[0]);
    exp_json_num(&j, NULL, r->plant.link_mm[1]);
    exp_json_end(&j, ']');
    exp_json_arr(&j, "head_mm");
    for (int k = 0; k < 3; k++)
        exp_json_num(&j, NULL, r->plant.head_mm[k]);
    exp_json_end(&j, ']');
    exp_json_arr(&j, "rest_mm");
    exp_json_num(&j, NULL, r->plant.rest_mm.x_mm);
    exp_json_num(&j, NULL, r->plant.rest_mm.y_mm);
    exp_json_end(&j, ']');
    exp_json_arr(&j, "pan_range_rad");
    exp_json_num(&j, NULL, r->plant.pan_range_rad[0]);
    exp_json_num(&j, NULL, r->plant.pan_range_rad[1]);
    exp_json_end(&j, ']');
    exp_json_arr(&j, "tilt_range_rad");
    exp_json_num(&j, NULL, r->plant.tilt_range_rad[0]);
    exp_json_num(&j, NULL, r->plant.tilt_range_rad[1]);
    exp_json_end(&j, ']');
    exp_json_str(&j, "gaze_map", r->plant.gaze_map == 1 ? "learned" : "tuned");
    exp_json_arr(&j, "head_servo_gain");
    for (int k = 0; k < DR_N_HEAD_AXES; k++)
        exp_json_num(&j, NULL, r->plant.servo_gain[k]);
    exp_json_end(&j, ']');
    exp_json_arr(&j, "head_axis_sign");
    for (int k = 0; k < DR_N_HEAD_AXES; k++)
        exp_json_int(&j, NULL, r->plant.axis_sign[k]);
    exp_json_end(&j, ']');
    exp_json_num(&j, "camera_roll_deg", r->plant.camera_roll_deg);
    exp_json_end(&j, '}');

    json_learner(&j, "map", &main_res->learner);
    json_checkpoints(&j, main_res);
    exp_json_obj(&j, "training");
    exp_json_num(&j, "miss_mean_mm", exp_acc_mean(&main_res->train_miss));
    exp_json_num(&j, "miss_sd_mm", exp_acc_sd(&main_res->train_miss));
    exp_json_int(&j, "reaches", main_res->train_miss.n);
    exp_json_end(&j, '}');
    json_adapt(&j, o, main_res);

    exp_json_obj(&j, "paper");
    exp_json_str(&j, "source",
                 "Metta, Sandini & Konczak (1999), Neural Networks 12, Table 1 (16x16 map, "
                 "nearest visited cell, Eq. 16)");
    exp_json_arr(&j, "checkpoints");
    for (int k = 0; k < 3; k++) {
        exp_json_obj(&j, NULL);
        exp_json_int(&j, "trials", exp_paper_trials[k]);
        exp_json_num(&j, "mean_mm", exp_paper_mean_mm[k]);
        exp_json_num(&j, "sd_mm", exp_paper_sd_mm[k]);
        exp_json_end(&j, '}');
    }
    exp_json_end(&j, ']');
    exp_json_end(&j, '}');

    exp_json_arr(&j, "compare");
    for (int k = 1; k < r->n_results; k++) {
        exp_json_obj(&j, NULL);
        json_learner(&j, "map", &r->results[k].learner);
        if (o->head != EXP_HEAD_RETINA)
            exp_json_str(&j, "head", r->results[k].head_node ? "node" : "retina");
        json_checkpoints(&j, &r->results[k]);
        json_adapt(&j, o, &r->results[k]);
        exp_json_num(&j, "wall_s", r->results[k].wall_s);
        exp_json_end(&j, '}');
    }
    exp_json_end(&j, ']');
    exp_json_num(&j, "wall_s", r->wall_s);
    exp_json_end(&j, '}');
    int rc = exp_json_finish(&j);
    if (fclose(f) != 0)
        rc = -1;
    if (rc != 0 || rename(tmp, path) != 0) {
        fprintf(stderr, "devreach-experiment: writing %s failed\n", path);
        return -1;
    }
    return 0;
}

/* The paper's figure for a trial count, or NULL. */
static int paper_index(int trials)
{
    for (int k = 0; k < 3; k++)
        if (exp_paper_trials[k] == trials)
            return k;
    return -1;
}

static void learner_label(char *buf, size_t n, const exp_learner_t *l)
{
    int k = snprintf(buf, n, "%s: %dx%d %s, noise %.2g", l->name, l->grid_pan, l->grid_tilt,
                     exp_readout_name(l->readout), l->noise);
    if (k > 0 && (size_t)k < n && l->lr_floor > 0)
        k += snprintf(buf + k, n - (size_t)k, ", rate floor %.2g", l->lr_floor);
    if (k > 0 && (size_t)k < n && l->spread_gain > 0)
        snprintf(buf + k, n - (size_t)k, ", spreading %.2g", l->spread_gain);
}

/* A result's column label: its learner, and with --head node / both which head. */
static void result_label(char *buf, size_t n, const exp_opts_t *o, const exp_result_t *res)
{
    learner_label(buf, n, &res->learner);
    size_t k = strlen(buf);
    if (o->head != EXP_HEAD_RETINA && k < n)
        snprintf(buf + k, n - k, "; %s", res->head_node ? "devreach-head" : "built-in retina");
}

static void table(FILE *f, const exp_opts_t *o, const exp_run_t *r)
{
    char lab[192];
    fprintf(f, "# devreach experiment: Table 1 (reaching error, mm, mean ± s.d.)\n\n");
    fprintf(f, "Evaluation: the 3 calibrated targets x %d reaches, noise off, map frozen; "
               "%d seed%s (",
            o->reaches, o->n_seeds, o->n_seeds == 1 ? "" : "s");
    for (int s = 0; s < o->n_seeds && s < 12; s++)
        fprintf(f, "%s%u", s ? "," : "", o->seeds[s]);
    fprintf(f, "%s); plant %s.\n\n", o->n_seeds > 12 ? ",..." : "",
            r->plant.file[0] ? r->plant.file : "sim/plants/default.ini");
    fprintf(f, "| trials | paper (1999) |");
    for (int k = 0; k < r->n_results; k++) {
        result_label(lab, sizeof lab, o, &r->results[k]);
        fprintf(f, " %s |", lab);
    }
    fprintf(f, "\n|---|---|");
    for (int k = 0; k < r->n_results; k++)
        fprintf(f, "---|");
    fprintf(f, "\n");
    const exp_result_t *m = &r->results[0];
    for (int c = 0; c < m->n_checkpoints; c++) {
        int t = m->checkpoints[c].trials;
        int p = paper_index(t);
        if (p >= 0)
            fprintf(f, "| %d | %.1f ± %.1f |", t, exp_paper_mean_mm[p], exp_paper_sd_mm[p]);
        else
            fprintf(f, "| %d | – |", t);
        for (int k = 0; k < r->n_results; k++) {
            const exp_eval_t *e = NULL;
            for (int d = 0; d < r->results[k].n_checkpoints; d++)
                if (r->results[k].checkpoints[d].trials == t)
                    e = &r->results[k].checkpoints[d];
            if (e && e->all.n > 0)
                fprintf(f, " %.1f ± %.1f |", exp_acc_mean(&e->all), exp_acc_sd(&e->all));
            else
                fprintf(f, " – |");
        }
        fprintf(f, "\n");
    }
    fprintf(f, "| oracle floor | – |");
    for (int k = 0; k < r->n_results; k++) {
        const exp_result_t *res = &r->results[k];
        if (res->has_oracle && res->oracle.all.n > 0)
            fprintf(f, " %.1f ± %.1f |", exp_acc_mean(&res->oracle.all),
                    exp_acc_sd(&res->oracle.all));
        else
            fprintf(f, " – |");
    }
    fprintf(f, "\n\n");
    if (o->head != EXP_HEAD_RETINA)
        fprintf(f, "Fixations: devreach-head in the loop (%s, %dx%d images at %.0f degrees, "
                   "sim/render.c) where the column says so, the simulator's built-in log-polar "
                   "retina elsewhere.\n\n",
                o->head_lcm, o->head_width, o->head_height, o->head_hfov_deg);
    fprintf(f, "The oracle floor is the same evaluation with a map of the same size filled from "
               "the simulator's ground-truth inverse kinematics (a diagnostic; the firmware never "
               "sees it). A learned map can end below it: the oracle puts each equilibrium "
               "where the kinematics say, a learned cell holds the activation that actually "
               "brought the hand there, friction's shortfall included.\n");
    for (int k = 0; k < r->n_results; k++) {
        const exp_result_t *res = &r->results[k];
        const exp_eval_t *last = &res->checkpoints[res->n_checkpoints - 1];
        if (res->has_oracle && res->oracle.all.n > 0 && last->all.n > 0)
            fprintf(f, "- %s: after %d trials the error is %.2f x the oracle floor.\n",
                    res->learner.name, last->trials,
                    exp_acc_mean(&last->all) / exp_acc_mean(&res->oracle.all));
    }
    for (int k = 0; k < r->n_results; k++) {
        const exp_result_t *ra = &r->results[k];
        if (!ra->has_adapt)
            continue;
        learner_label(lab, sizeof lab, &ra->learner);
        fprintf(f, "\n## Adaptation (%s): %s x %.3g after %d trials\n\n", lab,
                exp_change_name(o->change.link), o->change.scale,
                o->change.at_trial);
        fprintf(f, "Error before the change %.1f mm, right after it %.1f mm; ", ra->adapt_pre_mm,
                ra->adapt_post_mm);
        if (ra->adapt_recovered_after == 0)
            fprintf(f, "it stayed within %.2g x (%.1f mm).\n\n", o->change.recover_ratio,
                    o->change.recover_ratio * ra->adapt_pre_mm);
        else if (ra->adapt_recovered_after > 0)
            fprintf(f, "back within %.2g x (%.1f mm) after %d trials.\n\n",
                    o->change.recover_ratio, o->change.recover_ratio * ra->adapt_pre_mm,
                    ra->adapt_recovered_after);
        else
            fprintf(f, "not back within %.2g x (%.1f mm) in %d trials.\n\n",
                    o->change.recover_ratio, o->change.recover_ratio * ra->adapt_pre_mm,
                    o->change.extra_trials);
        fprintf(f, "| trials after the change | error (mm) |\n|---|---|\n");
        for (int i = 0; i < ra->n_adapt; i++)
            fprintf(f, "| %d | %.1f ± %.1f |\n", ra->adapt_trials[i], ra->adapt_mean_mm[i],
                    ra->adapt_sd_mm[i]);
    }
    fprintf(f, "\nWall time %.1f s.\n", r->wall_s);
}

int exp_write_table(const exp_opts_t *o, const exp_run_t *r, FILE *echo)
{
    char path[EXP_PATH_MAX];
    if (exp_path(path, o->out, "table.md") != 0)
        return -1;
    FILE *f = fopen(path, "w");
    if (!f) {
        fprintf(stderr, "devreach-experiment: cannot write %s: %s\n", path, strerror(errno));
        return -1;
    }
    table(f, o, r);
    int rc = fclose(f) == 0 ? 0 : -1;
    if (echo)
        table(echo, o, r);
    return rc;
}
