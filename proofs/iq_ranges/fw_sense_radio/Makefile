# The radio stage of the tick: for any bytes (any count), the state stays within FW_OK and a
# global-vision fix handed on is on the field (lat_compensate's precondition).
FUNCTION = fw_sense_radio
USES = fw_radio_byte
SOURCES = control.c
UNWIND = 10
LOOP_CONTRACTS = 1
OBJECT_BITS = 12
# Line coverage (--cover location) does not finish within COVER_TIMEOUT here (measured on
# 2026-12-12): vacuity rests on the reachability check of proof_main.c.
COVER = none
include ../../Makefile.common
