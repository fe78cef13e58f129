/*
 * observe.h - value probes on the intermediates that the overflow report lists
 * (report/quantities.py, docs/report.md).
 *
 *     OBSERVE("ekf_predict", "a13", a13);
 *
 * records the smallest and largest value seen at the site "ekf_predict.a13" in the observe
 * build (-DIQP_OBSERVE, host only: make fuzz runs it) and is nothing in every other build.
 * The proofs (IQP_CBMC), Frama-C (__FRAMAC__) and the target never see a probe, so a probe
 * cannot change what is proved or what runs on the robot.  Its value argument must have no
 * side effect: it is evaluated in the observe build only (tests/test_observe.py compares the
 * two builds bit for bit).  The names are the function and
 * the variable as Frama-C Eva reports them, so the report joins the observed range with the
 * proven one by name.  Each expansion has its own record; records of one name are merged by
 * whoever reads them (host_batch.h: fw_observe_*).
 */
#ifndef IQP_OBSERVE_H
#define IQP_OBSERVE_H

#if defined(IQP_OBSERVE) && !defined(IQP_CBMC) && !defined(__FRAMAC__) && !defined(IQP_TARGET)
#include <stdint.h>

typedef struct iqp_site {
    const char *name;      /* "function.variable" */
    int64_t min, max;      /* over every value recorded since the last reset */
    uint64_t n;            /* values recorded since the last reset */
    int linked;            /* on the list of sites (host_batch.c) */
    struct iqp_site *next;
} iqp_site_t;

void iqp_observe(iqp_site_t *site, int64_t value);

#define OBSERVE(func, var, value)                                                        \
    do {                                                                                 \
        static iqp_site_t iqp_site_ = {func "." var, INT64_MAX, INT64_MIN, 0, 0, 0};     \
        iqp_observe(&iqp_site_, (int64_t)(value));                                       \
    } while (0)
#else
#define OBSERVE(func, var, value) ((void)0)
#endif

#endif /* IQP_OBSERVE_H */
