/* main.c: devreach-experiment (see exp.h and --help). Exit status: 0 done, 1 the run failed,
 * 2 bad flags, 3 the run and results.json are done but the PNG report failed. */
#include <errno.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "tools/experiment/exp.h"

static exp_run_t g_run; /* large: keep it off the stack */

/* Run `python report.py out`; returns its exit status (or -1). */
static int run_report(const exp_opts_t *o)
{
    if (access(o->report_py, R_OK) != 0) {
        fprintf(stderr, "devreach-experiment: no %s: skipping the PNG report\n", o->report_py);
        return -1;
    }
    fflush(stdout);
    fflush(stderr);
    pid_t pid = fork();
    if (pid < 0)
        return -1;
    if (pid == 0) {
        if (o->quiet) {
            FILE *devnull = freopen("/dev/null", "w", stdout);
            (void)devnull;
        }
        execlp(o->python, o->python, o->report_py, o->out, (char *)NULL);
        fprintf(stderr, "devreach-experiment: cannot run %s: %s\n", o->python, strerror(errno));
        _exit(127);
    }
    int st = 0;
    if (waitpid(pid, &st, 0) < 0)
        return -1;
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

int main(int argc, char **argv)
{
    static exp_opts_t o;
    int rc = exp_cli_parse(&o, argc, argv, stderr);
    if (rc > 0)
        return 0;
    if (rc < 0)
        return 2;
    char sub[EXP_PATH_MAX];
    if (exp_mkdirs(o.out) != 0 || exp_path(sub, o.out, "csv") != 0 || exp_mkdirs(sub) != 0 ||
        exp_path(sub, o.out, "report") != 0 || exp_mkdirs(sub) != 0) {
        fprintf(stderr, "devreach-experiment: cannot create %s: %s\n", o.out, strerror(errno));
        return 1;
    }
    double t0 = exp_now_s();
    memset(&g_run, 0, sizeof g_run);
    rc = o.can_iface[0] ? exp_run_can(&o, &g_run) : exp_run_inproc(&o, &g_run);
    if (rc != 0)
        return 1;
    g_run.wall_s = exp_now_s() - t0;
    if (exp_write_results_json(&o, &g_run) != 0 ||
        exp_write_table(&o, &g_run, o.quiet ? NULL : stdout) != 0)
        return 1;
    int status = 0;
    if (o.plots) {
        int pr = run_report(&o);
        if (pr != 0) {
            fprintf(stderr, "devreach-experiment: the PNG report failed (%d); table.md and "
                            "results.json are in %s\n",
                    pr, o.out);
            status = 3;
        }
    }
    if (!o.quiet)
        printf("\nwrote %s/table.md, %s/results.json, %s/csv/*.csv%s (%.1f s)\n", o.out, o.out,
               o.out, o.plots && status == 0 ? ", report/*.png" : "", g_run.wall_s);
    return status;
}
