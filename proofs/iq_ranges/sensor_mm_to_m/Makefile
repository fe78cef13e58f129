# mm to metres in Q_POS.
FUNCTION = sensor_mm_to_m
SOURCES = sensors.c angle.c iqmath.c
UNWIND = 10
include ../../Makefile.common
