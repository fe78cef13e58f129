/* mm to metres in Q_POS. */
#include "sensors.h"

void harness(void);

void harness(void)
{
    int32_t mm;
    sensor_mm_to_m(mm);
}
