/* drivers.h: virtual ODrive motor drivers (prefix sim_drv_), one per joint, speaking ODrive
 * "CANSimple" exactly as a board does: standard ids node << 5 | cmd, little-endian payloads,
 * IEEE float32 fields written with memcpy of a float (only the constants of
 * firmware/can/odrive_proto.h are shared with the firmware, not its integer codec).
 *
 * Protocol 0.6 (default) or 0.5 (cfg.version), as ODrive's firmware treats the commands:
 * Host -> driver: Set_Axis_State (u32 at bytes 0-3; DLC 8 from devreach, 4 accepted),
 * Set_Controller_Mode (DLC 8), Set_Input_Torque (f32 N m, DLC 4..8), Clear_Errors (any DLC),
 * Estop (DLC 0), Reboot, Set_Absolute_Position (0.6, f32 turns), RTR Get_Encoder_Estimates,
 * RTR Get_Version (0.6; 0.5 has none and stays silent).
 * Driver -> host: Heartbeat (DLC 8; 0.6: u32 axis_error, u8 axis_state, u8 procedure_result,
 * bit 48 trajectory done; 0.5: u32 axis_error, u8 axis_state, motor/encoder/controller error
 * flags at bits 40/48/56, trajectory done at bit 63) at drivers.heartbeat_rate_hz,
 * Get_Encoder_Estimates (DLC 8: f32 pos turns, f32 vel turns/s) at drivers.encoder_rate_hz,
 * Get_Version (0.6) on request.
 *
 * Axis: IDLE until Set_Axis_State(CLOSED_LOOP_CONTROL) (refused while an error is latched);
 * the torque reaches the joint only in CLOSED_LOOP_CONTROL with control mode TORQUE, clamped to
 * the axis limit. Errors latch until Clear_Errors (or a reboot). Command watchdog, as ODrive's:
 * every frame addressed to the axis feeds it; in closed loop, none for drivers.watchdog_ms
 * latches WATCHDOG_TIMER_EXPIRED (0.6 0x01000000, 0.5 0x800) and drops to IDLE. Estop latches
 * ESTOP_REQUESTED (0.6 0x02000000, 0.5 0x4000). Reboot (or sim_drv_reboot): silent for
 * reboot_us, then IDLE with no error. Bad frames (short DLC, NaN or infinite torque, unknown
 * command) are counted, never applied.
 *
 * Fault injection (sim_inj_*, devreach-sim --inject, sim/README.md): a schedule of faults in
 * simulated time, each on one node or on every driver of the bank, fired by sim_drv_bank_poll.
 * As a board would: estop (as the Estop command), reboot (as the Reboot command),
 * error:BITS (ODriveError bits latch, the axis drops to IDLE; until Clear_Errors),
 * state:N (the axis enters axis state N, torque off, no error, until the host requests a
 * state). As a bus that lies (the heartbeats go on untouched): jump:TURNS (the estimates are
 * offset by TURNS from then on), freeze:S (the same estimate payload, again and again, for S
 * s), wrong-node[:ID] (the estimates go out under node id ID, default the other joint's),
 * burst:S (the estimates are held back for S s, then all sent at once). */
#ifndef SIM_DRIVERS_H
#define SIM_DRIVERS_H

#include <stddef.h>
#include <stdint.h>

#include "firmware/can/odrive_proto.h"
#include "hal/can.h"
#include "sim/plant.h"

/* ODrive 0.6 ODriveError bit raised by Estop (not in odrive_proto.h, which lists only what the
 * firmware reads). */
#define SIM_DRV_ERROR_ESTOP_REQUESTED 0x02000000u
/* Default reboot time (a board's boot to its first heartbeat). */
#define SIM_DRV_REBOOT_US 1000000u

typedef struct {
    uint8_t node;             /* CAN node id */
    double torque_limit_nm;   /* |torque| applied at most */
    uint32_t enc_period_us;   /* encoder estimates period */
    uint32_t hb_period_us;    /* heartbeat period */
    uint32_t watchdog_us;     /* command watchdog (0: off) */
    double encoder_cpr;       /* counts per joint turn (0: exact) */
    uint8_t version;          /* DR_ODRV_V06 (0: taken as 0.6) or DR_ODRV_V05 */
    uint32_t reboot_us;       /* silent this long after a reboot (0: SIM_DRV_REBOOT_US) */
} sim_drv_cfg_t;

