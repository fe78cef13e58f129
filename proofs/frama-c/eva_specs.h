/*
 * eva_specs.h - what Eva needs, beyond the firmware's own contract, to use lat_compensate
 * by its specification in the tick (frama-c/eva-tick, -eva-use-spec lat_compensate).
 *
 * Eva treats a location that a specification assigns as possibly uninitialised unless the
 * contract says otherwise, so this adds the one missing fact: the outputs are written.  The
 * kernel merges this contract with the generated one of latency.h (gen_acsl.py); the merged
 * postconditions, this one included, are proven on the body by frama-c/eva-latency
 * (proofs/frama-c/eva_latency.c) for the two calls the tick makes.
 */
#ifndef IQP_EVA_SPECS_H
#define IQP_EVA_SPECS_H

#include "latency.h"

/*@ ensures lat_written: \initialized(z_now) && \initialized(r_extra + (0 .. 2)) &&
                         \initialized(pulses + (0 .. 1)); */
void lat_compensate(const lat_buf_t *b, uint16_t latency_ms, uint16_t jitter_ms,
                    const pose_t *z, pose_t *z_now, int32_t r_extra[3], uint32_t pulses[2]);

#endif /* IQP_EVA_SPECS_H */
