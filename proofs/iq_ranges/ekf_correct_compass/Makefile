# The compass correction (Table 10.1, H = (0 0 1)), after the noise flush.
FUNCTION = ekf_correct_compass
USES = ekf_flush_cov ekf_correct_scalar
SOURCES = ekf.c cov.c matrix_gen.c angle.c iqmath.c odometry.c
UNWIND = 10
include ../../Makefile.common
