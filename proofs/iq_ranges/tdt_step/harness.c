/* Turn-drive-turn (11.2): a delta-angle command within its ranges. */
#include "drive.h"

void harness(void);

void harness(void)
{
    tdt_t *t;
    const tdt_input_t *in;
    int32_t *v, *d;
    tdt_step(t, in, v, d);
}
