# odo_wheel_distance (3.2.1): a validated pulse change gives a wheel distance in WHEEL_STEP.
FUNCTION = odo_wheel_distance
SOURCES = odometry.c
UNWIND = 10
include ../../Makefile.common
