# angle_diff: the innovation wrap of 10.4 returns the shortest signed difference, for every int32 pair.
FUNCTION = angle_diff
SOURCES = angle.c iqmath.c
UNWIND = 10
include ../../Makefile.common
