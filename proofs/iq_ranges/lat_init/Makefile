# lat_init: the latency buffer starts valid.
FUNCTION = lat_init
SOURCES = latency.c angle.c iqmath.c
UNWIND = 88
include ../../Makefile.common
