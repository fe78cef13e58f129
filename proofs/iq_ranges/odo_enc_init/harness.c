/* odo_enc_init: the encoder state starts unprimed. */
#include "odometry.h"

void harness(void);

void harness(void)
{
    odo_enc_t *e;
    odo_enc_init(e);
}
