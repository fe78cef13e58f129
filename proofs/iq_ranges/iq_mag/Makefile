# iq_mag: max(|a|, |b|) <= sqrt(a^2 + b^2) <= |a| + |b| after rounding, saturated.
FUNCTION = iq_mag
SOURCES = iqmath.c
UNWIND = 33
include ../../Makefile.common
