/* The covariance update of a scalar theta correction (4.11): P - K P_i. saturated into COV_OK. */
#include "matrix_gen.h"

void harness(void);

void harness(void)
{
    cov_t *p;
    const int32_t *k;
    cov_update_theta(p, k);
}
