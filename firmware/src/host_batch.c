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

/* ---- probes of the observe build (observe.h) -------------------------------------------- */
#include "observe.h"

#if defined(IQP_OBSERVE)
static iqp_site_t *observe_sites; /* every record that has seen a value, newest first */
static int32_t observe_n_sites;
/* The call log (fw_observe_log): every value in the order the probes saw it. */
#define OBSERVE_LOG_CAP 512
static const char *observe_log_name[OBSERVE_LOG_CAP];
static int64_t observe_log_value[OBSERVE_LOG_CAP];
static int32_t observe_log_n;
static int observe_log_on;

void iqp_observe(iqp_site_t *site, int64_t value)
{
    if (!site->linked) {
        site->linked = 1;
        site->next = observe_sites;
        observe_sites = site;
        observe_n_sites++;
    }
    site->min = value < site->min ? value : site->min;
    site->max = value > site->max ? value : site->max;
    site->n++;
    if (observe_log_on) {
        if (observe_log_n < OBSERVE_LOG_CAP) {
            observe_log_name[observe_log_n] = site->name;
            observe_log_value[observe_log_n] = value;
        }
        observe_log_n++; /* counts past the capacity, so a reader sees the overflow */
    }
}

void fw_observe_log(int32_t on)
{
    observe_log_on = on != 0;
    if (observe_log_on) {
        observe_log_n = 0;
    }
}

int32_t fw_observe_log_count(void)
{
    return observe_log_n;
}

const char *fw_observe_log_get(int32_t i, int64_t *value)
{
    if (i < 0 || i >= observe_log_n || i >= OBSERVE_LOG_CAP) {
        return 0;
    }
    *value = observe_log_value[i];
    return observe_log_name[i];
}

int32_t fw_observe_count(void)
{
    return observe_n_sites;
}

const char *fw_observe_get(int32_t i, int64_t *min, int64_t *max, uint64_t *n)
{
    iqp_site_t *s = observe_sites;
    for (; s != 0 && i > 0; i--) {
        s = s->next;
    }
    if (s == 0 || i < 0) {
        return 0;
    }
    *min = s->min;
    *max = s->max;
    *n = s->n;
    return s->name;
}

void fw_observe_reset(void)
{
    iqp_site_t *s;
    for (s = observe_sites; s != 0; s = s->next) {
        s->min = INT64_MAX;
        s->max = INT64_MIN;
        s->n = 0;
    }
}
#else
int32_t fw_observe_count(void)
{
    return 0;
}

const char *fw_observe_get(int32_t i, int64_t *min, int64_t *max, uint64_t *n)
{
    (void)i;
    (void)min;
    (void)max;
    (void)n;
    return 0;
}

void fw_observe_reset(void)
{
}

void fw_observe_log(int32_t on)
{
    (void)on;
}

int32_t fw_observe_log_count(void)
{
    return 0;
}

const char *fw_observe_log_get(int32_t i, int64_t *value)
{
    (void)i;
    (void)value;
    return 0;
}
#endif

#else
/* The target build has no use for these; ISO C wants a non-empty translation unit. */
typedef int host_batch_unused_t;
#endif
