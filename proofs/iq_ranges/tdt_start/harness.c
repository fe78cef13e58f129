/* tdt_start. */
#include "drive.h"

void harness(void);

void harness(void)
{
    tdt_t *t;
    int32_t x, y, th;
    int avoid;
    tdt_start(t, x, y, th, avoid);
}
