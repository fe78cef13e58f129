/* obstacle_distances is static: the harness includes vfh.c to call it (INCLUDED_SOURCES). */
#include "vfh.c"

void harness(void);

void harness(void)
{
    int32_t x, y;
    const dir_t *dir;
    const obstacles_t *obs;
    vfh_result_t *out;
    obstacle_distances(x, y, dir, obs, out);
}
