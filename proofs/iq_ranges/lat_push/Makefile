# lat_push: one tick's motion and encoder pulses into the ring buffer (10.6).
FUNCTION = lat_push
SOURCES = latency.c angle.c iqmath.c
UNWIND = 10
include ../../Makefile.common
