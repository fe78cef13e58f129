# The ramp (2.14): |dv| <= a_max per tick.
FUNCTION = drive_ramp
SOURCES = drive.c angle.c iqmath.c
UNWIND = 10
include ../../Makefile.common
