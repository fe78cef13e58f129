/* dot is static: the harness includes vfh.c to call it (INCLUDED_SOURCES). */
#include "vfh.c"

void harness(void);

void harness(void)
{
    int32_t ex, ey, wx, wy;
    (void)dot(ex, ey, wx, wy);
}
