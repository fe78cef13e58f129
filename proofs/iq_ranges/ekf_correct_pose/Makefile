# The vision corrections (Table 10.1, H = I): three scalar updates and the relocalisation.
FUNCTION = ekf_correct_pose
USES = ekf_correct_scalar
SOURCES = ekf.c cov.c matrix_gen.c angle.c iqmath.c odometry.c
UNWIND = 10
include ../../Makefile.common
