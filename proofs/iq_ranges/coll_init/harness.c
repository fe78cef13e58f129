/* coll_init. */
#include "sensors.h"

void harness(void);

void harness(void)
{
    coll_t *c;
    coll_init(c);
}
