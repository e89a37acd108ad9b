/* opt.h: the command-line scanner of the host programs (prefix sim_opt_): devreach-sim
 * (sim/main.c) and devreach-experiment (tools/experiment/exp_cli.c) read their flags with it.
 * "--flag value" and "--flag=value" both work; errors go to err as "prog: ..." lines.
 *
 *   sim_opt_t o;  sim_opt_init(&o, argc, argv, "devreach-sim", stderr);
 *   while (sim_opt_next(&o)) {
 *       if (sim_opt_is(&o, "--seed")) { if (sim_opt_u64(&o, &seed, 0, ULLONG_MAX)) return 2; }
 *       else if (sim_opt_is(&o, "--realtime")) { if (sim_opt_no_value(&o)) return 2; ... }
 *       else return sim_opt_unknown(&o), 2;
 *   }
 * Library dr_opt (no ODE). */
#ifndef SIM_OPT_H
#define SIM_OPT_H

#include <stdio.h>

typedef struct {
    int argc;
    char **argv;
    int i;              /* index of the current argument */
    const char *prog;   /* for the messages */
    FILE *err;
    char flag[64];      /* the current flag, without its "=value" */
    const char *value;  /* its value: the "=value" part, or the next argument once taken */
} sim_opt_t;

/* Start scanning argv[1..argc-1]. */
void sim_opt_init(sim_opt_t *o, int argc, char **argv, const char *prog, FILE *err);

/* Go to the next argument: 1 (o->flag and o->value set), 0 when there is none left. */
int sim_opt_next(sim_opt_t *o);

/* 1 if the current flag is name. */
int sim_opt_is(const sim_opt_t *o, const char *name);

/* The current flag's value (its "=value" or the next argument) in *v: 0, or -1 with
 * "prog: FLAG needs a value (try --help)" on err. */
int sim_opt_value(sim_opt_t *o, const char **v);

/* The current flag takes no value: 0, or -1 with "prog: FLAG takes no value" if it got one. */
int sim_opt_no_value(const sim_opt_t *o);

/* The value as a finite number in [lo, hi]: 0, or -1 with "prog: FLAG wants a number in
 * [lo, hi], not 'V'". */
int sim_opt_double(sim_opt_t *o, double *out, double lo, double hi);

/* The value as a decimal integer in [lo, hi] (no sign): 0, or -1 with "prog: FLAG wants an
 * integer in [lo, hi], not 'V'". */
int sim_opt_u64(sim_opt_t *o, unsigned long long *out, unsigned long long lo,
                unsigned long long hi);

/* Report the current flag as unknown ("prog: unknown flag 'FLAG' (try --help)"); returns -1. */
int sim_opt_unknown(const sim_opt_t *o);

#endif
