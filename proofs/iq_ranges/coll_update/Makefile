# Collision detection (9.2): any accelerometer words.
FUNCTION = coll_update
SOURCES = sensors.c angle.c iqmath.c
UNWIND = 10
include ../../Makefile.common
