/* radio_stats_init. */
#include "radio.h"

void harness(void);

void harness(void)
{
    radio_stats_t *st;
    radio_stats_init(st);
}
