# iq_sqrt: the exact identity r^2 - r < a 2^q <= r^2 + r (correct rounding) at Q_SPEED.
FUNCTION = iq_sqrt
SOURCES = iqmath.c
UNWIND = 33
include ../../Makefile.common
