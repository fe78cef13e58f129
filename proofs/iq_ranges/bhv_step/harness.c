/* One tick of the behaviour. */
#include "behaviour.h"

void harness(void);

void harness(void)
{
    bhv_t *b;
    const tdt_input_t *p;
    bhv_output_t *o;
    bhv_step(b, p, o);
}
