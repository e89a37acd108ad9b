/* contact.h: how deep a round shape of the arm lies in the torso, in the plane. The arm moves
 * in the horizontal plane and the torso is a vertical box taller than the links and the hand's
 * disc (sim/arm.c checks that), so a contact between them is a contact between a capsule's or a
 * disc's outline and a rectangle: the minimum translation that separates them, found exactly
 * (separating axes when the cores meet, closest points when they do not). sim/arm.c turns it
 * into a contact row of ODE's step. Metres. */
#ifndef SIM_CONTACT_H
#define SIM_CONTACT_H

#include "common/dims.h"

/* A contact of a shape with the rectangle. */
typedef struct {
    double depth_m;               /* the shortest translation that separates them (> 0) */
    double normal[DR_N_PLANE];    /* its unit direction: out of the rectangle, towards the shape */
    double pos_m[DR_N_PLANE];     /* the point midway between the two surfaces along normal */
} sim_contact_t;

/* Penetration of the capsule of radius r_m around the segment a-b (a == b: a disc) into the
 * rectangle lo..hi (lo < hi in each axis): depth = r - dist(segment, rectangle) when the
 * segment lies outside it, else r + the segment's least overlap over the rectangle's axes and
 * the segment's normal. 1 with *c filled when depth > 0; 0 (and *c untouched) when they do not
 * overlap. */
int sim_contact_capsule_rect(sim_contact_t *c, const double a[DR_N_PLANE],
                             const double b[DR_N_PLANE], double r_m, const double lo[DR_N_PLANE],
                             const double hi[DR_N_PLANE]);

#endif
