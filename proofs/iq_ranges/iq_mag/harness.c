/* iq_mag: max(|a|, |b|) <= sqrt(a^2 + b^2) <= |a| + |b| after rounding, saturated. */
#include "IQmathLib.h"

void harness(void);

void harness(void)
{
    int32_t a, b;
    iq_mag(a, b);
}
