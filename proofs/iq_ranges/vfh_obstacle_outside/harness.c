/* obstacle_outside is static: the harness includes vfh.c to call it (INCLUDED_SOURCES). */
#include "vfh.c"

void harness(void);

void harness(void)
{
    int32_t wx, wy;
    const dir_t *dir;
    int32_t *dist;
    obstacle_outside(dir, wx, wy, dist);
}
