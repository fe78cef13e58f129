/* VFH+ (11.2): the sector arithmetic for any pose, speed, goal and obstacles: distances, masks, choice and heading within range. */
#include "vfh.h"

void harness(void);

void harness(void)
{
    int32_t x, y, h, v;
    const vec2_t *goal;
    const obstacles_t *obs;
    vfh_result_t *out;
    vfh_evaluate(x, y, h, v, goal, obs, out);
}
