/* Collision detection (9.2): any accelerometer words. */
#include "sensors.h"

void harness(void);

void harness(void)
{
    coll_t *c;
    int16_t ax, ay;
    coll_update(c, ax, ay);
}
