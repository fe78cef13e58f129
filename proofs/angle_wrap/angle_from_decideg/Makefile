# angle_from_decideg: every heading word 0..3599 (0.1 deg) gives a normalised heading.
FUNCTION = angle_from_decideg
SOURCES = angle.c iqmath.c
UNWIND = 10
include ../../Makefile.common
