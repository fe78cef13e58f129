# Input validation: any vision word (x, y, heading) gives a fix on the field or a rejection with no change.
FUNCTION = sensor_pose
USES = sensor_mm_to_m angle_from_decideg
SOURCES = sensors.c angle.c iqmath.c
UNWIND = 10
include ../../Makefile.common
