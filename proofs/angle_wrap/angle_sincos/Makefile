# angle_sincos: sin and cos of a stored heading in Q_TRIG, within [-1, 1].
FUNCTION = angle_sincos
USES = iq_sincos_q angle_to_rad
SOURCES = angle.c iqmath.c
UNWIND = 10
include ../../Makefile.common
