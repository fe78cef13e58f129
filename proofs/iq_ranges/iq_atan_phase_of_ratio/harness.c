/* atan_phase_of_ratio is static: the harness includes iqmath.c to call it (INCLUDED_SOURCES). */
#include "iqmath.c"

void harness(void);

void harness(void)
{
    uint64_t num, den;
    (void)atan_phase_of_ratio(num, den);
}
