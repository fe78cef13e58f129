/* P + Q with saturation (4.8, 10.12, 10.19): the invariant COV_OK after any noise within COV_DIAG. */
#include "cov.h"

void harness(void);

void harness(void)
{
    cov_t *p;
    int32_t qx, qy, qt;
    cov_add_diag(p, qx, qy, qt);
}
