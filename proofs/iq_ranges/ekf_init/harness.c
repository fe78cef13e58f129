/* ekf_init: the filter starts within its invariant. */
#include "ekf.h"

void harness(void);

void harness(void)
{
    ekf_t *f;
    const pose_t *x0;
    int32_t vp, vt;
    ekf_init(f, x0, vp, vt);
}
