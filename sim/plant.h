/* plant.h: the simulated robot's parameters (paper section 3, Fig. 5), read from a plant file.
 *
 * Frame: millimetres, shoulder at the origin of the horizontal plane (z = 0 is the table), x
 * forward, y to the side, z up. Joint angles: q[0] shoulder from +x, counter-clockwise positive;
 * q[1] elbow relative to the upper arm, counter-clockwise positive (arm.elbow_dir = +1; -1
 * mirrors the elbow). Rest near (200, 0) mm is q = (-1.231, 2.462) rad with the elbow on the
 * -y side; the paper's targets (350, 100)..(200, 330) mm need shoulder [-0.64, 0.15] and elbow
 * [1.74, 1.84] rad. The joint stops sit just outside the firmware's actuator resting positions
 * (firmware/field.h: shoulder [-1.5, 0.6], elbow [1.0, 2.8] rad); the torso is behind the
 * shoulder and the head 400 mm above the shoulder (the geometry firmware/learn.h's default
 * reflex postures assume), so that the workspace lies inside the head's ranges.
 *
 * Plant file: INI text, "[section]" lines and "key = value" lines; '#' or ';' start a comment.
 * A key's full name is "section.key". Vectors are comma-separated ("300, 300"). Every key has a
 * default (sim_plant_default); a key absent from the file keeps it. Unknown keys, keys without a
 * value, malformed numbers, wrong vector lengths and out-of-range values are errors naming the
 * key and the line. sim/plants/default.ini lists every key with its default and meaning, and
 * sim_plant_doc() prints the same table. */
#ifndef SIM_PLANT_H
#define SIM_PLANT_H

#include <stddef.h>
#include <stdio.h>

#include "common/dims.h"

#define SIM_N_JOINTS DR_N_JOINTS /* common/dims.h */

typedef struct {
    /* [arm] */
    double link_mm[DR_N_JOINTS];          /* arm.link_mm: upper arm, forearm length */
    double mass_kg[DR_N_JOINTS];          /* arm.mass_kg: link masses */
    /* arm.inertia_kgm2: link inertia about its centre of mass (z) */
    double inertia_kgm2[DR_N_JOINTS];
    double com_frac[DR_N_JOINTS]; /* arm.com_frac: centre of mass along the link (0 base, 1 tip) */
    double hand_kg;             /* arm.hand_kg: point mass at the hand */
    int elbow_dir;              /* arm.elbow_dir: +1 elbow angle counter-clockwise, -1 clockwise */
    /* arm.viscous_nmsprad: joint viscous friction (N m s/rad) */
    double viscous_nmsprad[DR_N_JOINTS];
    double coulomb_nm[DR_N_JOINTS];       /* arm.coulomb_nm: joint Coulomb friction (N m) */
    double coulomb_vel_radps;   /* arm.coulomb_vel_radps: speed below which Coulomb is smoothed */
    double q_min_rad[DR_N_JOINTS];        /* arm.q_min_rad: lower joint stops */
    double q_max_rad[DR_N_JOINTS];        /* arm.q_max_rad: upper joint stops */
    double q_rest_rad[DR_N_JOINTS];       /* arm.q_rest_rad: posture at start */
    double link_radius_mm;      /* arm.link_radius_mm: grey capsule radius of the links */
    double link_z_mm;           /* arm.link_z_mm: height of the links' axis over the table */
    double marker_radius_mm;    /* arm.marker_radius_mm: red hand marker (disc) radius */
    double marker_height_mm;    /* arm.marker_height_mm: its top over the table */
    /* [body] */
    double body_min_mm[DR_N_PLANE];      /* body.min_mm: torso box corner (x, y) */
    double body_max_mm[DR_N_PLANE];      /* body.max_mm: opposite corner */
    double body_height_mm;      /* body.height_mm: torso box height */
    /* [drivers] */
    double torque_limit_nm[DR_N_JOINTS];  /* drivers.torque_limit_nm: per-axis torque limit */
    double encoder_rate_hz;     /* drivers.encoder_rate_hz: Get_Encoder_Estimates rate */
    double heartbeat_rate_hz;   /* drivers.heartbeat_rate_hz: heartbeat rate */
    double watchdog_ms;         /* drivers.watchdog_ms: command watchdog */
    double encoder_cpr;         /* drivers.encoder_cpr: encoder counts per joint turn */
    int node_id[DR_N_JOINTS];             /* drivers.node_id: CAN node ids of shoulder, elbow */
    /* [head] */
    double head_mm[3];          /* head.position_mm: rotation centre of pan/tilt (x, y, z) */
    double pan_range_rad[2];    /* head.pan_range_rad: pan joint limits */
    double tilt_range_rad[2];   /* head.tilt_range_rad: tilt joint limits (negative: down) */
    double head_rest_rad[DR_N_HEAD_AXES]; /* head.rest_rad: pan, tilt at start and when searching */
    double head_tau_s;          /* head.tau_s: time constant of the head's actuators */
    double gaze_gain;           /* head.gaze_gain: share of the image error corrected per frame */
    double fix_error_deg;       /* head.fix_error_deg: image error under which it fixates */
    double fix_speed_degps;     /* head.fix_speed_degps: head speed under which it fixates */
    double seek_timeout_s;      /* head.seek_timeout_s: give up a gaze request after this */
    double search_step_deg;     /* head.search_step_deg: spacing of the search postures */
    int search_dwell;           /* head.search_dwell: camera frames at each search posture */
    double track_rate_hz;       /* head.track_rate_hz: TARGET fixations while tracking */
    double angle_noise_deg;     /* head.angle_noise_deg: extra noise on published angles */
    int gaze_map;               /* head.gaze_map: 0 the tuned map, 1 the learned one (gaze_map.h) */
    /* head.servo_gain: joint motion per commanded motion, per axis (1: calibrated) */
    double servo_gain[DR_N_HEAD_AXES];
    int axis_sign[DR_N_HEAD_AXES]; /* head.axis_sign: +1, or -1 for an axis wired reversed */
    /* [camera] */
    double camera_rate_hz;      /* camera.rate_hz: frames per second while the camera runs */
    double fov_deg;             /* camera.fov_deg: full field of view (outer ring diameter) */
    double fovea_deg;           /* camera.fovea_deg: fovea diameter */
    int rings;                  /* camera.rings: rings of receptors (fovea included) */
    int fovea_rings;            /* camera.fovea_rings: linearly spaced rings inside the fovea */
    int sectors;                /* camera.sectors: receptors per ring */
    double pixel_noise;         /* camera.pixel_noise: s.d. of colour noise per channel [0, 1] */
    double min_blob;            /* camera.min_blob: receptors a blob needs to be seen */
    double roll_deg;            /* camera.roll_deg: camera rolled about its optical axis */
    /* [target] */
    double target_mm;           /* target.size_mm: side of the green square (paper: 5 x 5 cm) */
    double target_height_mm;    /* target.height_mm: its top over the table */
    double eval_mm[3][DR_N_PLANE];       /* target.eval1_mm .. eval3_mm: calibrated targets (3.4) */
    double track_from_mm[DR_N_PLANE];    /* target.track_from_mm: tracking start (Fig. 13) */
    double track_to_mm[DR_N_PLANE];      /* target.track_to_mm: tracking end */
    double track_speed_mmps;    /* target.track_speed_mmps: tracking speed (80 mm/s) */
    double train_r_mm[2];       /* target.train_r_mm: training targets' distance range */
    double train_angle_rad[2];  /* target.train_angle_rad: their direction range (from +x) */
    double train_margin_rad;    /* target.train_margin_rad: joint-limit margin of their IK */
    /* [sim] */
    double dt_s;                /* sim.dt_s: physics step (1 ms: 1 kHz) */
    double truth_rate_hz;       /* sim.truth_rate_hz: ground-truth CSV rows per second */
    double torque_noise_nm;     /* sim.torque_noise_nm: s.d. of noise added to joint torques */
} sim_plant_t;

