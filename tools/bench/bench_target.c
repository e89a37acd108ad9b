/* bench_target.c: the Cortex-M4 benchmark (not a test; see target.cmake).
 *
 * 1. Runs dr-qemu-bench.elf under
 *      qemu-system-arm -M mps2-an386 -icount shift=0 -semihosting-config enable=on,target=native
 *    (deterministic: one instruction = 1 ns of virtual time) and prints what it reports:
 *    instructions per control tick (mean, worst case with the map read-out and update included)
 *    for each read-out, and the read-outs alone.
 * 2. Runs arm-none-eabi-size on the board image devreach-stm32f407.elf: flash = text + data,
 *    RAM = data + bss (the stack reserve is in bss).
 * 3. Prints PASS/FAIL against the budgets: worst tick <= 2000 instructions, flash <= 48 KB,
 *    RAM <= 24 KB. The tick budget is judged on the firmware's default configuration
 *    (dr_core_cfg_default as it is, today the paper's nearest-cell read-out); every read-out
 *    gets its own line too, marked "over budget" when it is. Exit status 0 when every budget passes, 1
 *    otherwise, 2 on a usage error.
 * Also prints, as information, the whole application tick (dr_app_poll + dr_app_tick, CAN
 * decoding and encoding included) measured by the dr-qemu-app.elf target test image.
 * Usage: bench_target [--qemu PATH] [--image ELF] [--board ELF] [--size PATH] [--app-image ELF] */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define BUDGET_TICK_INSNS 2000UL
#define BUDGET_FLASH 49152UL
#define BUDGET_RAM 24576UL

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
    for (int i = 1; i < argc; i++) {
        if (i + 1 < argc && !strcmp(argv[i], "--qemu"))
            qemu = argv[++i];
        else if (i + 1 < argc && !strcmp(argv[i], "--image"))
            image = argv[++i];
        else if (i + 1 < argc && !strcmp(argv[i], "--board"))
            board = argv[++i];
        else if (i + 1 < argc && !strcmp(argv[i], "--size"))
            size = argv[++i];
        else if (i + 1 < argc && !strcmp(argv[i], "--app-image"))
            app_image = argv[++i];
        else {
            fprintf(stderr, "usage: %s [--qemu PATH] [--image ELF] [--board ELF] [--size PATH] "
                    "[--app-image ELF]\n",
                    argv[0]);
            return 2;
        }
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
    int done = 0, have_default = 0;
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
                             "info  control tick, worst case, readout %s: %lu instructions%s\n",
                             name, w, w <= BUDGET_TICK_INSNS ? "" : " (over budget)");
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
        ok = 0;
    } else {
        int pass = worst <= BUDGET_TICK_INSNS;
        printf("%s  control tick, worst case, default configuration (dr_core_cfg_default; map "
               "read-out and update included): %lu instructions, budget %lu\n",
               pass ? "PASS" : "FAIL", worst, BUDGET_TICK_INSNS);
        printf("info  control tick, worst case after the first tick (steady state), default: %lu "
               "instructions%s\n",
               later, later <= BUDGET_TICK_INSNS ? "" : " (over budget)");
        fputs(others, stdout);
        printf("info  stack used by the benchmark (every read-out; the board reserves 4096 B): "
               "%lu bytes\n",
               stack_used);
        ok &= pass;
    }

    /* 1b. the whole application tick (dr_app_poll + dr_app_tick: CAN decode/encode included),
     *     from the target test image that runs the app against virtual drivers (info only) */
    if (app_image && *app_image) {
        snprintf(cmd, sizeof cmd,
                 "'%s' -M mps2-an386 -icount shift=0,sleep=off -nographic -monitor none "
                 "-serial none -semihosting-config enable=on,target=native -kernel '%s'",
                 qemu, app_image);
        printf("== %s\n", cmd);
        fflush(stdout);
        p = popen(cmd, "r");
        int seen = 0;
        if (p) {
            while (fgets(line, sizeof line, p))
                if (!strncmp(line, "info dr_app_poll", 16)) {
                    printf("info  %s", line + 5);
                    seen = 1;
                }
            pclose(p);
        }
        if (!seen)
            printf("info  no application-tick figure (%s did not run)\n", app_image);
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
    if (!got) {
        printf("FAIL  no size report for the board image (%s)\n", board);
        ok = 0;
    } else {
        unsigned long flash = text + data, ram = data + bss;
        int pf = flash <= BUDGET_FLASH, pr = ram <= BUDGET_RAM;
        printf("%s  flash (text + data): %lu bytes = %.1f KB, budget 48 KB\n", pf ? "PASS" : "FAIL",
               flash, (double)flash / 1024.0);
        printf("%s  RAM (data + bss, stack included): %lu bytes = %.1f KB, budget 24 KB "
               "(32x32 map)\n",
               pr ? "PASS" : "FAIL", ram, (double)ram / 1024.0);
        ok &= pf & pr;
    }
    printf("%s\n", ok ? "bench_target: all budgets PASS" : "bench_target: some budget FAILS");
    return ok ? 0 : 1;
}
