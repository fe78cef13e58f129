# angle_add: normalise(theta + delta) for every int32 pair, the sum in 64 bits.
FUNCTION = angle_add
SOURCES = angle.c iqmath.c
UNWIND = 10
include ../../Makefile.common
