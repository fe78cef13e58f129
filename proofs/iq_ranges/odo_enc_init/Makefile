# odo_enc_init: the encoder state starts unprimed.
FUNCTION = odo_enc_init
SOURCES = odometry.c
UNWIND = 10
include ../../Makefile.common
