/* The ramp (2.14): |dv| <= a_max per tick. */
#include "drive.h"

void harness(void);

void harness(void)
{
    int32_t c, t;
    drive_ramp(c, t);
}
