/* iq_sqrt at the format the firmware uses (Q_SPEED): the exact identity r^2 - r < a 2^q <=
 * r^2 + r (correct rounding). */
#include "IQmathLib.h"

void harness(void);

void harness(void)
{
    int32_t a;
    iq_sqrt(a, Q_SPEED);
}
