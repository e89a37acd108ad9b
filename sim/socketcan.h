/* socketcan.h: a raw SocketCAN hal_can_t for devreach-sim (prefix sim_socketcan_): the
 * virtual drivers on a real or virtual Linux CAN interface (vcan0, can0). Non-blocking; error
 * frames are counted. hal/linux has the HAL's own port for the firmware; this one keeps the
 * simulator self-contained. */
#ifndef SIM_SOCKETCAN_H
#define SIM_SOCKETCAN_H

#include <stddef.h>

#include "hal/can.h"

typedef struct {
    int fd;
    hal_can_stats_t stats;
    hal_can_t port;   /* ops + ctx = this object */
} sim_socketcan_t;

/* Open interface iface: 0 and s->port ready, or -1 with a message in err. */
int sim_socketcan_open(sim_socketcan_t *s, const char *iface, char *err, size_t errlen);

/* Close the socket. */
void sim_socketcan_close(sim_socketcan_t *s);

#endif
