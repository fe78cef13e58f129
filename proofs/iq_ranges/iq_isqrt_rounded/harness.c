/* isqrt_rounded is static: the harness includes iqmath.c to call it (INCLUDED_SOURCES). */
#include "iqmath.c"

void harness(void);

void harness(void)
{
    uint64_t m;
    (void)isqrt_rounded(m);
}
