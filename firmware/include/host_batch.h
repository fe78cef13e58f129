/*
 * host_batch.h - batched entry points of the host build for the differential fuzzer
 * (fuzz/, docs/fuzz.md).  Host builds only: host_batch.c compiles to nothing in the target
 * build (IQP_TARGET), and nothing in the firmware calls these functions.
 *
 * The fuzzer runs hundreds to thousands of independent robots ("lanes") side by side; one
 * call from Python per tick (closed loop) or per K ticks (open-loop segments) instead of one
 * per robot and tick is what makes 10^5 checked ticks per second possible.
 */
#ifndef IQP_HOST_BATCH_H
#define IQP_HOST_BATCH_H

#include <stdint.h>

#include "control.h"

/* K ticks of B robots.  The arrays are tick-major: element [k * lanes + b] holds lane b's
 * inputs, outputs and trace of tick k (numpy arrays of shape (K, B)).  trace may be NULL
 * (the production path fw_tick, no instrumentation). */
void fw_batch_run(fw_t *fw, const fw_inputs_t *in, fw_outputs_t *out, fw_trace_t *trace,
                  uint32_t lanes, uint32_t ticks);

/* fw_init of B robots from B start poses with the same initial variances. */
void fw_batch_init(fw_t *fw, const pose_t *start, int32_t var_pos, int32_t var_theta,
                   uint32_t lanes);

/* The probes of the observe build (observe.h, -DIQP_OBSERVE): the number of probe records
 * that have seen a value, and record i's "function.variable" name, extremes and count (NULL
 * for an i out of range).  Every other build has no probes: the count is 0.  Several records
 * may carry one name (one per expansion of OBSERVE); the reader merges them. */
int32_t fw_observe_count(void);
const char *fw_observe_get(int32_t i, int64_t *min, int64_t *max, uint64_t *n);
/* Forgets every recorded value (the records stay known). */
void fw_observe_reset(void);
/* The call log of the observe build: fw_observe_log(1) empties it and starts it, (0) stops
 * it.  While it runs, every probe value is appended with its site's name, in call order (the
 * function-level replay, fuzz/functions.py, reads one call's values).  The count goes on past
 * the log's capacity (512), where fw_observe_log_get returns NULL, so an overflow is seen. */
void fw_observe_log(int32_t on);
int32_t fw_observe_log_count(void);
const char *fw_observe_log_get(int32_t i, int64_t *value);

#endif /* IQP_HOST_BATCH_H */
