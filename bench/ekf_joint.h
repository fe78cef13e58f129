/*
 * ekf_joint.h - the joint vision correction of Table 10.1 with a full 3x3 inverse, for the
 * benchmark's cost ratio against the firmware's three sequential scalar updates
 * (ekf_correct_pose).  S = P + R, S^-1 = adj(S) / det(S) (nine IQ divisions, as straight-line
 * IQmath code would do it), K = P S^-1, x += K nu, P -= K P.  No gate, no saturation, no
 * clamps: it is a cost model, not a filter (with diagonal R it equals the sequential update
 * in exact arithmetic; its fixed-point accuracy is not analysed here).
 */
#ifndef BENCH_EKF_JOINT_H
#define BENCH_EKF_JOINT_H

#include <stdint.h>

#include "ekf.h"

void ekf_correct_joint(ekf_t *f, const pose_t *z, const int32_t r[3]);

#endif
