/* qemu_flash_main.c: the flash slots (hal/cortexm/flash_f4.c) and the map persistence of the
 * core through them (firmware/persist.c), on QEMU mps2-an386, against a model of the STM32F4
 * flash interface (RM0090 section 3) whose two "sectors" are RAM buffers. The driver takes
 * the interface's base address and the slot addresses from its configuration, so it runs
 * unchanged. Run by test_target_flash (label target): one line per check, then "ALL PASS" or
 * "FAILED n".
 *
 * The model (run from a 100 kHz SysTick interrupt while the driver polls): KEY2 in KEYR
 * clears CR.LOCK; SR's EOP/error flags are write-1-to-clear (bit 31, reserved, marks the
 * model's last image: a driver write clears it); CR.STRT with SER erases the sector CR.SNB
 * names (0xFF) and raises EOP; a program operation (CR.PG) raises EOP once per cleared SR.
 * Injected faults: a write-protection error on erase, a programming sequence error on the
 * k-th program operation (a torn write). RAM is not flash: programming cannot only clear bits
 * here, which is why the driver refuses to program a byte that is not erased. */
#include <string.h>

#include "firmware/core.h"
#include "firmware/persist.h"
#include "hal/cortexm/board/mps2_an386/mps2.h"
#include "hal/cortexm/crt.h"
#include "hal/cortexm/flash_f4.h"
#include "hal/cortexm/semihost.h"
#include "tests/target/qemu_harness.h"

/* ---- the model ---- */
#define SLOT 20480u
static volatile uint32_t fregs[8] __attribute__((aligned(16)));
static uint8_t sector_mem[2][SLOT] __attribute__((aligned(4)));
#define ACR fregs[0]
#define KEYR fregs[1]
#define SR fregs[3]
#define CR fregs[4]
#define MARK 0x80000000u
#define EOP 0x1u
#define WRPERR 0x10u
#define PGSERR 0x80u
#define ERRS 0xF2u

static struct {
    uint32_t sr;            /* the model's flags */
    uint32_t erases, programs, x8, x32, unlocks, bad_sector;
    uint32_t fail_erase;    /* 1: the next erase reports WRPERR */
    uint32_t fail_program_at; /* program operation number that fails (0: none) */
} M;

static void model(void)
{
    if (KEYR == 0xCDEF89ABu) { /* KEY1 then KEY2: the last write is what the model sees */
        CR &= ~0x80000000u;
        KEYR = 0u;
        M.unlocks++;
    }
    uint32_t sr = SR;
    if (!(sr & MARK)) /* the driver wrote SR: clear the flags it wrote 1 to */
        M.sr &= ~(sr & (EOP | ERRS));
    uint32_t cr = CR;
    if ((cr & 0x10000u) && (cr & 0x2u)) { /* STRT + SER */
        uint32_t snb = (cr >> 3) & 0xFu;
        if (M.fail_erase) {
            M.fail_erase = 0;
            M.sr |= WRPERR;
        } else if (snb == 10u || snb == 11u) {
            memset(sector_mem[snb - 10u], 0xFF, SLOT);
            M.erases++;
            if (cr & 0x01000000u)
                M.sr |= EOP;
        } else {
            M.bad_sector++;
            M.sr |= PGSERR;
        }
        CR = cr & ~0x10000u;
    } else if ((cr & 0x1u) && !(M.sr & (EOP | ERRS))) { /* PG: one operation per clear */
        M.programs++;
        if (((cr >> 8) & 3u) == 0u)
            M.x8++;
        else if (((cr >> 8) & 3u) == 2u)
            M.x32++;
        if (M.fail_program_at && M.programs == M.fail_program_at)
            M.sr |= PGSERR;
        else if (cr & 0x01000000u)
            M.sr |= EOP;
    }
    SR = M.sr | MARK;
}

void SysTick_Handler(void)
{
    model();
}

/* ---- tests ---- */
static hal_flash_f4_t fl;
static dr_core_cfg_t ccfg;
static dr_core_t core;
static dr_map_t map_a, map_b;

