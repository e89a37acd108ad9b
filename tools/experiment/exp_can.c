/* exp_can.c: --can IFACE: the same experiment with devreach-fw and devreach-sim as separate
 * processes over SocketCAN and LCM udpm. This host has no SocketCAN; the check below gives a
 * clear error when the interface or the protocol family is missing (the hil tests run the two
 * processes in a VM). */
#include <errno.h>
#include <net/if.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

#include "tools/experiment/exp.h"

#ifndef PF_CAN
#define PF_CAN 29
#endif

/* 0 if IFACE exists and the kernel speaks CAN, else -1 with a one-line reason. */
static int check_iface(const char *iface)
{
    int s = socket(PF_CAN, SOCK_RAW, 1 /* CAN_RAW */);
    if (s < 0) {
        fprintf(stderr,
                "devreach-experiment: --can %s: this kernel has no SocketCAN (%s); run the "
                "in-process experiment (no --can) or use a machine or VM with vcan "
                "(tests/hil/hil-run)\n",
                iface, strerror(errno));
        return -1;
    }
    close(s);
    if (if_nametoindex(iface) == 0) {
        fprintf(stderr,
                "devreach-experiment: --can %s: no such interface (sudo ip link add dev %s type "
                "vcan && sudo ip link set %s up)\n",
                iface, iface, iface);
        return -1;
    }
    return 0;
}

int exp_run_can(const exp_opts_t *o, exp_run_t *r)
{
    (void)r;
    if (check_iface(o->can_iface) != 0)
        return -1;
    fprintf(stderr,
            "devreach-experiment: --can %s: the two-process experiment is not implemented yet; "
            "run %s/tools/fw/devreach-fw and %s/sim/devreach-sim by hand (README) or use the "
            "in-process experiment\n",
            o->can_iface, o->bin_dir, o->bin_dir);
    return -1;
}
