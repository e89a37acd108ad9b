/* bench_target.c: the Cortex-M4 benchmark (not a test; see target.cmake).
 *
 * 1. Runs dr-qemu-bench.elf under
 *      qemu-system-arm -M mps2-an386 -icount shift=0 -semihosting-config enable=on,target=native
 *    (deterministic: one instruction = 1 ns of virtual time) and prints what it reports:
 *    instructions per control tick (mean, worst case with the map read-out and update included)
 *    for each read-out, and the read-outs alone.
 * 2. Runs arm-none-eabi-size on the board image devreach-stm32f407.elf: flash = text + data;
 *    and arm-none-eabi-nm for its stack reserve (_stack_size, in bss). RAM = data + bss minus
 *    the reserve plus the stack's high-water mark measured by the benchmark image (issue 17).
 * 3. Runs the dr-qemu-app.elf target test image (the firmware application against virtual
 *    drivers and the CAN head port, SysTick loop, 6,000 ticks) for the whole application tick
 *    (dr_app_poll + dr_app_tick: CAN drain, decoding and encoding included; mean and worst,
 *    start-up included) and its stack high-water mark (main + interrupts).
 * 4. Prints PASS/FAIL against the budgets of issue 17, one line each: worst control tick <= 1500
 *    instructions for the firmware's default configuration (dr_core_cfg_default as it is, today
 *    the paper's nearest-cell read-out) and for every read-out; the whole application tick
 *    <= 5000 instructions at worst; flash <= 48 KB; RAM <= 22 KB (data + bss without the stack
 *    reserve, plus the larger of the two images' stack high-water marks). Then one line per
 *    budget, met or not. Exit status 0 when every budget passes, 1 otherwise, 2 on a usage
 *    error.
 * Usage: bench_target [--qemu PATH] [--image ELF] [--board ELF] [--size PATH] [--nm PATH]
 *                     [--app-image ELF] */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define BUDGET_TICK_INSNS 1500UL
#define BUDGET_APP_TICK_INSNS 5000UL
#define BUDGET_FLASH 49152UL
#define BUDGET_RAM 22528UL

/* The verdict lines printed at the end, one per budget. */
static char g_summary[4096];

/* One budget's verdict: printed now and kept for the summary. */
static int verdict(int pass, const char *what, unsigned long got, unsigned long budget,
                   const char *unit)
{
    size_t n = strlen(g_summary);
    snprintf(g_summary + n, sizeof g_summary - n, "budget %-48s %7lu %s <= %lu: %s\n", what, got,
             unit, budget, pass ? "met" : "NOT met");
    return pass;
}

/* The first unsigned number after "text" in line (0 if none). */
static unsigned long number_after(const char *line, const char *text)
{
    const char *p = strstr(line, text);
    return p ? strtoul(p + strlen(text), NULL, 10) : 0UL;
}

static unsigned long field(const char *line, const char *key)
{
    char k[64];
    snprintf(k, sizeof k, " %s=", key);
    const char *p = strstr(line, k);
    return p ? strtoul(p + strlen(k), NULL, 10) : 0UL;
}

