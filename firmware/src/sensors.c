/* sensors.c - validation of raw sensor words and collision detection; see sensors.h. */
#include "sensors.h"

#include "fxp.h"
#include "observe.h"

int sensor_compass(uint16_t raw_decideg, angle_t *z)
{
    if (raw_decideg > K_COMPASS_RAW_MAX) {
        return SENSOR_REJECT_RANGE;
    }
    *z = angle_from_decideg(raw_decideg);
    return SENSOR_OK;
}

int32_t sensor_mm_to_m(int32_t mm)
{
    /* |mm| < 2^16 and K_M_PER_MM < 2^(Q_POS+15): the product is below 2^(Q_POS+31). */
    int32_t m = iq_narrow(fx_round_shift64((int64_t)mm * K_M_PER_MM, 24));
    OBSERVE("sensor_mm_to_m", "m", m);
    return m;
}

int sensor_pose(int32_t x_mm, int32_t y_mm, int32_t theta_decideg, pose_t *z)
{
    if (theta_decideg < 0 || theta_decideg > K_ANGLE_RAW_MAX) {
        return SENSOR_REJECT_RANGE;
    }
    if (x_mm < 0 || x_mm > K_FIELD_X_MM || y_mm < 0 || y_mm > K_FIELD_Y_MM) {
        return SENSOR_REJECT_OFF_FIELD;
    }
    z->x_m = fx_min(sensor_mm_to_m(x_mm), K_FIELD_X);
    z->y_m = fx_min(sensor_mm_to_m(y_mm), K_FIELD_Y);
    z->theta = angle_from_decideg((uint16_t)theta_decideg);
    return SENSOR_OK;
}

void coll_init(coll_t *c)
{
    c->holdoff_ms = 0;
    c->events = 0;
    c->rejected = 0;
}

static int32_t magnitude(int16_t v)
{
    return v < 0 ? -(int32_t)v : (int32_t)v;
}

int coll_update(coll_t *c, int16_t ax_raw, int16_t ay_raw)
{
    int32_t ax = magnitude(ax_raw), ay = magnitude(ay_raw);
    if (c->holdoff_ms > 0) {
        c->holdoff_ms--;
    }
    if (ax > K_ACCEL_RAW_MAX || ay > K_ACCEL_RAW_MAX) {
        c->rejected++;
        return 0;
    }
    if ((ax >= K_COLLISION_COUNTS || ay >= K_COLLISION_COUNTS) && c->holdoff_ms == 0) {
        c->holdoff_ms = K_COLLISION_HOLDOFF_MS;
        c->events++;
        return 1;
    }
    return 0;
}
