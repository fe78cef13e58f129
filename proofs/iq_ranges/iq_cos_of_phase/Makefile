# cos_of_phase (iqmath.c, static): the quarter-turn shift never wraps; the result in [-1, 1]
# by the contract of sin_of_phase.
FUNCTION = cos_of_phase
USES = sin_of_phase
INCLUDED_SOURCES = iqmath.c
include ../../Makefile.common
