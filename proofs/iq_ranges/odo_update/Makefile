# odo_update: any raw counters to validated increments (input validation composed with the step).
FUNCTION = odo_update
USES = odo_encoder_delta odo_step
SOURCES = odometry.c
UNWIND = 10
include ../../Makefile.common
