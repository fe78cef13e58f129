# Input validation: any compass word gives a normalised heading or a rejection with no change.
FUNCTION = sensor_compass
USES = angle_from_decideg
SOURCES = sensors.c angle.c iqmath.c
UNWIND = 10
include ../../Makefile.common