typedef struct {
    uint32_t rx;              /* frames addressed to this node */
    uint32_t tx;              /* frames sent */
    uint32_t tx_dropped;      /* send refused by the port */
    uint32_t torque_cmds;     /* Set_Input_Torque accepted */
    uint32_t rejected;        /* wrong DLC, non-finite value, unknown state */
    uint32_t unknown;         /* unknown or unsupported command ids */
    uint32_t clamped;         /* torque commands clamped to the limit */
    uint32_t refused;         /* closed loop requested while an error was latched */
    uint32_t watchdog_trips;
    uint32_t clears;          /* Clear_Errors taken */
    uint32_t reboots;
    uint32_t version_answers; /* Get_Version answers sent */
} sim_drv_stats_t;

/* Fault-injection kinds (see the top of this file). */
typedef enum {
    SIM_INJ_NONE = 0,
    SIM_INJ_ESTOP,
    SIM_INJ_REBOOT,
    SIM_INJ_ERROR,      /* arg_u: ODriveError bits */
    SIM_INJ_STATE,      /* arg_u: axis state */
    SIM_INJ_JUMP,       /* arg: turns */
    SIM_INJ_FREEZE,     /* arg: seconds */
    SIM_INJ_WRONG_NODE, /* arg_u: node id (SIM_INJ_OTHER_NODE: the other joint's) */
    SIM_INJ_BURST,      /* arg: gap (seconds) */
    SIM_INJ_N_KINDS
} sim_inj_kind_t;

/* wrong-node without an id: the other joint's node id. */
#define SIM_INJ_OTHER_NODE 0xFFFFFFFFu
/* Injections a bank holds. */
#define SIM_INJ_MAX 16
/* Estimate frames one driver holds back during a burst's gap (more are dropped, counted). */
#define SIM_DRV_HELD_MAX 256

/* One scheduled fault. */
typedef struct {
    uint8_t kind;             /* sim_inj_kind_t */
    int16_t node;             /* node id it hits; -1: every driver of the bank */
    dr_us_t at_us;            /* simulated time it fires */
    uint32_t arg_u;           /* error bits, axis state or node id (see the kinds) */
    double arg;               /* turns or seconds (see the kinds) */
    uint8_t fired;            /* 1 once fired (sim_drv_bank_poll) */
} sim_inj_t;

/* What a lying bus does to one driver's estimates now. */
typedef struct {
    double jump_turns;        /* added to every estimate */
    dr_us_t freeze_until_us;  /* frozen until then */
    uint8_t freezing, have_frozen;
    uint8_t frozen[8];        /* the payload repeated */
    uint8_t wrong_node_on;
    uint8_t wrong_node;       /* the node id the estimates go out with */
    uint8_t holding;          /* a burst's gap is under way */
    dr_us_t hold_until_us;
    uint16_t n_held;
    hal_can_frame_t held[SIM_DRV_HELD_MAX];
    uint32_t lied;            /* estimate frames altered, held back or re-addressed */
    uint32_t held_dropped;    /* held frames beyond SIM_DRV_HELD_MAX */
} sim_drv_lie_t;

typedef struct {
    sim_drv_cfg_t cfg;
    uint32_t axis_state;      /* DR_ODRV_AXIS_STATE_* */
    uint32_t axis_error;      /* latched ODriveError bits */
    uint32_t control_mode, input_mode;
    double torque_cmd_nm;     /* last accepted, clamped command */
    dr_us_t last_cmd_us;      /* when the watchdog was last fed */
    dr_us_t next_enc_us, next_hb_us;
    uint8_t enc_requested;    /* an RTR asked for estimates */
    uint8_t cmd_since_step;   /* a torque command arrived since the last physics step */
    uint8_t ver_requested;    /* an RTR asked for the version */
    dr_us_t silent_until_us;  /* rebooting: no frames, no commands until then */
    uint8_t rebooting;
    double pos_offset_turns;  /* Set_Absolute_Position: reported = joint turns + offset */
    double last_turns;        /* joint turns of the last estimate (for Set_Absolute_Position) */
    sim_drv_lie_t lie;        /* fault injection: the bus lies about this driver */
    sim_drv_stats_t stats;
} sim_drv_t;

/* The drivers of both joints on one port (one SocketCAN socket or one in-process bus node). */
typedef struct {
    sim_drv_t drv[SIM_N_JOINTS];
    hal_can_t *can;
    uint32_t foreign;         /* frames for other nodes, ignored */
    sim_inj_t inj[SIM_INJ_MAX]; /* fault injections scheduled (sim_drv_bank_inject) */
    unsigned n_inj, n_fired;
} sim_drv_bank_t;

/* Driver configuration of joint j from the plant's [drivers] section. */
void sim_drv_cfg_from_plant(sim_drv_cfg_t *cfg, const sim_plant_t *p, int j);

