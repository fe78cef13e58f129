/* floor(sqrt(m)) bit by bit (cov.c, the guard's rare case): the result < 2^31 for every 64-bit m (ENSURES_BITS: WP's hypothesis). */
#include "cov.h"

void harness(void);

void harness(void)
{
    uint64_t m;
    cov_isqrt_floor(m);
}
