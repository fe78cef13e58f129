/* sin_of_phase is static: the harness includes iqmath.c to call it (INCLUDED_SOURCES). */
#include "iqmath.c"

void harness(void);

void harness(void)
{
    uint64_t phase;
    int q;
    (void)sin_of_phase(phase, q);
}