/* Reset one driver: IDLE, no error, zero torque; first frames due at now_us. */
void sim_drv_init(sim_drv_t *d, const sim_drv_cfg_t *cfg, dr_us_t now_us);

/* Handle one frame addressed to d's node (the caller checked the node id) at now_us. */
void sim_drv_handle(sim_drv_t *d, const hal_can_frame_t *f, dr_us_t now_us);

/* Reboot the driver at now_us (a power glitch, or the Reboot command): silent for
 * cfg.reboot_us, then IDLE with no error. */
void sim_drv_reboot(sim_drv_t *d, dr_us_t now_us);

/* Watchdog check at now_us: trips when the axis is in closed loop and starving. */
void sim_drv_tick(sim_drv_t *d, dr_us_t now_us);

/* The torque the axis applies now (N m): the command in closed loop + torque mode, else 0. */
double sim_drv_torque(const sim_drv_t *d);

/* Encode this driver's heartbeat into *f (the layout of its protocol version). */
void sim_drv_heartbeat_frame(const sim_drv_t *d, hal_can_frame_t *f);

/* Encode encoder estimates for joint angle q (rad) and speed qd (rad/s) into *f: turns =
 * rad / 2 pi, quantised to cfg.encoder_cpr. */
void sim_drv_estimates_frame(const sim_drv_t *d, hal_can_frame_t *f, double q_rad,
                             double qd_radps);

/* next_us += period_us once now_us has reached it; a driver that fell more than a period behind
 * resynchronises to now_us + period_us (the periodic estimate and heartbeat deadlines). */
void sim_drv_advance_due(dr_us_t *next_us, uint32_t period_us, dr_us_t now_us);

/* The ODrive node a received frame addresses: id >> 5 of an 11-bit data frame, or -1 for an
 * extended-id frame or an id above 0x7FF (not ODrive's CANSimple: the bank counts it foreign). */
int sim_drv_frame_node(const hal_can_frame_t *f);

/* Send f on can (none: 0) for driver d, counted in d's stats: tx when the port took it (1),
 * tx_dropped when it did not (0). */
int sim_drv_send(hal_can_t *can, sim_drv_t *d, const hal_can_frame_t *f);

/* Bank: both drivers from plant p on port can, at now_us. */
void sim_drv_bank_init(sim_drv_bank_t *b, const sim_plant_t *p, hal_can_t *can, dr_us_t now_us);

/* Fire the injections due at now_us, take every waiting frame from the port and dispatch it,
 * then run the watchdogs. Returns the number of frames taken. */
int sim_drv_bank_poll(sim_drv_bank_t *b, dr_us_t now_us);

/* Joint torques the drivers apply (N m). */
void sim_drv_bank_torque(const sim_drv_bank_t *b, double tau_nm[SIM_N_JOINTS]);

/* Send what is due at now_us: encoder estimates (period or RTR; as the injected lies alter,
 * hold back or re-address them) and heartbeats. Returns the number of frames sent. */
int sim_drv_bank_publish(sim_drv_bank_t *b, dr_us_t now_us, const double q_rad[SIM_N_JOINTS],
                         const double qd_radps[SIM_N_JOINTS]);

/* Parse one injection "KIND@SECONDS[:NODE]" (KIND: estop, reboot, error:BITS, state:N,
 * jump:TURNS, freeze:S, wrong-node[:ID], burst:S; BITS and ID decimal or 0x hex; NODE 0..63,
 * omitted: every driver, except wrong-node, which needs one) into *out: 0, or -1 with the
 * reason in err. */
int sim_inj_parse(sim_inj_t *out, const char *spec, char *err, size_t err_n);

/* The name of an injection kind ("estop", "error", ...; "?" for none). */
const char *sim_inj_kind_name(int kind);

/* Schedule *inj on bank b: 0, or -1 when SIM_INJ_MAX are scheduled or its node is none of
 * the bank's drivers. */
int sim_drv_bank_inject(sim_drv_bank_t *b, const sim_inj_t *inj);

/* Apply one injection to driver d now (what sim_drv_bank_poll does when it is due); other is
 * the node id of the other joint (wrong-node's default). */
void sim_drv_inject(sim_drv_t *d, const sim_inj_t *inj, uint8_t other, dr_us_t now_us);

/* 1 when every axis in closed loop got a torque command since the last call (lockstep gate);
 * clears the marks. With no axis in closed loop, returns 1. */
int sim_drv_bank_commands_in(sim_drv_bank_t *b);

#endif
