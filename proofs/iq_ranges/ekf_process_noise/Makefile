# The process-noise model (10.12-10.15): f_x, f_y, f_theta within NOISE_Q.
FUNCTION = ekf_process_noise
SOURCES = ekf.c cov.c matrix_gen.c angle.c iqmath.c odometry.c
UNWIND = 10
include ../../Makefile.common
