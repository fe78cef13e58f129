# angle_to_rad: a stored heading as radians (identity in the radian build).
FUNCTION = angle_to_rad
SOURCES = angle.c iqmath.c
UNWIND = 10
include ../../Makefile.common
