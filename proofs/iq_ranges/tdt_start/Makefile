# tdt_start.
FUNCTION = tdt_start
SOURCES = drive.c angle.c iqmath.c
UNWIND = 10
include ../../Makefile.common
