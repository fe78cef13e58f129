/* The compass correction (Table 10.1, H = (0 0 1)). */
#include "ekf.h"

void harness(void);

void harness(void)
{
    ekf_t *f;
    angle_t z;
    int32_t r;
    ekf_correct_compass(f, z, r);
}
