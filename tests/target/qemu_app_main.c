/* qemu_app_main.c: the firmware application as the STM32 board runs it (firmware/app over
 * hal/cortexm's CAN head port, SysTick control loop at 1 kHz), on QEMU mps2-an386, against a
 * loopback CAN bus with two virtual ODrive drivers (an integer two-joint plant) and a virtual
 * head answering gaze requests with HEAD_FIXATION frames. Run by test_target_app (label
 * target): prints one line per check and "ALL PASS" or "FAILED n".
 *
 * What it covers on the emulated Cortex-M4 that the vectors do not: dr_app + dr_can (built
 * position-independent) + can_head + the SysTick loop + map save/load through hal storage,
 * linked as the board image links them. Not covered: the bxCAN and flash registers (QEMU has
 * no model of them). */
#include <string.h>

#include "firmware/app/fw_app.h"
#include "firmware/can/frames.h"
#include "firmware/can/odrive.h"
#include "firmware/can/odrive_proto.h"
#include "hal/cortexm/board/mps2_an386/mps2.h"
#include "hal/cortexm/can_head.h"
#include "hal/cortexm/crt.h"
#include "hal/cortexm/semihost.h"
#include "hal/cortexm/systick.h"
#include "tests/target/qemu_harness.h"

#define Q(num, den) DR_Q16_RATIO(num, den)
#define N_TICKS 6000u
#define QLEN 64u

/* ---- loopback bus: the firmware's port ---- */
typedef struct {
    hal_can_frame_t q[QLEN];
    uint32_t head, tail, dropped;
} fq_t;
static fq_t to_fw, from_fw;
static int fq_push(fq_t *q, const hal_can_frame_t *f)
{
    if (q->head - q->tail >= QLEN) {
        q->dropped++;
        return HAL_EAGAIN;
    }
    q->q[q->head++ % QLEN] = *f;
    return HAL_OK;
}
static int fq_pop(fq_t *q, hal_can_frame_t *f)
{
    if (q->head == q->tail)
        return 0;
    *f = q->q[q->tail++ % QLEN];
    return 1;
}
static int bus_send(void *ctx, const hal_can_frame_t *f)
{
    (void)ctx;
    return fq_push(&from_fw, f);
}
static int bus_recv(void *ctx, hal_can_frame_t *f)
{
    (void)ctx;
    return fq_pop(&to_fw, f);
}
static int bus_filters(void *ctx, const hal_can_filter_t *f, unsigned n)
{
    (void)ctx;
    (void)f;
    return n <= 28u ? HAL_OK : HAL_EINVAL;
}
static hal_can_state_t bus_state(void *ctx, hal_can_stats_t *s)
{
    (void)ctx;
    if (s)
        memset(s, 0, sizeof *s);
    return HAL_CAN_ACTIVE;
}
static const hal_can_ops_t bus_ops = { bus_send, bus_recv, bus_filters, bus_state, 0 };

/* ---- RAM storage: two slots ---- */
#define SLOT 24576u
static uint8_t slots[2][SLOT];
static uint32_t sto_size(void *ctx)
{
    (void)ctx;
    return SLOT;
}
static int sto_read(void *ctx, unsigned s, uint32_t off, void *buf, uint32_t len)
{
    (void)ctx;
    if (s > 1u || off > SLOT || len > SLOT - off)
        return HAL_EINVAL;
    memcpy(buf, &slots[s][off], len);
    return HAL_OK;
}
static int sto_erase(void *ctx, unsigned s)
{
    (void)ctx;
    if (s > 1u)
        return HAL_EINVAL;
    memset(slots[s], 0xFF, SLOT);
    return HAL_OK;
}
static int sto_write(void *ctx, unsigned s, uint32_t off, const void *buf, uint32_t len)
{
    (void)ctx;
    if (s > 1u || off > SLOT || len > SLOT - off)
        return HAL_EINVAL;
    memcpy(&slots[s][off], buf, len);
    return HAL_OK;
}
static int sto_sync(void *ctx, unsigned s)
{
    (void)ctx;
    return s > 1u ? HAL_EINVAL : HAL_OK;
}
static const hal_storage_ops_t sto_ops = { sto_size, sto_read, sto_erase, sto_write, sto_sync };