int main(int argc, char **argv)
{
    const char *qemu = DR_QEMU_DEFAULT, *image = DR_BENCH_ELF_DEFAULT;
    const char *board = DR_BOARD_ELF_DEFAULT, *size = DR_SIZE_DEFAULT;
    const char *app_image = DR_APP_ELF_DEFAULT;
    char nm_default[4096] = "";
    const char *nm = NULL;
    for (int i = 1; i < argc; i++) {
        if (i + 1 < argc && !strcmp(argv[i], "--qemu"))
            qemu = argv[++i];
        else if (i + 1 < argc && !strcmp(argv[i], "--image"))
            image = argv[++i];
        else if (i + 1 < argc && !strcmp(argv[i], "--board"))
            board = argv[++i];
        else if (i + 1 < argc && !strcmp(argv[i], "--size"))
            size = argv[++i];
        else if (i + 1 < argc && !strcmp(argv[i], "--nm"))
            nm = argv[++i];
        else if (i + 1 < argc && !strcmp(argv[i], "--app-image"))
            app_image = argv[++i];
        else {
            fprintf(stderr, "usage: %s [--qemu PATH] [--image ELF] [--board ELF] [--size PATH] "
                    "[--nm PATH] [--app-image ELF]\n",
                    argv[0]);
            return 2;
        }
    }
    if (!nm) { /* arm-none-eabi-nm beside arm-none-eabi-size */
        size_t n = strlen(size);
        if (n >= 4 && n < sizeof nm_default && !strcmp(size + n - 4, "size"))
            snprintf(nm_default, sizeof nm_default, "%.*snm", (int)(n - 4), size);
        nm = nm_default;
    }
    int ok = 1;
    char cmd[8192], line[1024];

    /* 1. instructions per tick */
    snprintf(cmd, sizeof cmd,
             "'%s' -M mps2-an386 -icount shift=0 -nographic -monitor none -serial none "
             "-semihosting-config enable=on,target=native -kernel '%s'",
             qemu, image);
    printf("== %s\n", cmd);
    fflush(stdout);
    FILE *p = popen(cmd, "r");
    unsigned long worst = 0, later = 0, n_tick_lines = 0, stack_used = 0;
    int done = 0, have_default = 0, readouts_ok = 1;
    char others[2048] = "";
    if (p) {
        while (fgets(line, sizeof line, p)) {
            fputs(line, stdout);
            if (!strncmp(line, "tick ", 5)) {
                unsigned long w = field(line, "worst_insns");
                char name[128] = "?";
                const char *r = strstr(line, "readout=");
                if (r)
                    sscanf(r + 8, "%127s", name);
                n_tick_lines++;
                if (!strcmp(name, "default")) {
                    worst = w;
                    later = field(line, "worst_after_first_tick_insns");
                    have_default = 1;
                } else {
                    size_t n = strlen(others);
                    snprintf(others + n, sizeof others - n,
                             "%s  control tick, worst case, readout %s: %lu instructions, "
                             "budget %lu\n",
                             w <= BUDGET_TICK_INSNS ? "PASS" : "FAIL", name, w,
                             BUDGET_TICK_INSNS);
                    char what[160];
                    snprintf(what, sizeof what, "control tick worst, readout %s", name);
                    readouts_ok &= verdict(w <= BUDGET_TICK_INSNS, what, w, BUDGET_TICK_INSNS,
                                           "insns");
                }
            }
            if (!strncmp(line, "stack ", 6))
                stack_used = field(line, "used_bytes");
            if (!strncmp(line, "done", 4))
                done = 1;
        }
        int st = pclose(p);
        if (st != 0)
            done = 0;
    }
    if (!done || n_tick_lines == 0 || !have_default) {
        printf("FAIL  the benchmark image did not run to the end (%s)\n", image);
        verdict(0, "control tick worst (every read-out)", 0, BUDGET_TICK_INSNS, "insns");
        ok = 0;
    } else {
        int pass = verdict(worst <= BUDGET_TICK_INSNS, "control tick worst, default cfg", worst,
                           BUDGET_TICK_INSNS, "insns");
        printf("%s  control tick, worst case, default configuration (dr_core_cfg_default; map "
               "read-out and update included): %lu instructions, budget %lu\n",
               pass ? "PASS" : "FAIL", worst, BUDGET_TICK_INSNS);
        printf("info  control tick, worst case after the first tick (steady state), default: %lu "
               "instructions%s\n",
               later, later <= BUDGET_TICK_INSNS ? "" : " (over budget)");
        fputs(others, stdout);
        printf("info  stack high-water mark of the benchmark image (every read-out): %lu bytes\n",
               stack_used);
        ok &= pass & readouts_ok;
    }

    /* 1b. the whole application tick (dr_app_poll + dr_app_tick: CAN decode/encode included)
     *     and the application's stack high-water mark, from the target test image that runs
     *     the app against virtual drivers */
    unsigned long app_stack = 0;
    if (app_image && *app_image) {
        snprintf(cmd, sizeof cmd,
                 "'%s' -M mps2-an386 -icount shift=0,sleep=off -nographic -monitor none "
                 "-serial none -semihosting-config enable=on,target=native -kernel '%s'",
                 qemu, app_image);
        printf("== %s\n", cmd);
        fflush(stdout);
        p = popen(cmd, "r");
        int seen = 0;
        unsigned long mean = 0, app_worst = 0, poll_worst = 0, tick_worst = 0, at = 0;
        unsigned long worst_at = 0;
        if (p) {
            while (fgets(line, sizeof line, p)) {
                if (!strncmp(line, "info dr_app_poll", 16)) {
                    printf("info  %s", line + 5);
                    mean = number_after(line, "mean ");
                    app_worst = number_after(line, " worst ");
                    poll_worst = number_after(line, "worst poll ");
                    tick_worst = number_after(line, "worst tick ");
                    at = number_after(line, " at tick ");
                    worst_at = number_after(line, " (tick ");
                    seen = 1;
                }
                if (strstr(line, "stack depth")) {
                    const char *e = line + strlen(line);
                    while (e > line && (e[-1] == '\n' || e[-1] == ' '))
                        e--;
                    while (e > line && e[-1] >= '0' && e[-1] <= '9')
                        e--;
                    app_stack = strtoul(e, NULL, 10);
                }
            }
            if (pclose(p) != 0)
                seen = 0;
        }
        if (!seen) {
            printf("FAIL  no application-tick figure (%s did not run to the end)\n", app_image);
            verdict(0, "application tick worst (start-up included)", 0, BUDGET_APP_TICK_INSNS,
                    "insns");
            ok = 0;
        } else {
            int pa = verdict(app_worst <= BUDGET_APP_TICK_INSNS,
                             "application tick worst (start-up included)", app_worst,
                             BUDGET_APP_TICK_INSNS, "insns");
            printf("%s  application tick (dr_app_poll + dr_app_tick, CAN drain and codec "
                   "included), worst case, start-up included: %lu instructions (tick %lu), "
                   "budget %lu\n",
                   pa ? "PASS" : "FAIL", app_worst, worst_at, BUDGET_APP_TICK_INSNS);
            printf("info  application tick mean %lu instructions; worst dr_app_poll %lu, worst "
                   "dr_app_tick %lu at tick %lu (0: the start-up tick); 40-instruction "
                   "resolution\n",
                   mean, poll_worst, tick_worst, at);
            printf("info  stack high-water mark of the application image (main + interrupts): "
                   "%lu bytes\n",
                   app_stack);
            ok &= pa;
        }
    }

    /* 2. size report of the board image */
    snprintf(cmd, sizeof cmd, "'%s' --format=berkeley '%s'", size, board);
    printf("== %s\n", cmd);
    fflush(stdout);
    p = popen(cmd, "r");
    unsigned long text = 0, data = 0, bss = 0;
    int got = 0;
    if (p) {
        while (fgets(line, sizeof line, p)) {
            fputs(line, stdout);
            if (sscanf(line, "%lu %lu %lu", &text, &data, &bss) == 3)
                got = 1;
        }
        if (pclose(p) != 0)
            got = 0;
    }
    /* the board's stack reserve (a linker symbol: "00001000 A _stack_size") */
    unsigned long reserve = 0;
    int got_reserve = 0;
    if (nm && *nm) {
        snprintf(cmd, sizeof cmd, "'%s' '%s'", nm, board);
        p = popen(cmd, "r");
        if (p) {
            while (fgets(line, sizeof line, p)) {
                char kind, name[128];
                unsigned long v;
                if (sscanf(line, "%lx %c %127s", &v, &kind, name) == 3 &&
                    !strcmp(name, "_stack_size")) {
                    reserve = v;
                    got_reserve = 1;
                }
            }
            if (pclose(p) != 0)
                got_reserve = 0;
        }
    }
    if (!got) {
        printf("FAIL  no size report for the board image (%s)\n", board);
        verdict(0, "flash (text + data)", 0, BUDGET_FLASH, "bytes");
        ok = 0;
    } else {
        unsigned long flash = text + data, ram_board = data + bss;
        int pf = verdict(flash <= BUDGET_FLASH, "flash (text + data)", flash, BUDGET_FLASH,
                         "bytes");
        printf("%s  flash (text + data): %lu bytes = %.1f KB, budget 48 KB\n", pf ? "PASS" : "FAIL",
               flash, (double)flash / 1024.0);
        ok &= pf;
        /* the stack the board needs: the larger high-water mark of the two images (the
         * control tick of every read-out, and the whole application with its interrupts) */
        unsigned long hwm = stack_used > app_stack ? stack_used : app_stack;
        if (!got_reserve || reserve > ram_board || !hwm) {
            printf("FAIL  RAM: no stack reserve (_stack_size via %s) or no high-water mark\n",
                   nm ? nm : "?");
            verdict(0, "RAM (32x32 map, stack high-water mark)", 0, BUDGET_RAM, "bytes");
            ok = 0;
        } else {
            unsigned long ram = ram_board - reserve + hwm;
            int pr = verdict(ram <= BUDGET_RAM, "RAM (32x32 map, stack high-water mark)", ram,
                             BUDGET_RAM, "bytes");
            printf("%s  RAM (data + bss without the %lu B stack reserve, plus the stack's %lu B "
                   "high-water mark: benchmark image %lu B, application image %lu B): %lu bytes "
                   "= %.1f KB, budget 22 KB (32x32 map)\n",
                   pr ? "PASS" : "FAIL", reserve, hwm, stack_used, app_stack, ram,
                   (double)ram / 1024.0);
            printf("info  RAM the board image allocates (data + bss, the whole %lu B stack "
                   "reserve included): %lu bytes = %.1f KB\n",
                   reserve, ram_board, (double)ram_board / 1024.0);
            ok &= pr;
        }
    }
    fputs(g_summary, stdout);
    printf("%s\n", ok ? "bench_target: all budgets PASS" : "bench_target: some budget FAILS");
    return ok ? 0 : 1;
}
