/* mul_q63 is static: the harness includes iqmath.c to call it (INCLUDED_SOURCES). */
#include "iqmath.c"

void harness(void);

void harness(void)
{
    uint64_t a, b;
    (void)mul_q63(a, b);
}
