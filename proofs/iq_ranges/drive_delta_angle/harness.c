/* The delta-angle mode (7.2.8): wheel speeds within the limit. */
#include "drive.h"

void harness(void);

void harness(void)
{
    int32_t v, dpsi;
    int32_t *vl, *vr;
    drive_delta_angle(v, dpsi, vl, vr);
}
