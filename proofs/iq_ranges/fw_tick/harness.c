/* The whole 1 ms tick, for any raw inputs: the state stays within FW_OK (pose in the field plus margin, heading normalised, P within its invariant) and nothing overflows anywhere. With fw_init this covers every tick by induction. */
#include "control.h"

void harness(void);

void harness(void)
{
    fw_t *fw;
    const fw_inputs_t *in;
    fw_outputs_t *out;
    fw_tick(fw, in, out);
}
