# rad_diff: the planner's shortest signed difference of radian angles.
FUNCTION = rad_diff
SOURCES = angle.c iqmath.c
UNWIND = 10
include ../../Makefile.common
