/* A P A^T (4.8) with the Jacobian of 10.11, generated straight-line code: within COV_PRED. */
#include "matrix_gen.h"

void harness(void);

void harness(void)
{
    cov_t *p;
    int32_t a13, a23;
    cov_propagate(p, a13, a23);
}
