# coll_init.
FUNCTION = coll_init
SOURCES = sensors.c angle.c iqmath.c
UNWIND = 10
include ../../Makefile.common
