/* wall_distances is static: the harness includes vfh.c to call it (INCLUDED_SOURCES). */
#include "vfh.c"

void harness(void);

void harness(void)
{
    int32_t x, y;
    const dir_t *dir;
    int32_t *dist;
    wall_distances(x, y, dir, dist);
}
