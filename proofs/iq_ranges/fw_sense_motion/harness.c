/* fw_sense_motion (control.c), the modules it calls replaced by their proven contracts; the trace
 * pointer NULL (production) or a valid record (host). */
#include "control.h"

void harness(void);

void harness(void)
{
    fw_t *fw;
    const fw_inputs_t *in;
    odo_delta_t *d;
    fw_trace_t *tr;
    (void)fw_sense_motion(fw, in, d, tr);
}
