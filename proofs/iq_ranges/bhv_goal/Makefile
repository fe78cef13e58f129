# bhv_goal.
FUNCTION = bhv_goal
SOURCES = behaviour.c drive.c sensors.c angle.c iqmath.c
UNWIND = 10
include ../../Makefile.common
