# The delta-angle mode (7.2.8): wheel speeds within the limit.
FUNCTION = drive_delta_angle
USES = iq_sqrt
SOURCES = drive.c angle.c iqmath.c
UNWIND = 10
include ../../Makefile.common
