/* Input validation: any vision word (x, y, heading) gives a fix on the field or a rejection with no change. */
#include "sensors.h"

void harness(void);

void harness(void)
{
    int32_t x, y, t;
    pose_t *z;
    sensor_pose(x, y, t, z);
}
