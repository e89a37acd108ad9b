/* test_port_template.c: hal/template/port_template.c is a complete port: every op is there
 * and keeps the contract (CAN loopback with its filter and bounds, clock, two storage slots
 * with flash semantics, no fixations, telemetry), and the firmware app runs on it. */
#include <string.h>

#include "firmware/app/fw_app.h"
#include "hal/template/port_template.h"
#include "tests/testlib.h"

int main(void)
{
    static hal_tpl_t p;
    hal_t *h = hal_tpl_init(&p);
    /* every op of every service is provided (poll of CAN is optional) */
    CHECK(h->can->ops->send && h->can->ops->recv && h->can->ops->set_filters &&
          h->can->ops->state);
    CHECK(h->clock->ops->now_us && h->clock->ops->wait_until);
    CHECK(h->storage->ops->slot_size && h->storage->ops->read && h->storage->ops->erase &&
          h->storage->ops->write && h->storage->ops->sync);
    CHECK(h->fix->ops->poll);
    CHECK(h->tlm->ops->gaze_request && h->tlm->ops->arm_status && h->tlm->ops->trial &&
          h->tlm->ops->map_cell);
    CHECK(h->log->ops->write);

    /* can */
    hal_can_frame_t f = {.id = 0x123, .dlc = 2, .data = {1, 2}}, g;
    CHECK_EQ(hal_can_send(h->can, &f), HAL_OK);
    CHECK_EQ(hal_can_recv(h->can, &g), 1);
    CHECK(memcmp(&f, &g, sizeof f) == 0);
    CHECK_EQ(hal_can_recv(h->can, &g), 0);
    f.dlc = 9;
    CHECK_EQ(hal_can_send(h->can, &f), HAL_EINVAL);
    hal_can_filter_t flt[2] = {{0x100, 0x700}, {0, 0}};
    CHECK_EQ(hal_can_set_filters(h->can, flt, 2), HAL_EINVAL);
    CHECK_EQ(hal_can_set_filters(h->can, flt, 1), HAL_OK);
    f.dlc = 1;
    f.id = 0x200;
    hal_can_send(h->can, &f);
    CHECK_EQ(hal_can_recv(h->can, &g), 0);
    CHECK_EQ(hal_can_set_filters(h->can, NULL, 0), HAL_OK);
    for (unsigned i = 0; i < HAL_TPL_RXQ + 2; i++)
        hal_can_send(h->can, &f);
    hal_can_stats_t st;
    CHECK_EQ(hal_can_state(h->can, &st), HAL_CAN_ACTIVE);
    CHECK_EQ(st.rx_overrun, 2u);
    hal_can_poll(h->can, 0); /* NULL poll is allowed */

    /* clock */
    CHECK_EQ(hal_clock_now_us(h->clock), 0u);
    CHECK_EQ(hal_clock_wait_until(h->clock, 1000), HAL_OK);
    CHECK_EQ(hal_clock_now_us(h->clock), 1000u);

    /* storage */
    uint8_t b[4] = {0};
    CHECK_EQ(hal_storage_slot_size(h->storage), HAL_TPL_SLOT_SIZE);
    CHECK_EQ(hal_storage_write(h->storage, 1, 0, "\x0F\xF0", 2), HAL_OK);
    CHECK_EQ(hal_storage_read(h->storage, 1, 0, b, 2), HAL_OK);
    CHECK_EQ(b[0], 0x0F);
    CHECK_EQ(hal_storage_read(h->storage, 0, 0, b, 1), HAL_OK);
    CHECK_EQ(b[0], 0xFF);
    CHECK_EQ(hal_storage_write(h->storage, 1, HAL_TPL_SLOT_SIZE - 1, b, 2), HAL_EINVAL);
    CHECK_EQ(hal_storage_erase(h->storage, 2), HAL_EINVAL);
    CHECK_EQ(hal_storage_erase(h->storage, 1), HAL_OK);
    CHECK_EQ(hal_storage_sync(h->storage, 1), HAL_OK);

    /* fixation, telemetry, log */
    hal_fixation_t fx;
    CHECK_EQ(hal_fix_poll(h->fix, &fx, NULL), 0);
    CHECK_EQ(hal_tlm_gaze_request(h->tlm, 0, 1), HAL_OK);
    CHECK_EQ(p.tlm_count, 1u);
    hal_log(h->log, HAL_LOG_INFO, "template", 1);

    /* the firmware app accepts the port (no drivers: it will fault on the heartbeat) */
    static dr_core_cfg_t cc;
    static dr_app_t app;
    dr_app_cfg_t ac;
    dr_core_cfg_default(&cc);
    dr_app_cfg_default(&ac);
    CHECK_EQ(dr_app_init(&app, &ac, &cc, h), 0);
    for (int i = 0; i < 700; i++) {
        dr_us_t t = hal_clock_now_us(h->clock) + 1000u;
        hal_clock_wait_until(h->clock, t);
        dr_app_poll(&app, t);
        dr_app_tick(&app, t);
    }
    CHECK(app.core.faults & DR_FAULT_DRIVER_HEARTBEAT);
    CHECK_EQ(app.armed, 0);
    CHECK(p.tlm_count > 10u);
    return dr_test_end();
}
