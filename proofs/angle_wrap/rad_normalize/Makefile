# rad_normalize: the planner's radian angles into [0, 2 pi), congruent.
FUNCTION = rad_normalize
SOURCES = angle.c iqmath.c
UNWIND = 10
include ../../Makefile.common
