/* The process-noise model (10.12-10.15): f_x, f_y, f_theta within NOISE_Q. */
#include "ekf.h"

void harness(void);

void harness(void)
{
    int32_t ds, s, c;
    int32_t *qx, *qy, *qt;
    ekf_process_noise(ds, s, c, qx, qy, qt);
}
