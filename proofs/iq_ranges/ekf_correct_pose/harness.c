/* The vision corrections (Table 10.1, H = I): three scalar updates and the relocalisation. */
#include "ekf.h"

void harness(void);

void harness(void)
{
    ekf_t *f;
    int sensor;
    const pose_t *z;
    const int32_t *r;
    ekf_correct_pose(f, sensor, z, r);
}
