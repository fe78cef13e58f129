# lat_motion: the motion inside the latency, within LAT_MOTION / LAT_TURN.
FUNCTION = lat_motion
SOURCES = latency.c angle.c iqmath.c
UNWIND = 10
include ../../Makefile.common
