/* hal_host.c - the host hardware layer: inputs and outputs live in memory, set and read by
 * the tests, the simulator and the fuzzer through the binding (hal.h). */
#include "hal_host.h"

#include "IQmathLib.h"

#ifdef IQP_CHECKED
#include <stdio.h>
#include <stdlib.h>

/* The checked builds' trap (IQmathLib.h): an IQ narrowing that would wrap. */
void iqp_trap(const char *what)
{
    fprintf(stderr, "iqp_trap: %s overflows int32\n", what);
    abort();
}
#endif

static fw_inputs_t host_inputs;
static fw_outputs_t host_outputs;

void hal_host_set_inputs(const fw_inputs_t *in)
{
    host_inputs = *in;
}

void hal_host_get_outputs(fw_outputs_t *out)
{
    *out = host_outputs;
}

void hal_read_inputs(fw_inputs_t *in)
{
    *in = host_inputs;
    /* A sensor's "new" flag holds for one tick, as the hardware's would. */
    host_inputs.accel_new = 0;
    host_inputs.compass_new = 0;
    host_inputs.lv_new = 0;
    host_inputs.radio_n = 0;
}

void hal_write_outputs(const fw_outputs_t *out)
{
    host_outputs = *out;
}

void hal_host_tick_many(fw_t *fw, const fw_inputs_t *in, fw_outputs_t *out, fw_trace_t *trace,
                        uint32_t n)
{
    uint32_t k;
    for (k = 0; k < n; k++) {
        fw_tick_traced(&fw[k], &in[k], &out[k], trace ? &trace[k] : (fw_trace_t *)0);
    }
}
