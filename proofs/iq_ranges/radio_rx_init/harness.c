/* radio_rx_init. */
#include "radio.h"

void harness(void);

void harness(void)
{
    radio_rx_t *rx;
    radio_rx_init(rx);
}
