/* bhv_init. */
#include "behaviour.h"

void harness(void);

void harness(void)
{
    bhv_t *b;
    bhv_init(b);
}
