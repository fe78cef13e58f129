# Input validation: for any raw pair of 16-bit counters, the pulse changes handed to odometry lie in ENC_DELTA.
FUNCTION = odo_encoder_delta
SOURCES = odometry.c
UNWIND = 10
include ../../Makefile.common
