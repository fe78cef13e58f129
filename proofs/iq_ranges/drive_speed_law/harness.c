/* The speed law v = sqrt(2 a s) (11.3): within [0, v_max]. */
#include "drive.h"

void harness(void);

void harness(void)
{
    int32_t s;
    drive_speed_law(s);
}
