# EKF state prediction (10.8): the pose stays in the field plus margin, the heading normalised.
FUNCTION = ekf_predict_state
USES = angle_add
SOURCES = ekf.c cov.c matrix_gen.c angle.c iqmath.c odometry.c
UNWIND = 10
include ../../Makefile.common
