/* exp_stats.c: mean and standard deviation accumulators, wall clock. */
#include <math.h>
#include <time.h>

#include "tools/experiment/exp.h"

void exp_acc_reset(exp_acc_t *a)
{
    a->n = 0;
    a->sum = a->sum2 = 0.0;
    a->min = INFINITY;
    a->max = -INFINITY;
}

void exp_acc_add(exp_acc_t *a, double x)
{
    a->n++;
    a->sum += x;
    a->sum2 += x * x;
    if (x < a->min)
        a->min = x;
    if (x > a->max)
        a->max = x;
}

/* m = sum / n */
double exp_acc_mean(const exp_acc_t *a)
{
    return a->n > 0 ? a->sum / (double)a->n : 0.0;
}

/* s = sqrt((sum2 - n m^2) / (n - 1)) */
double exp_acc_sd(const exp_acc_t *a)
{
    if (a->n < 2)
        return 0.0;
    double m = exp_acc_mean(a);
    double v = (a->sum2 - (double)a->n * m * m) / (double)(a->n - 1);
    return v > 0.0 ? sqrt(v) : 0.0;
}

double exp_now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}
