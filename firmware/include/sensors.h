/*
 * sensors.h - validation of raw sensor words, and collision detection (ch. 7.2.4, 9).
 *
 * Every word from the outside world passes through here before the EKF sees it.  A word
 * outside its sensor's range is rejected with a reason code, counted, and changes nothing;
 * what is accepted satisfies the EKF's preconditions (proven in proofs/iq_ranges/sensor_*).
 *
 *   compass (HMC6352, 7.2.4.2)      heading word in 0.1 deg, 0..3599
 *   local vision (7.2.4.4)          x, y in mm on the field, heading in 0.1 deg
 *   global vision (7.2.5.1, cmd 5)  the same, from a radio packet
 *   accelerometer (LIS3L02DQ, 9.2)  three signed words, +-2 g = +-2047 counts
 *
 * Collision detection (9.2): the thesis saw a braking of 13.7 m/s^2 only in a collision.
 * A horizontal acceleration above K_COLLISION_COUNTS (10 m/s^2, above any commanded braking)
 * on either horizontal axis starts a collision event; crossings within the next
 * K_COLLISION_HOLDOFF_MS belong to the same impact.  Decision: the side axis counts too (a
 * robot hit from the side loses its pose as well).
 */
#ifndef IQP_SENSORS_H
#define IQP_SENSORS_H

#include <stdint.h>

#include "contracts.h"
#include "ekf.h"
#include "ranges.h"

#define SENSOR_OK 0
#define SENSOR_REJECT_RANGE 1    /* a word outside its sensor's range */
#define SENSOR_REJECT_OFF_FIELD 2 /* a position outside the field */

/* A heading word of the compass; on success *z is a normalised heading. */
int sensor_compass(uint16_t raw_decideg, angle_t *z)
    REQUIRES(VALID(z))
    ASSIGNS(*z)
    ENSURES(RESULT == SENSOR_OK || RESULT == SENSOR_REJECT_RANGE)
    ENSURES(IMPLIES(RESULT == SENSOR_OK, 0 <= *z && *z < ANGLE_TURN))
    ENSURES(IMPLIES(RESULT != SENSOR_OK, *z == OLD(*z)));

/* A pose word (local or global vision): x, y in mm, heading in 0.1 deg.  On success *z is
 * on the field (0 <= x <= field, 0 <= y <= field) with a normalised heading. */
int sensor_pose(int32_t x_mm, int32_t y_mm, int32_t theta_decideg, pose_t *z)
    REQUIRES(VALID(z))
    ASSIGNS(*z)
    ENSURES(RESULT == SENSOR_OK || RESULT == SENSOR_REJECT_RANGE || RESULT == SENSOR_REJECT_OFF_FIELD)
    ENSURES(IMPLIES(RESULT == SENSOR_OK, 0 <= z->x_m && z->x_m <= K_FIELD_X &&
                                         0 <= z->y_m && z->y_m <= K_FIELD_Y &&
                                         0 <= z->theta && z->theta < ANGLE_TURN))
    ENSURES(IMPLIES(RESULT != SENSOR_OK, z->x_m == OLD(z->x_m) && z->y_m == OLD(z->y_m) &&
                                         z->theta == OLD(z->theta)));

/* A millimetre count as metres in Q_POS, rounded to nearest (|mm| <= 65535; the rounding
 * itself is tested exhaustively, tests/test_sensors.py).  The contract states the ranges
 * the callers rely on: the sign, and a count on the field stays on the field. */
int32_t sensor_mm_to_m(int32_t mm)
    REQUIRES(-65535 <= mm && mm <= 65535)
    ENSURES(IMPLIES(mm >= 0, RESULT >= 0) && IMPLIES(mm <= 0, RESULT <= 0))
    ENSURES(IMPLIES(0 <= mm && mm <= K_FIELD_X_MM, RESULT <= K_FIELD_X))
    ENSURES(IMPLIES(0 <= mm && mm <= K_FIELD_Y_MM, RESULT <= K_FIELD_Y))
    ENSURES(IN_RANGE(SENSOR_MM, RESULT));

typedef struct {
    uint16_t holdoff_ms; /* ticks left in which a crossing belongs to the last impact */
    uint32_t events;     /* collisions detected */
    uint32_t rejected;   /* accelerometer words out of range */
} coll_t;

void coll_init(coll_t *c)
    REQUIRES(VALID(c))
    ASSIGNS(*c)
    ENSURES(c->holdoff_ms == 0 && c->events == 0 && c->rejected == 0);

/* One accelerometer sample (x, y horizontal; y along the driving direction).  Returns 1
 * when a new collision starts, 0 otherwise; an out-of-range word is rejected (counted). */
int coll_update(coll_t *c, int16_t ax_raw, int16_t ay_raw)
    REQUIRES(VALID(c) && c->holdoff_ms <= K_COLLISION_HOLDOFF_MS)
    ASSIGNS(*c)
    ENSURES(RESULT == 0 || RESULT == 1)
    ENSURES(c->holdoff_ms <= K_COLLISION_HOLDOFF_MS);

#endif /* IQP_SENSORS_H */