/* ---- virtual drivers and plant ---- */
typedef struct {
    uint32_t state_req;
    dr_nm_q16_t torque;
    uint32_t torque_frames, arm_frames, bad_frames;
    dr_nm_q16_t max_abs_torque;
    dr_rad_q16_t q;
    dr_radps_q16_t qd;
} drv_t;
static drv_t drv[2];

static void drivers_take(const hal_can_frame_t *f, uint32_t *ctrl_hb, uint32_t *ctrl_status,
                         uint32_t *gaze_frames, uint8_t *gaze_look)
{
    uint8_t node = 0;
    int m = dr_msg_find(f->id, &node);
    if (m == DR_MSG_CTRL_HEARTBEAT) {
        (*ctrl_hb)++;
        return;
    }
    if (m == DR_MSG_CTRL_STATUS_JOINTS || m == DR_MSG_CTRL_STATUS_ACT ||
        m == DR_MSG_CTRL_STATUS_TORQUE) {
        (*ctrl_status)++;
        return;
    }
    if (m == DR_MSG_GAZE_REQUEST) {
        uint32_t seq;
        if (dr_frm_gaze_decode(gaze_look, &seq, f) == DR_CAN_OK)
            (*gaze_frames)++;
        return;
    }
    if (node > 1u)
        return;
    drv_t *d = &drv[node];
    if (m == DR_MSG_ODRV_SET_AXIS_STATE) {
        uint32_t st;
        if (dr_odrv_decode_set_axis_state(&st, &node, f) == DR_CAN_OK) {
            d->state_req = st;
            d->arm_frames += st == DR_ODRV_AXIS_STATE_CLOSED_LOOP_CONTROL;
        } else {
            d->bad_frames++;
        }
    } else if (m == DR_MSG_ODRV_SET_INPUT_TORQUE) {
        dr_nm_q16_t t;
        if (dr_odrv_decode_set_input_torque(&t, &node, f) == DR_CAN_OK) {
            d->torque = t;
            d->torque_frames++;
            if (dr_abs32(t) > d->max_abs_torque)
                d->max_abs_torque = dr_abs32(t);
        } else {
            d->bad_frames++;
        }
    }
}

/* Semi-implicit Euler at 1 kHz, inertia 0.08 kg m^2, friction 0.4 N m s/rad. */
static void plant_step(void)
{
    for (unsigned j = 0; j < 2; j++) {
        drv_t *d = &drv[j];
        dr_nm_q16_t tau = d->state_req == DR_ODRV_AXIS_STATE_CLOSED_LOOP_CONTROL ? d->torque : 0;
        dr_nm_q16_t t = dr_q16_sub(tau, dr_q16_mul(Q(4, 10), d->qd));
        d->qd = dr_q16_add(d->qd, dr_q16_mul(dr_q16_mul(t, Q(25, 2)), Q(1, 1000)));
        d->q = dr_q16_add(d->q, dr_q16_mul(d->qd, Q(1, 1000)));
    }
}

static const dr_rad_q16_t targets[][2] = {
    { Q(30, 100), -Q(84, 100) }, { Q(60, 100), -Q(80, 100) }, { Q(90, 100), -Q(82, 100) },
};

/* ---- the firmware, wired as on the board ---- */
static hal_systick_t systick;
static hal_cm_head_t head;
static hal_can_t bus, can_app;
static hal_clock_t clk;
static hal_storage_t storage;
static hal_fix_t fix;
static hal_tlm_t tlm;
static hal_t hal;
static dr_core_cfg_t core_cfg;
static dr_app_cfg_t app_cfg;
static dr_app_t app;
static dr_map_t map_before;

void SysTick_Handler(void)
{
    hal_systick_isr(&systick);
}

/* Stack high-water mark (dr_qh_stack_*) against the board image's reserve
 * (board/stm32f407/stm32f407.ld). */
#define BOARD_STACK 4096u

