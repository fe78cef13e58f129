# ekf_init: the filter starts within its invariant.
FUNCTION = ekf_init
SOURCES = ekf.c cov.c matrix_gen.c angle.c iqmath.c odometry.c
UNWIND = 10
include ../../Makefile.common
