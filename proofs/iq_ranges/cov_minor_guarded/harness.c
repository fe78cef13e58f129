/* One pair of the minors' guard (cov.c): the entry moves only toward 0, and not at all when its 2x2 minor is >= 0 (the minor after it: ENSURES_WP, frama-c/wp-cov). */
#include "cov.h"

void harness(void);

void harness(void)
{
    int32_t pii, pjj, pij;
    cov_minor_guarded(pii, pjj, pij);
}
