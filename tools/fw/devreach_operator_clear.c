/* devreach_operator_clear.c: devreach-operator-clear, the operator's clear of the faults that
 * devreach leaves latched for a person (docs/odrive.md, "Recovery"): one
 * devreach.operator_clear_t on DEVREACH_OPERATOR_CLEAR. devreach-fw takes it (unless started
 * with --no-lcm-clear); devreach-bridge forwards it to the board as the OPERATOR_CLEAR frame.
 *
 *   devreach-operator-clear [--lcm URL] [--joints MASK]
 *
 * Exit 0 sent, 1 LCM could not be opened or the publish failed, 2 bad flags. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "devreach_operator_clear_t.h"
#include "hal/linux/clock_posix.h"
#include "hal/linux/lcm_port.h"

#define PROG "devreach-operator-clear"

static void usage(FILE *f)
{
    fprintf(f,
            "usage: " PROG " [--lcm URL] [--joints MASK]\n"
            "Clear the faults devreach-fw leaves latched for an operator (estop, over-temperature,\n"
            "DC-bus over-voltage, a joint past its limit: docs/odrive.md), on LCM channel\n"
            HAL_LCM_CH_OPERATOR_CLEAR ". devreach-fw sends Clear_Errors to the drivers, clears\n"
            "its own faults and re-arms; its log says 'operator clear'.\n"
            "  --lcm URL      LCM provider (default: $LCM_DEFAULT_URL or LCM's default)\n"
            "  --joints MASK  the drivers to clear: bit j for joint j (1 shoulder, 2 elbow, 3 both;\n"
            "                 0x.. accepted); default all\n"
            "  --help         this text\n"
            "The same on the CAN bus (a board without LCM): cansend IFACE 206#4452434CFF000000\n");
}

int main(int argc, char **argv)
{
    const char *url = NULL;
    int joints = DEVREACH_OPERATOR_CLEAR_T_ALL;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            usage(stdout);
            return 0;
        } else if (!strcmp(a, "--lcm") && v) {
            url = v;
            i++;
        } else if (!strcmp(a, "--joints") && v) {
            char *end;
            long m = strtol(v, &end, 0);
            if (*end || end == v || m < 1 || m >= (1L << DR_N_JOINTS)) {
                fprintf(stderr, PROG ": --joints wants a mask 1..%ld, got '%s'\n",
                        (1L << DR_N_JOINTS) - 1, v);
                return 2;
            }
            joints = (int)m;
            i++;
        } else {
            fprintf(stderr, PROG ": %s '%s' (try --help)\n",
                    (!strcmp(a, "--lcm") || !strcmp(a, "--joints")) ? "a value is missing after"
                                                                   : "unknown flag",
                    a);
            return 2;
        }
    }
    lcm_t *lcm = lcm_create(url);
    if (!lcm) {
        fprintf(stderr, PROG ": cannot open LCM '%s'\n", url ? url : "(default)");
        return 1;
    }
    devreach_operator_clear_t m = {.utime = hal_clock_posix_now_us64(), .joints = (int8_t)joints};
    int rc = devreach_operator_clear_t_publish(lcm, HAL_LCM_CH_OPERATOR_CLEAR, &m);
    lcm_destroy(lcm);
    if (rc != 0) {
        fprintf(stderr, PROG ": publishing on " HAL_LCM_CH_OPERATOR_CLEAR " failed\n");
        return 1;
    }
    if (joints < 0)
        fprintf(stderr, PROG ": sent (every joint)\n");
    else
        fprintf(stderr, PROG ": sent (joints 0x%02x)\n", (unsigned)joints);
    return 0;
}
