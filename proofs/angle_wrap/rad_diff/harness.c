/* rad_diff: the planner's shortest signed difference of radian angles. */
#include "angle.h"

void harness(void);

void harness(void)
{
    int32_t a, b;
    rad_diff(a, b);
}
