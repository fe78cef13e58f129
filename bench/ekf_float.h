/*
 * ekf_float.h - a single-precision float twin of the EKF prediction and scalar correction,
 * for the benchmark only: built with -mfloat-abi=soft on the Cortex-M0 it measures what the
 * same filter costs with software floating point (the thesis's App. A comparison, repeated
 * on the whole filter).  It follows ekf.c operation for operation (same products, three
 * divisions per scalar correction, the gate, the heading wrap) but without the saturations
 * and the process-noise accumulator, which cost little beside the products.
 */
#ifndef BENCH_EKF_FLOAT_H
#define BENCH_EKF_FLOAT_H

typedef struct {
    float x, y, th;
    float xx, xy, xt, yy, yt, tt;
} ekf_f_t;

void ekf_f_predict(ekf_f_t *f, float dx, float dy, float dth);
int ekf_f_correct(ekf_f_t *f, int axis, float z, float r);
void ekf_f_correct_pose(ekf_f_t *f, const float z[3], const float r[3]);

/* Micro-benchmarks of App. A: one call each, operands through volatile. */
float f_sin(float a);
float f_div(float a, float b);
float f_add(float a, float b);

#endif
