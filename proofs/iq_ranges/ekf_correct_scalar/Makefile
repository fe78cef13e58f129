# EKF correction of one component (4.9-4.11, 10.4): innovation, gate, gain, state and covariance update keep the invariant.
FUNCTION = ekf_correct_scalar
USES = angle_diff angle_add iq_div cov_update_x cov_update_y cov_update_theta
SOURCES = ekf.c cov.c matrix_gen.c angle.c iqmath.c odometry.c
UNWIND = 10
include ../../Makefile.common
