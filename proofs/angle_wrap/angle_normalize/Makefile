# angle_normalize: for every int32 heading, the result is in [0, turn) and congruent to it modulo the integer turn (10.4).
FUNCTION = angle_normalize
SOURCES = angle.c iqmath.c
UNWIND = 10
include ../../Makefile.common
