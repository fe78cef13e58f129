/* Input validation: any compass word gives a normalised heading or a rejection with no change. */
#include "sensors.h"

void harness(void);

void harness(void)
{
    uint16_t raw;
    angle_t *z;
    sensor_compass(raw, z);
}
