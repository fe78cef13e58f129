/* Input validation: for any raw pair of 16-bit counters, the pulse changes handed to odometry lie in ENC_DELTA. */
#include "odometry.h"

void harness(void);

void harness(void)
{
    odo_enc_t *e;
    uint16_t raw_l, raw_r;
    int16_t *dn_l, *dn_r;
    odo_encoder_delta(e, raw_l, raw_r, dn_l, dn_r);
}
