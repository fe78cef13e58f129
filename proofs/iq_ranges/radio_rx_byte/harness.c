/* The Manchester/start-byte receiver: memory-safe and constant work for any byte. */
#include "radio.h"

void harness(void);

void harness(void)
{
    radio_rx_t *rx;
    uint8_t raw;
    uint8_t *packet;
    radio_rx_byte(rx, raw, packet);
}
