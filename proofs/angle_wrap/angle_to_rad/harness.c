/* angle_to_rad: a stored heading as radians (identity in the radian build). */
#include "angle.h"

void harness(void);

void harness(void)
{
    angle_t theta;
    angle_to_rad(theta);
}
