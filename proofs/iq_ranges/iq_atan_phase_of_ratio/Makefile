# atan_phase_of_ratio (iqmath.c, static): the CORDIC rotation (62 steps) never overflows its
# signed angle accumulator and its result is a phase in [0, 1/8 turn].
FUNCTION = atan_phase_of_ratio
INCLUDED_SOURCES = iqmath.c
UNWIND = 70
include ../../Makefile.common
