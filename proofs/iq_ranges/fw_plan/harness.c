/* fw_plan (control.c), the modules it calls replaced by their proven contracts; the trace
 * pointer NULL (production) or a valid record (host). */
#include "control.h"

void harness(void);

void harness(void)
{
    const fw_t *fw;
    tdt_input_t *p;
    fw_trace_t *tr;
    fw_plan(fw, p, tr);
}
