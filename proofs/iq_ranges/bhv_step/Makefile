# One tick of the behaviour.
FUNCTION = bhv_step
USES = tdt_step tdt_start rad_diff rad_normalize
SOURCES = behaviour.c drive.c sensors.c angle.c iqmath.c
UNWIND = 10
include ../../Makefile.common
