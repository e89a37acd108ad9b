/* exp_can.h: the parts of --can (exp_can.c: devreach-fw and devreach-sim as two processes over
 * SocketCAN) that the tests reach: the simulator's reaches CSV read back, the starting map. */
#ifndef EXP_CAN_H
#define EXP_CAN_H

#include "sim/plant.h"
#include "tools/experiment/exp.h"

/* --can: add the evaluation reaches of a devreach-sim reaches CSV (sim/truth.h's table:
 * t_us,trial,target_index,target_x_mm,target_y_mm,hand_x_mm,hand_y_mm,error_mm,...) to *ev and
 * *seed_acc (ev NULL: only count rows). Returns the reaches read, -1 if the file is missing. */
long exp_can_read_reaches(exp_eval_t *ev, exp_acc_t *seed_acc, const char *csv);

/* --can: write devreach-fw's starting map into map.0 / map.1 (firmware/persist.h format): its
 * built-in configuration with the experiment's ATNR reflex cells. 0, 1 when the plant's head
 * ranges or actuators are not devreach-fw's (nothing written), -1 on an error. */
int exp_can_write_start_map(const char *map, const sim_plant_t *plant);

#endif
