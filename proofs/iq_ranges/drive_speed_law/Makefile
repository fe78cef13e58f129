# The speed law v = sqrt(2 a s) (11.3): within [0, v_max].
FUNCTION = drive_speed_law
USES = iq_sqrt
SOURCES = drive.c angle.c iqmath.c
UNWIND = 10
include ../../Makefile.common
