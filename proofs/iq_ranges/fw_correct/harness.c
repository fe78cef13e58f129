/* fw_correct (control.c), the modules it calls replaced by their proven contracts; the trace
 * pointer NULL (production) or a valid record (host). */
#include "control.h"

void harness(void);

void harness(void)
{
    fw_t *fw;
    const fw_inputs_t *in;
    const fw_gv_fix_t *gv;
    fw_trace_t *tr;
    fw_correct(fw, in, gv, tr);
}
