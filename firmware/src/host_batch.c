/* host_batch.c - batched entry points of the host build (host_batch.h). */
#include "host_batch.h"

#ifndef IQP_TARGET

void fw_batch_run(fw_t *fw, const fw_inputs_t *in, fw_outputs_t *out, fw_trace_t *trace,
                  uint32_t lanes, uint32_t ticks)
{
    uint32_t k, b;
    for (k = 0; k < ticks; k++) {
        /* tick-major: every lane finishes tick k before any starts tick k + 1, as the
         * closed loop would run them */
        uint32_t row = k * lanes;
        for (b = 0; b < lanes; b++) {
            if (trace) {
                fw_tick_traced(&fw[b], &in[row + b], &out[row + b], &trace[row + b]);
            } else {
                fw_tick(&fw[b], &in[row + b], &out[row + b]);
            }
        }
    }
}

void fw_batch_init(fw_t *fw, const pose_t *start, int32_t var_pos, int32_t var_theta,
                   uint32_t lanes)
{
    uint32_t b;
    for (b = 0; b < lanes; b++) {
        fw_init(&fw[b], &start[b], var_pos, var_theta);
    }
}

#else
/* The target build has no use for these; ISO C wants a non-empty translation unit. */
typedef int host_batch_unused_t;
#endif
