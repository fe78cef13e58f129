/* hal_host.h - the host hardware layer (hal.h) for tests, simulation and fuzzing. */
#ifndef IQP_HAL_HOST_H
#define IQP_HAL_HOST_H

#include "control.h"
#include "hal.h"

/* What hal_read_inputs() returns at the next tick (the new flags hold for that tick only). */
void hal_host_set_inputs(const fw_inputs_t *in);
/* What the last tick passed to hal_write_outputs(). */
void hal_host_get_outputs(fw_outputs_t *out);

/* One tick of n independent robots (a batch of simulated worlds): one call from Python per
 * tick instead of n.  trace may be NULL. */
void hal_host_tick_many(fw_t *fw, const fw_inputs_t *in, fw_outputs_t *out, fw_trace_t *trace,
                        uint32_t n);

#endif /* IQP_HAL_HOST_H */
