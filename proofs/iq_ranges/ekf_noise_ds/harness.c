/* Delta s of the accumulated pulses (10.5): within NOISE_DS. */
#include "ekf.h"

void harness(void);

void harness(void)
{
    uint32_t pl, pr;
    ekf_noise_ds(pl, pr);
}
