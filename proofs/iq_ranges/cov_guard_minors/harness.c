/* The minors' guard (cov.c): from any P in COV_OK, P stays in COV_OK with its diagonal unchanged and each off-diagonal entry moved only toward 0 (the minors >= 0: ENSURES_WP, frama-c/wp-cov). */
#include "cov.h"

void harness(void);

void harness(void)
{
    cov_t *p;
    cov_guard_minors(p);
}
