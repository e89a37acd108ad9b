/* test_exp_stats.c: the experiment's statistics (tools/experiment/exp_stats.c): the
 * accumulator's mean and sample standard deviation, empty and single-sample cases. */
#include "tests/testlib.h"
#include "tools/experiment/exp.h"

/* Mean and sample s.d. */
static void mean_and_sd(void)
{
    exp_acc_t a;
    exp_acc_reset(&a);
    CHECK_NEAR(exp_acc_mean(&a), 0.0, 0.0);
    exp_acc_add(&a, 2.0);
    exp_acc_add(&a, 4.0);
    exp_acc_add(&a, 9.0);
    CHECK_NEAR(exp_acc_mean(&a), 5.0, 1e-12);
    CHECK_NEAR(exp_acc_sd(&a), 3.605551275463989, 1e-9); /* sqrt(((-3)^2+1+16)/2) */
}

/* One sample: its value, no spread. */
static void one_sample(void)
{
    exp_acc_t a;
    exp_acc_reset(&a);
    exp_acc_add(&a, 7.5);
    CHECK_NEAR(exp_acc_mean(&a), 7.5, 1e-12);
    CHECK_NEAR(exp_acc_sd(&a), 0.0, 1e-12);
    CHECK_EQ(a.n, 1);
}

int main(void)
{
    DR_RUN(mean_and_sd);
    DR_RUN(one_sample);
    return dr_test_end();
}
