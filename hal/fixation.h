/* fixation.h: the fixation input contract: the head tells the firmware where it looks.
 *
 * A fixation is the head's joint angles (pan, tilt) while the eyes fixate the target or the
 * hand (paper section 3, Eq. 10: the map's input q is the head joint vector). The port converts
 * from its wire format (LCM devreach_fixation_t, or devreach's CAN fixation frame) and rejects
 * non-finite values before they reach the core; the core rejects stale, out-of-order and
 * out-of-range ones (firmware/core.c). Ports: hal/linux/lcm_port.c, hal/inproc/fixq.c,
 * hal/cortexm (CAN frames). */
#ifndef HAL_FIXATION_H
#define HAL_FIXATION_H

#include <stdint.h>

#include "common/fixed.h"
#include "hal/status.h"

typedef enum { HAL_FIX_TARGET = 0, HAL_FIX_HAND = 1 } hal_fix_kind_t;

typedef struct {
    dr_us_t t_us;          /* when the image was taken, on the sender's clock (us) */
    uint32_t seq;          /* sender's sequence number, +1 per fixation */
    uint8_t kind;          /* hal_fix_kind_t */
    dr_rad_q16_t pan;      /* head pan angle (rad) */
    dr_rad_q16_t tilt;     /* head tilt angle (rad) */
    dr_q16_t confidence;   /* [0, 1]: share of the blob's receptors seen */
} hal_fixation_t;

typedef struct hal_fix_ops {
    /* Take one fixation: 1 when *out was filled, 0 when none waits, < 0 on error. A port
     * that dropped malformed input counts it in *rejected (may be NULL) and returns 0. */
    int (*poll)(void *ctx, hal_fixation_t *out, uint32_t *rejected);
} hal_fix_ops_t;

typedef struct hal_fix {
    const hal_fix_ops_t *ops;
    void *ctx;
} hal_fix_t;

/* Poll for one fixation (see hal_fix_ops_t.poll). */
static inline int hal_fix_poll(hal_fix_t *f, hal_fixation_t *out, uint32_t *rejected)
{
    return f->ops->poll(f->ctx, out, rejected);
}

#endif
