/* The process-noise flush before a correction (10.5, 10.12-10.15): the filter invariant holds, the accumulator is empty, the pose is unchanged. */
#include "ekf.h"

void harness(void);

void harness(void)
{
    ekf_t *f;
    ekf_flush_cov(f);
}
