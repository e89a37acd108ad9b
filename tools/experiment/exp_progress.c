/* exp_progress.c: a one-line progress bar on stderr: [#####.....]  45% label  12.3 s */
#include <string.h>

#include "tools/experiment/exp.h"

void exp_progress_start(exp_progress_t *p, int enabled, long total)
{
    memset(p, 0, sizeof *p);
    p->enabled = enabled;
    p->total = total > 0 ? total : 1;
    p->t0 = exp_now_s();
    p->last_width = -1;
}

static void draw(exp_progress_t *p)
{
    const int width = 30;
    long done = p->done > p->total ? p->total : p->done;
    int fill = (int)((done * width) / p->total);
    int pct = (int)((done * 100) / p->total);
    char bar[64];
    for (int i = 0; i < width; i++)
        bar[i] = i < fill ? '#' : '.';
    bar[width] = '\0';
    double t = exp_now_s() - p->t0;
    double eta = done > 0 ? t * (double)(p->total - done) / (double)done : 0.0;
    fprintf(stderr, "\r[%s] %3d%% %-28.28s %6.1f s (eta %5.1f s)", bar, pct, p->label, t, eta);
    fflush(stderr);
    p->last_width = pct;
}

void exp_progress_step(exp_progress_t *p, const char *label, long n)
{
    if (label && strcmp(label, p->label) != 0) {
        snprintf(p->label, sizeof p->label, "%s", label);
        p->last_width = -1;
    }
    p->done += n;
    if (!p->enabled)
        return;
    int pct = (int)((p->done * 100) / p->total);
    if (pct != p->last_width)
        draw(p);
}

void exp_progress_end(exp_progress_t *p)
{
    if (!p->enabled)
        return;
    p->done = p->total;
    snprintf(p->label, sizeof p->label, "done");
    draw(p);
    fputc('\n', stderr);
}