/* Flags of sim_plant_load_ex. */
#define SIM_PLANT_REQUIRE_ALL 0x1u /* every key must be in the file */

/* Fill *p with the default plant (the same values as sim/plants/default.ini). */
void sim_plant_default(sim_plant_t *p);

/* Load a plant file over the defaults: 0 on success; -1 with a message naming the file, the
 * line and the key in err (errlen bytes, may be 0) on a missing file or a bad or unknown key. */
int sim_plant_load(const char *path, sim_plant_t *out, char *err, size_t errlen);

/* As sim_plant_load, with SIM_PLANT_* flags. */
int sim_plant_load_ex(const char *path, unsigned flags, sim_plant_t *out, char *err,
                      size_t errlen);

/* Parse plant text (name is used in messages). Same rules and results as sim_plant_load_ex. */
int sim_plant_parse(const char *text, const char *name, unsigned flags, sim_plant_t *out,
                    char *err, size_t errlen);

/* Cross-check a plant (ranges, rest inside limits, head ranges): 0 or -1 naming the key. */
int sim_plant_check(const sim_plant_t *p, char *err, size_t errlen);

/* Write the table of keys, defaults and meanings (the plant file's documentation) to f. */
void sim_plant_doc(FILE *f);

/* Write a complete plant file with every key at its default, documented (default.ini). */
void sim_plant_write_ini(FILE *f);

/* Forward kinematics: hand (x, y) mm and elbow (x, y) mm (elbow may be NULL) from q (rad).
 * x = L1 (cos q0, sin q0) + L2 (cos(q0 + s q1), sin(q0 + s q1)), s = elbow_dir. */
void sim_plant_fk(double hand_mm[DR_N_PLANE], double elbow_mm[DR_N_PLANE], const sim_plant_t *p,
                  const double q_rad[DR_N_JOINTS]);

/* Inverse kinematics (ground truth, for oracles and target placement): q with s q1 of the
 * sign that puts s q1 in the elbow range. 0 if the point is reachable and q lies within the
 * joint limits shrunk by margin_rad, -1 otherwise (q is still filled when reachable). */
int sim_plant_ik(double q_rad[DR_N_JOINTS], const sim_plant_t *p, const double xy_mm[DR_N_PLANE],
                 double margin_rad);

/* Fixation point: where the optical axis of the head at (pan, tilt) meets the plane z = z_mm.
 * Returns 0, or -1 when the axis does not point down to that plane. */
int sim_head_point(double xy_mm[DR_N_PLANE], const sim_plant_t *p, double pan_rad, double tilt_rad,
                   double z_mm);

/* Head angles that point the optical axis at (x, y, z) mm (ground truth). */
void sim_head_angles(double *pan_rad, double *tilt_rad, const sim_plant_t *p,
                     const double xyz_mm[3]);

/* Format an error message into err (n bytes, vsnprintf); nothing when err is NULL or n is 0.
 * The simulator's functions that take (char *err, size_t errlen) write with it. */
void sim_errf(char *err, size_t n, const char *fmt, ...);

#endif