int main(void)
{
    dr_qh_stack_paint();
    dr_core_cfg_default(&core_cfg);
    dr_app_cfg_default(&app_cfg);
    app_cfg.status_period_us = 0u;
    dr_qh_check(hal_systick_init(&systick, DR_MPS2_SYSCLK_HZ, core_cfg.control_hz) == HAL_OK,
                "SysTick at the control rate (Hz)", core_cfg.control_hz);
    clk = hal_systick_clock(&systick);
    bus = (hal_can_t){ &bus_ops, 0 };
    hal_cm_head_init(&head, &bus, &clk);
    can_app = hal_cm_head_can(&head);
    fix = hal_cm_head_fix(&head);
    tlm = hal_cm_head_tlm(&head);
    storage = (hal_storage_t){ &sto_ops, 0 };
    memset(slots, 0xFF, sizeof slots);
    hal = (hal_t){ .can = &can_app, .clock = &clk, .storage = &storage, .fix = &fix,
                   .tlm = &tlm, .log = 0 };
    drv[0].q = -Q(1231, 1000);
    drv[1].q = Q(2462, 1000);
    dr_qh_check(dr_app_init(&app, &app_cfg, &core_cfg, &hal) == 0, "dr_app_init", 0);
    dr_qh_check(dr_app_load_map(&app) < 0, "no map in empty storage (code)",
                (uint32_t)-dr_app_load_map(&app));

    uint32_t ctrl_hb = 0, ctrl_status = 0, gaze_frames = 0, fixations_sent = 0, n_target = 0;
    uint32_t worst_ticks = 0, worst_total_k = 0, seq = 0, worst_poll = 0, worst_tick = 0;
    uint32_t worst_tick_k = 0;
    uint64_t sum_ticks = 0;
    uint8_t look = 0xFF;
    int64_t fix_at = -1;
    hal_can_frame_t pending_fix;
    dr_mps2_timer_start();
    for (uint32_t k = 0; k < N_TICKS;) {
        __asm__ volatile("cpsid i" ::: "memory");
        if (systick.pending == 0u)
            __asm__ volatile("wfi");
        __asm__ volatile("cpsie i" ::: "memory");
        if (!hal_systick_take(&systick))
            continue;
        dr_us_t now = hal_systick_now_us(&systick);
        /* the bus side: drivers and head read what the firmware sent, the plant moves */
        hal_can_frame_t f;
        uint32_t gz_before = gaze_frames;
        while (fq_pop(&from_fw, &f))
            drivers_take(&f, &ctrl_hb, &ctrl_status, &gaze_frames, &look);
        plant_step();
        for (uint8_t j = 0; j < 2u; j++) {
            dr_odrv_estimates_t e = { drv[j].q, drv[j].qd };
            (void)dr_odrv_encode_estimates(&f, j, &e);
            (void)fq_push(&to_fw, &f);
            if (k % 10u == j) {
                dr_odrv_heartbeat_t hb = { 0, (uint8_t)(drv[j].state_req ? drv[j].state_req : 1u),
                                           0, 0 };
                (void)dr_odrv_encode_heartbeat(&f, j, &hb);
                (void)fq_push(&to_fw, &f);
            }
        }
        if (gaze_frames != gz_before) {
            hal_fixation_t fx = { 0 };
            fx.seq = ++seq;
            fx.confidence = Q(9, 10);
            if (look == HAL_GAZE_TARGET) {
                fx.kind = HAL_FIX_TARGET;
                fx.pan = targets[n_target % 3u][0];
                fx.tilt = targets[n_target % 3u][1];
                n_target++;
            } else {
                fx.kind = HAL_FIX_HAND;
                fx.pan = dr_clamp32(Q(278, 1000) + drv[0].q + Q(641, 1000), -Q(12, 10),
                                    Q(12, 10));
                fx.tilt = -Q(83, 100);
            }
            (void)dr_frm_fix_encode(&pending_fix, &fx);
            fix_at = (int64_t)k + 25;
        }
        if ((int64_t)k == fix_at) {
            (void)fq_push(&to_fw, &pending_fix);
            fixations_sent++;
        }
        /* the firmware, as the board's loop runs it */
        uint32_t t0 = dr_mps2_timer_ticks();
        dr_app_poll(&app, now);
        uint32_t t1 = dr_mps2_timer_ticks();
        dr_app_tick(&app, now);
        uint32_t t2 = dr_mps2_timer_ticks();
        if (t2 - t0 > worst_ticks) {
            worst_ticks = t2 - t0;
            worst_total_k = k;
        }
        if (t1 - t0 > worst_poll)
            worst_poll = t1 - t0;
        if (t2 - t1 > worst_tick) {
            worst_tick = t2 - t1;
            worst_tick_k = k;
        }
        sum_ticks += t2 - t0;
        k++;
    }

    dr_qh_check(drv[0].arm_frames > 0u && drv[1].arm_frames > 0u,
                "both drivers were asked for closed-loop control (frames)",
                drv[0].arm_frames + drv[1].arm_frames);
    dr_qh_check(drv[0].torque_frames > N_TICKS / 2u && drv[1].torque_frames > N_TICKS / 2u,
                "torque set points every tick once armed (shoulder frames)", drv[0].torque_frames);
    dr_qh_check(drv[0].bad_frames + drv[1].bad_frames == 0u, "every driver frame decodes", 0);
    dr_qh_check(drv[0].max_abs_torque <= core_cfg.safety.torque_max[0] &&
                    drv[1].max_abs_torque <= core_cfg.safety.torque_max[1],
                "torques within the limits (max |shoulder| mN m)",
                (uint32_t)(((int64_t)drv[0].max_abs_torque * 1000) >> 16));
    dr_qh_check(ctrl_hb >= 3u, "controller heartbeat frames", ctrl_hb);
    dr_qh_check(ctrl_status >= 3u * 50u, "controller status frames", ctrl_status);
    dr_qh_check(gaze_frames >= 3u, "gaze requests as CAN frames", gaze_frames);
    dr_qh_check(head.fix_frames == fixations_sent && fixations_sent >= 2u,
                "head fixations taken by the CAN head port", head.fix_frames);
    dr_qh_check(app.cnt.fix_accepted >= 2u, "fixations accepted by the core", app.cnt.fix_accepted);
    dr_qh_check(app.core.learn.trials >= 1u, "trials completed", app.core.learn.trials);
    dr_qh_check(app.core.faults == 0u, "no fault latched (faults)", app.core.faults);
    dr_qh_check(systick.overruns == 0u, "the loop kept up with SysTick (overruns)",
                systick.overruns);
    dr_qh_check(to_fw.dropped + from_fw.dropped == 0u, "no bus queue overflow", 0);
    hal_sh_puts("info dr_app_poll + dr_app_tick instructions (40-instruction resolution): mean ");
    dr_qh_put_u((uint32_t)(sum_ticks * 40u / N_TICKS));
    hal_sh_puts(" worst ");
    dr_qh_put_u(worst_ticks * 40u);
    hal_sh_puts(" (tick ");
    dr_qh_put_u(worst_total_k);
    hal_sh_puts(")");
    hal_sh_puts(" worst poll ");
    dr_qh_put_u(worst_poll * 40u);
    hal_sh_puts(" worst tick ");
    dr_qh_put_u(worst_tick * 40u);
    hal_sh_puts(" at tick ");
    dr_qh_put_u(worst_tick_k);
    hal_sh_puts("\n");

    memcpy(&map_before, &app.core.map, sizeof map_before);
    dr_qh_check(dr_app_save_map(&app) == 0, "map saved through hal storage", 0);
    memset(&app.core.map, 0, sizeof app.core.map);
    dr_qh_check(dr_app_load_map(&app) == 0, "map loaded back", 0);
    dr_qh_check(memcmp(&map_before, &app.core.map, sizeof map_before) == 0, "the same map",
                map_before.n_visited);
    dr_qh_check(dr_app_shutdown(&app, hal_systick_now_us(&systick)) > 0,
                "shutdown sends disarm frames", 0);
    uint32_t used = dr_qh_stack_used();
    dr_qh_check(used + 256u <= BOARD_STACK,
                "stack depth (bytes, main + interrupts) leaves 256 B of the board's 4 KB", used);

    dr_qh_finish();
}
