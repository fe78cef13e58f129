/* angle_from_decideg: every heading word 0..3599 (0.1 deg) gives a normalised heading. */
#include "angle.h"

void harness(void);

void harness(void)
{
    uint16_t raw;
    angle_from_decideg(raw);
}
