# iq_div at Q_GAIN, one of the formats the firmware calls it with (IQ_Q_* under IQP_PROOF_Q).
FUNCTION = iq_div
SOURCES = iqmath.c
UNWIND = 10
include ../../Makefile.common
