/* cov_sat_diag: any 64-bit value saturated into the covariance invariant, unchanged when inside. */
#include "cov.h"

void harness(void);

void harness(void)
{
    int64_t v;
    cov_sat_diag(v);
}
