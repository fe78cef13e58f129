/* turn_window is static: the harness includes vfh.c to call it (INCLUDED_SOURCES). */
#include "vfh.c"

void harness(void);

void harness(void)
{
    int32_t x, y, psi_rad;
    int64_t psi;
    const obstacles_t *obs;
    const vfh_result_t *out;
    int64_t *right, *left;
    turn_window(x, y, psi_rad, psi, obs, out, right, left);
}
