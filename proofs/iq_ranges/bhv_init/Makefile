# bhv_init.
FUNCTION = bhv_init
USES = tdt_start
SOURCES = behaviour.c drive.c sensors.c angle.c iqmath.c
UNWIND = 10
include ../../Makefile.common
