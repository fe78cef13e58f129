# radio_rx_init.
FUNCTION = radio_rx_init
SOURCES = radio.c
UNWIND = 10
include ../../Makefile.common
