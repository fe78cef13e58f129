/* The vision corrections (Table 10.1, H = I): the noise flush, three scalar updates against P less the latency window's noise, and the relocalisation. */
#include "ekf.h"

void harness(void);

void harness(void)
{
    ekf_t *f;
    int sensor;
    const pose_t *z;
    const int32_t *r;
    const uint32_t *lat_pulses;
    ekf_correct_pose(f, sensor, z, r, lat_pulses);
}
