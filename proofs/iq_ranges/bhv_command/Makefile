# A validated motion command switches the behaviour within its invariant.
FUNCTION = bhv_command
USES = tdt_start iq_sincos_q sensor_mm_to_m rad_normalize
SOURCES = behaviour.c drive.c sensors.c angle.c iqmath.c
UNWIND = 10
OBJECT_BITS = 12
include ../../Makefile.common