int main(void)
{
    (*(volatile uint32_t *)0xE000E014u) = DR_MPS2_SYSCLK_HZ / 100000u - 1u;
    (*(volatile uint32_t *)0xE000E018u) = 0u;
    (*(volatile uint32_t *)0xE000E010u) = 7u;
    CR = 0x80000000u; /* reset: locked */
    SR = MARK;
    memset(sector_mem, 0x5A, sizeof sector_mem);

    hal_flash_f4_cfg_t cfg;
    hal_flash_f4_cfg_default(&cfg);
    dr_qh_check(cfg.ctrl == 0x40023C00u && cfg.addr[0] == 0x080C0000u && cfg.sector[1] == 11u,
                "defaults: FLASH at 0x40023C00, slots in sectors 10 and 11", cfg.slot_size);
    cfg.ctrl = (uint32_t)(uintptr_t)fregs;
    cfg.addr[0] = (uint32_t)(uintptr_t)sector_mem[0];
    cfg.addr[1] = (uint32_t)(uintptr_t)sector_mem[1];
    cfg.slot_size = SLOT;
    hal_flash_f4_init(&fl, &cfg);
    hal_storage_t st = hal_flash_f4_port(&fl);
    dr_qh_check(hal_storage_slot_size(&st) == SLOT, "slot size", SLOT);

    /* erase */
    dr_qh_check(hal_storage_erase(&st, 0) == HAL_OK, "erase slot 0", 0);
    int erased = 1;
    for (uint32_t i = 0; i < SLOT; i++)
        erased &= sector_mem[0][i] == 0xFFu;
    dr_qh_check(erased && M.erases == 1u && sector_mem[1][0] == 0x5Au,
                "sector 10 erased, sector 11 untouched", M.erases);
    dr_qh_check((CR & 0x80000000u) != 0u, "locked again after the erase", CR);
    dr_qh_check(M.unlocks == 1u, "unlocked with the key sequence", M.unlocks);
    dr_qh_check(hal_storage_erase(&st, 2) == HAL_EINVAL, "slot 2 is HAL_EINVAL", 0);

    /* program: bytes where unaligned, words where aligned; read back */
    static const uint8_t data[11] = { 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11 };
    uint32_t x8 = M.x8, x32 = M.x32;
    dr_qh_check(hal_storage_write(&st, 0, 3, data, 11) == HAL_OK, "write 11 bytes at offset 3", 0);
    dr_qh_check(M.x8 - x8 == 3u && M.x32 - x32 == 2u,
                "1 byte, 2 words, 2 bytes programmed (x8 ops)", M.x8 - x8);
    uint8_t back[11];
    dr_qh_check(hal_storage_read(&st, 0, 3, back, 11) == HAL_OK && memcmp(back, data, 11) == 0,
                "read back the same bytes", back[10]);
    dr_qh_check(hal_storage_write(&st, 0, 4, data, 4) == HAL_EIO,
                "programming over written bytes is HAL_EIO", 0);
    dr_qh_check(hal_storage_write(&st, 0, SLOT - 2u, data, 3) == HAL_EINVAL,
                "past the slot: HAL_EINVAL", 0);
    dr_qh_check(hal_storage_read(&st, 1, SLOT, back, 1) == HAL_EINVAL,
                "read past the slot: HAL_EINVAL", 0);
    dr_qh_check(hal_storage_sync(&st, 0) == HAL_OK, "sync", 0);

    /* injected faults */
    M.fail_erase = 1;
    dr_qh_check(hal_storage_erase(&st, 1) == HAL_EIO, "a write-protection error on erase: HAL_EIO",
                0);
    dr_qh_check(hal_storage_erase(&st, 1) == HAL_OK, "the next erase works", 0);
    M.fail_program_at = M.programs + 2u;
    dr_qh_check(hal_storage_write(&st, 1, 0, data, 8) == HAL_EIO, "a failing program: HAL_EIO", 0);
    M.fail_program_at = 0;
    dr_qh_check(fl.errors == 3u, "errors counted (not erased, erase, program)", fl.errors);

    /* the core's map through persist: save, load, alternate slots, a torn save keeps the last */
    dr_core_cfg_default(&ccfg);
    dr_qh_check(dr_persist_size(&ccfg.map) <= SLOT, "a 32x32 map fits a slot (bytes)",
                dr_persist_size(&ccfg.map));
    (void)dr_core_init(&core, &ccfg);
    for (int k = 0; k < 40; k++) {
        dr_act_q16_t c[4] = { 10000 + 500 * k, 20000, 15000 - 200 * k, 20000 };
        (void)dr_learn_rule_update(&core.map, &ccfg.map, DR_Q16_RATIO(k - 20, 20),
                            -DR_Q16_RATIO(50 + k, 100), c);
    }
    (void)hal_storage_erase(&st, 0);
    (void)hal_storage_erase(&st, 1);
    uint32_t gen = 0;
    dr_qh_check(dr_persist_load(&map_a, &ccfg.map, &st, &gen) == DR_EPERSIST_EMPTY,
                "both slots erased: EMPTY", 0);
    dr_qh_check(dr_persist_save(&st, &ccfg.map, &core.map, &gen) == 0, "save (generation)", gen);
    memset(&map_a, 0, sizeof map_a);
    uint32_t g2 = 0;
    dr_qh_check(dr_persist_load(&map_a, &ccfg.map, &st, &g2) == 0 && g2 == gen, "load it back", g2);
    uint32_t diff_c = 0, diff_near = 0, diff_gaze = 0;
    for (unsigned i = 0; i < DR_MAP_MAX_CELLS; i++) {
        const dr_map_cell_t *x = &map_a.cell[i], *y = &core.map.cell[i];
        diff_c += memcmp(x->c, y->c, sizeof x->c) != 0 || x->visits != y->visits;
        diff_gaze += x->gaze[0] != y->gaze[0] || x->gaze[1] != y->gaze[1];
    }
    /* the read-outs (what the arm does), at every cell centre, in every mode */
    for (uint16_t i = 0; i < ccfg.map.n_pan * ccfg.map.n_tilt; i++)
        for (uint8_t mode = 0; mode < 3u; mode++) {
            dr_rad_q16_t pan, tilt;
            dr_act_q16_t ca[4], cb[4];
            dr_map_cell_center(&pan, &tilt, &ccfg.map, i);
            int ra = dr_map_read_with(ca, &map_a, &ccfg.map, pan, tilt, mode);
            int rb = dr_map_read_with(cb, &core.map, &ccfg.map, pan, tilt, mode);
            diff_near += ra != rb || memcmp(ca, cb, sizeof ca) != 0;
        }
    dr_qh_check(diff_c == 0u && map_a.n_visited == core.map.n_visited,
                "the same activations and visit counts (visited cells)", map_a.n_visited);
    dr_qh_check(diff_gaze == 0u, "the same mean gazes (cells differing)", diff_gaze);
    dr_qh_check(diff_near == 0u, "the same read-outs at every cell centre, every mode (differing)",
                diff_near);
    memcpy(&map_b, &core.map, sizeof map_b); /* generation 1's map */
    dr_act_q16_t c[4] = { 60000, 1000, 1000, 3000 };
    (void)dr_learn_rule_update(&core.map, &ccfg.map, 0, -DR_Q16_RATIO(1, 2), c);
    uint32_t e0 = M.erases;
    dr_qh_check(dr_persist_save(&st, &ccfg.map, &core.map, &gen) == 0 && gen == 2u,
                "a second save (generation)", gen);
    dr_qh_check(M.erases == e0 + 1u, "one sector erased per save", M.erases - e0);
    /* torn third save: fail a program operation in the middle */
    M.fail_program_at = M.programs + 300u;
    (void)dr_learn_rule_update(&core.map, &ccfg.map, DR_Q16_RATIO(1, 2), -DR_Q16_RATIO(1, 2), c);
    dr_qh_check(dr_persist_save(&st, &ccfg.map, &core.map, &gen) == DR_EPERSIST_IO,
                "a torn save reports DR_EPERSIST_IO", 0);
    M.fail_program_at = 0;
    memset(&map_a, 0, sizeof map_a);
    dr_qh_check(dr_persist_load(&map_a, &ccfg.map, &st, &g2) == 0 && g2 == 2u,
                "after the torn save the last good map loads (generation)", g2);
    (void)map_b;

    dr_qh_finish();
}
