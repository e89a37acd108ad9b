/* scenario.h: what the simulated experimenter does (paper section 3.4), prefix sim_scen_.
 *
 *   train[:N]     a random target in the reachable workspace for each of N trials (default
 *                 134): uniform over the area of the annulus sector target.train_r_mm x
 *                 target.train_angle_rad, kept if its IK clears the joint stops by
 *                 target.train_margin_rad and the head can look at it.
 *   evaluate[:R]  the 3 calibrated targets target.eval1..3_mm, R reaches each (default 10),
 *                 presented in turn 1, 2, 3, 1, 2, 3, ...
 *   track         a target moving at target.track_speed_mmps from target.track_from_mm to
 *                 target.track_to_mm (Fig. 13), starting at the first TARGET gaze request;
 *                 done 1 s after it stops.
 *
 * A target is presented when the firmware asks for a TARGET gaze (at start and each time it is
 * back at rest). At each HAND gaze request the reach is recorded (sim_reach_t): that is the
 * evaluation's measure. */
#ifndef SIM_SCENARIO_H
#define SIM_SCENARIO_H

#include <stddef.h>
#include <stdint.h>

#include "common/fixed.h"
#include "sim/plant.h"
#include "sim/rng.h"

typedef enum { SIM_SCEN_TRAIN = 0, SIM_SCEN_EVALUATE = 1, SIM_SCEN_TRACK = 2 } sim_scen_kind_t;

typedef struct {
    int kind;   /* sim_scen_kind_t */
    int count;  /* train: trials; evaluate: reaches per target; track: unused */
} sim_scenario_t;

/* One reach's ground truth, taken at the HAND gaze request. */
typedef struct {
    dr_us_t t_us;         /* world time of the request */
    int trial;            /* 1-based index of the target presentation */
    int target_index;     /* evaluate: 0..2; otherwise -1 */
    double target_mm[DR_N_PLANE];  /* target centre */
    double hand_mm[DR_N_PLANE];    /* hand (end point) */
    double error_mm;      /* Euclidean distance between them */
    double q_rad[DR_N_JOINTS];      /* joint angles */
    int on_target;        /* the marker overlaps the target square (libccd GJK) */
} sim_reach_t;

typedef struct {
    sim_scenario_t sc;
    const sim_plant_t *p;
    int presented;        /* targets presented */
    int reaches;          /* reaches recorded */
    int done;
    int has_target;
    double target_mm[DR_N_PLANE];  /* current target centre */
    int target_index;
    /* tracking */
    int moving;
    double t_move_s;      /* when it started */
    double path_s;        /* duration of the path (s) */
} sim_scen_t;

/* Parse "train", "train:N", "evaluate", "evaluate:R" or "track" (N, R in 1..1000000).
 * 0, or -1 with a message in err. */
int sim_scenario_parse(sim_scenario_t *out, const char *s, char *err, size_t errlen);

/* Name of a scenario kind ("train", "evaluate", "track"). */
const char *sim_scenario_name(int kind);

/* Start scenario sc for plant p (no target yet). */
void sim_scen_init(sim_scen_t *s, const sim_plant_t *p, const sim_scenario_t *sc);

/* A TARGET gaze request at t_s: present the next target (train: draw one with rng; evaluate:
 * the next calibrated one; track: start moving). Returns 1 if a target is shown, 0 if the
 * scenario is done. */
int sim_scen_on_target_request(sim_scen_t *s, sim_rng_t *rng, double t_s);

/* A HAND gaze request: count the reach; returns the trial number it belongs to (0 if none
 * was presented). Sets done after the last one. */
int sim_scen_on_hand_request(sim_scen_t *s);

/* Advance a moving target to t_s. */
void sim_scen_update(sim_scen_t *s, double t_s);

/* Draw one training target (mm) for plant p: 0, or -1 if none was found in 10000 draws. */
int sim_scen_draw_target(double xy_mm[DR_N_PLANE], const sim_plant_t *p, sim_rng_t *rng);

#endif
