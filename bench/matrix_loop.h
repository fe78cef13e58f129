/*
 * matrix_loop.h - loop versions of the generated matrix code (tools/gen_matrix.py), for the
 * benchmark's straight-line-against-loop ratio.  Same sums, same rounding, so the results
 * are bit-identical (the driver checks it and fails otherwise).
 */
#ifndef BENCH_MATRIX_LOOP_H
#define BENCH_MATRIX_LOOP_H

#include <stdint.h>

#include "cov.h"

void mat3_mul_loop(const int32_t a[3][3], const int32_t b[3][3], int32_t c[3][3], int shift);
/* P = A P A^T with A = [[1,0,a13],[0,1,a23],[0,0,1]] as dense 3x3 loops (what a generic
 * matrix routine does): T = A P rounded, then T A^T rounded. */
void cov_propagate_loop(cov_t *p, int32_t a13, int32_t a23);

#endif
