# Latency compensation (10.6): a validated fix moved to now is an EKF-ready measurement; the variance widening within LAT_R_EXTRA; the window's pulses within NOISE_PULSES.
FUNCTION = lat_compensate
USES = lat_motion angle_add
SOURCES = latency.c angle.c iqmath.c
UNWIND = 10
include ../../Makefile.common
