# Delta s of the accumulated pulses (10.5): within NOISE_DS.
FUNCTION = ekf_noise_ds
SOURCES = ekf.c cov.c matrix_gen.c angle.c iqmath.c odometry.c
UNWIND = 10
include ../../Makefile.common
