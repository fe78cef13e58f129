# turn_window (vfh.c, static): the turning window over all obstacles, the loop by its invariant: phi_right in [-pi, 0], phi_left in [0, pi].
FUNCTION = turn_window
USES = iq_sincos_q iq_atan2
INCLUDED_SOURCES = vfh.c
UNWIND = 41
LOOP_CONTRACTS = 1
include ../../Makefile.common
