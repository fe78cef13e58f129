/* hal_host.h - the host hardware layer (hal.h) for tests, simulation and fuzzing. */
#ifndef IQP_HAL_HOST_H
#define IQP_HAL_HOST_H

#include "hal.h"

/* What hal_read_inputs() returns at the next tick (the new flags hold for that tick only). */
void hal_host_set_inputs(const fw_inputs_t *in);
/* What the last tick passed to hal_write_outputs(). */
void hal_host_get_outputs(fw_outputs_t *out);

#endif /* IQP_HAL_HOST_H */
