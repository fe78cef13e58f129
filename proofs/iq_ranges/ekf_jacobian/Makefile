# The Jacobian of 10.11: A13, A23 within JACOBIAN.
FUNCTION = ekf_jacobian
SOURCES = ekf.c cov.c matrix_gen.c angle.c iqmath.c odometry.c
UNWIND = 10
include ../../Makefile.common
